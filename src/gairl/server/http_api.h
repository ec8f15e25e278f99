// The routes of `gairl serve` without the transport: a parsed request in, a reply out. The page's
// static files, GET /api/state, the JSON POSTs /api/feedback and /api/control behind the session
// token (equal-time compare) and the Origin check, and JSON error bodies. The transport
// (http_transport.cc) reads requests within the limits of HttpServerConfig, adds the common headers
// to every reply and opens the event stream when a reply asks for it.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "gairl/server/http_config.h"

namespace gairl {

class LiveSession;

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
// The bytes of an HTTP/1.`minor` answer: status line, the common headers once, the reply's own,
// Content-Type and Content-Length (for HEAD without the body), and Connection.
std::string http_response_text(const HttpReply& reply, int minor, bool keep_alive, bool head);
// The header of a Server-Sent-Events answer: chunked, or (HTTP/1.0) ended by the close.
std::string http_stream_head_text(int minor);
// One chunk of a chunked body ("" gives the last chunk).
std::string http_chunk(std::string_view data);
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

  // The event stream's side of the session, for the transport (which does not see LiveSession):
  // the first bytes of a new stream ("retry", the state snapshot, the last frame) and the
  // messages published after `cursor` (both advance it), joined; `closed` once the session
  // stopped.
  std::string stream_hello(int64_t& cursor) const;
  std::string stream_news(int64_t& cursor, bool& closed) const;
  // Counts a stream in LiveSession::watchers; false (not counted) when max_watchers are open.
  bool add_watcher() const;
  void remove_watcher() const;
  int watchers() const;
  // The session has stopped: every stream is ending by itself (its last messages, then its end).
  bool streams_ending() const;
  void set_message_hook(std::function<void()> hook) const;

 private:
  bool authorised(const HttpRequestView& r, std::string_view query) const;
  bool origin_ok(const HttpRequestView& r) const;
  HttpReply route_api(const HttpRequestView& r, std::string_view path) const;

  LiveSession& session_;
  std::string token_;
  int max_watchers_;
  std::map<std::string, std::pair<std::string, std::string>> files_;  // route → body, MIME type
  std::atomic<int> port_{-1};
};

}  // namespace gairl
