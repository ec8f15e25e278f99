// HttpServer: the HTTP face of a LiveSession on cpp-httplib (Debian 0.11, no WebSocket): the
// page's static files, the Server-Sent-Events stream GET /api/events, GET /api/state and the
// JSON POSTs /api/feedback and /api/control, behind a session token and an Origin check.
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>

#include "gairl/server/live_session.h"

namespace gairl {

struct HttpServerConfig {
  std::string bind = "127.0.0.1";  // listen address: loopback unless the user asks otherwise
  int port = 8765;                 // TCP port; 0 = a free one chosen by the system
  std::string token;               // session token every /api/ request must carry (>= 16 chars)
  std::filesystem::path web_dir;   // the page: index.html, app.js, scene.js, style.css
  size_t max_body = 4096;          // bytes; a larger request body is answered 413 unread
  int max_watchers = 32;           // SSE streams at once; one more is answered 503
  int threads = 0;                 // worker threads; 0 = 2 · max_watchers + 8 (each stream holds
                                   // one for its life, the page's POSTs need the others)
  double ping_s = 10;              // s of silence before a stream sends an SSE comment, so a
                                   // watcher that went away is noticed and its thread freed
};

class HttpServer {
 public:
  // Reads the page's files (IoError naming the missing one); starts nothing.
  HttpServer(LiveSession& session, HttpServerConfig config);
  ~HttpServer();  // stops
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  // Binds and serves on a background thread; returns the port. IoError if binding fails.
  int start();
  // Closes the streams and the listening socket, joins the threads. Idempotent.
  void stop();
  int port() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A session token: 128 random bits from the system's entropy source, as 32 hex digits.
std::string make_session_token();
// True for 127.0.0.0/8, ::1 and "localhost".
bool is_loopback_address(const std::string& address);

}  // namespace gairl
