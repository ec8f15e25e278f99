// The routes of `gairl serve` without the transport: a parsed request in, a reply out. The page's
// static files, GET /api/state, the JSON POSTs /api/feedback and /api/control behind the session
// token (equal-time compare) and the Origin check, and JSON error bodies. The transport
// (http_server.cc) reads requests within the limits of HttpServerConfig, adds the common headers
// to every reply and opens the event stream when a reply asks for it.
#pragma once

#include <atomic>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "gairl/server/http_server.h"

namespace gairl {

// What the routes read of a request (views into the transport's buffers).
struct HttpRequestView {
  std::string_view method;                                     // "GET", "POST", …
  std::string_view target;                                     // "/path?query"
  std::string_view authorization, origin, host, content_type;  // "" when absent
  bool has_origin = false;
  std::string_view body;
};

struct HttpReply {
  int status = 200;
  std::string content_type;  // of `body`; "" for none
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;  // besides http_common_headers()
  bool events = false;  // an authorised GET /api/events: the transport opens the stream
};

// Sent once on every response, errors and refusals included.
const std::vector<std::pair<std::string, std::string>>& http_common_headers();
// {"error": message, "status": status} as application/json.
HttpReply http_error_reply(int status, const std::string& message);
// Throws ConfigError naming the field (and --max-watchers by its option name) for a bound that
// HttpServerConfig's comments document.
void validate_http_server_config(const HttpServerConfig& config);
// Raises the soft limit on open files to what max_connections needs (ConfigError when the hard
// limit is lower).
void reserve_http_descriptors(int max_connections);

// Connections open, in total and per client address, counted at accept (thread-safe).
class HttpConnectionLimits {
 public:
  HttpConnectionLimits(int max_total, int max_per_address)
      : max_total_(max_total), max_per_address_(max_per_address) {}
  // Counts the connection in, or false (and `why`, for the refusal) when a cap is reached.
  bool admit(const std::string& address, std::string& why);
  void release(const std::string& address);

 private:
  const int max_total_, max_per_address_;
  std::mutex mu_;
  std::map<std::string, int> per_address_;
  int total_ = 0;
};

class HttpApi {
 public:
  // Reads the page's files from config.web_dir (IoError naming a missing one).
  HttpApi(LiveSession& session, const HttpServerConfig& config);
  // Never throws: errors are replies (400, 401, 403, 404, 405, 409, 500).
  HttpReply handle(const HttpRequestView& request) const;
  // The port the page is served on (for the Origin check), once bound.
  void set_port(int port) { port_ = port; }

 private:
  bool authorised(const HttpRequestView& r, std::string_view query) const;
  bool origin_ok(const HttpRequestView& r) const;
  HttpReply route_api(const HttpRequestView& r, std::string_view path) const;

  LiveSession& session_;
  std::string token_;
  std::map<std::string, std::pair<std::string, std::string>> files_;  // route → body, MIME type
  std::atomic<int> port_{-1};
};

}  // namespace gairl
