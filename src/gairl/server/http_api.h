// The routes of `gairl serve` without the transport: a parsed request in, a reply out. The page's
// static files, GET /api/state, the JSON POSTs /api/feedback and /api/control behind the session
// token (equal-time compare) and the Origin check, and JSON error bodies. The transport
// (http_transport.cc) reads requests within the limits of HttpServerConfig, adds the common headers
// to every reply and opens the event stream when a reply asks for it.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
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

class HttpRoutes;

struct HttpReply {
  int status = 200;
  std::string content_type;  // of `body`; "" for none
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;  // besides http_common_headers()
  bool events = false;  // an authorised GET /api/events: the transport opens the stream
  // With `events`: the routes whose event stream this is, instead of the server's own (a study
  // serves one live session per participant). The connection holds them while it streams; the
  // transport sets their message hook when the stream opens and clears it at its stop.
  std::shared_ptr<const HttpRoutes> stream;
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

// ---- helpers for route sets (this file's HttpApi and the study's, study_api.h) ----
// Equal-time comparison, so a token cannot be guessed byte by byte from response times.
bool http_same(std::string_view a, std::string_view b);
// The value of `key` in a query string ("a=1&token=…"), percent-decoded; "" if absent.
std::string http_query_value(std::string_view query, std::string_view key);
// application/json exactly (case-insensitive), with at most a charset=utf-8 parameter.
bool http_is_json_type(std::string_view type);
// `s` cut to `n` bytes with "…" after it when longer.
std::string http_cut(std::string_view s, size_t n);
HttpReply http_json_reply(int status, const nlohmann::json& j);
// The token of "Authorization: Bearer TOKEN" ("" when absent or another scheme).
std::string_view http_bearer(std::string_view authorization);
// False for a request from a page of another origin than this server (port `port`) on loopback
// or on the Host it was asked by; a request without Origin (curl, scripts) passes.
bool http_origin_ok(const HttpRequestView& r, int port);

// A page's files, read once: route ("/app.js") → (body, MIME type).
using HttpFiles = std::map<std::string, std::pair<std::string, std::string>>;
// The live page's routes (route → (file name, MIME type)): `gairl serve`'s page, which the study
// also serves under /live/.
const HttpFiles& http_live_page_routes();
// Reads each route's file, named in `routes` (route → (file name, MIME type)), from `dir`; IoError
// naming a file that cannot be read.
HttpFiles http_read_files(const std::filesystem::path& dir, const HttpFiles& routes);
// The reply to a request outside /api/: one of `files` (GET and HEAD only, with the page's
// Content-Security-Policy), 204 for /favicon.ico, else 404.
HttpReply http_file_reply(const HttpFiles& files, const HttpRequestView& r, std::string_view path);

// What a transport serves: answers to requests and, for the routes that have one, the event
// stream of a session. HttpApi (one live session) and StudyApi (study_api.h) are the two.
class HttpRoutes {
 public:
  virtual ~HttpRoutes() = default;
  // Never throws: errors are replies.
  virtual HttpReply handle(const HttpRequestView& request) const = 0;
  // The port the routes are served on (for the Origin check), once bound.
  virtual void set_port(int port) = 0;
  // The event stream (see HttpApi); routes without one never set HttpReply::events.
  virtual std::string stream_hello(int64_t& cursor) const = 0;
  virtual std::string stream_news(int64_t& cursor, bool& closed) const = 0;
  virtual bool add_watcher() const = 0;
  virtual void remove_watcher() const = 0;
  virtual int watchers() const = 0;
  virtual bool streams_ending() const = 0;
  virtual void set_message_hook(std::function<void()> hook) const = 0;
};

// Routes without an event stream of their own (a study's: its replies may carry a session's,
// HttpReply::stream).
class HttpRoutesWithoutStream : public HttpRoutes {
 public:
  std::string stream_hello(int64_t&) const override { return ""; }
  std::string stream_news(int64_t&, bool& closed) const override {
    closed = true;
    return "";
  }
  bool add_watcher() const override { return false; }
  void remove_watcher() const override {}
  int watchers() const override { return 0; }
  bool streams_ending() const override { return true; }
  void set_message_hook(std::function<void()>) const override {}
};

class HttpApi : public HttpRoutes {
 public:
  // Reads the page's files from config.web_dir (IoError naming a missing one).
  HttpApi(LiveSession& session, const HttpServerConfig& config);
  // Never throws: errors are replies (400, 401, 403, 404, 405, 409, 500).
  HttpReply handle(const HttpRequestView& request) const override;
  void set_port(int port) override { port_ = port; }

  // The event stream's side of the session, for the transport (which does not see LiveSession):
  // the first bytes of a new stream ("retry", the state snapshot, the last frame) and the
  // messages published after `cursor` (both advance it), joined; `closed` once the session
  // stopped.
  std::string stream_hello(int64_t& cursor) const override;
  std::string stream_news(int64_t& cursor, bool& closed) const override;
  // Counts a stream in LiveSession::watchers; false (not counted) when max_watchers are open.
  bool add_watcher() const override;
  void remove_watcher() const override;
  int watchers() const override;
  // The session has stopped: every stream is ending by itself (its last messages, then its end).
  bool streams_ending() const override;
  void set_message_hook(std::function<void()> hook) const override;

 private:
  bool authorised(const HttpRequestView& r, std::string_view query) const;
  HttpReply route_api(const HttpRequestView& r, std::string_view path) const;

  LiveSession& session_;
  std::string token_;
  int max_watchers_;
  HttpFiles files_;
  std::atomic<int> port_{-1};
};

}  // namespace gairl
