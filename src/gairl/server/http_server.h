// HttpServer: the HTTP face of a LiveSession on Boost.Beast/Asio: a few I/O threads serve every
// connection asynchronously (no thread per connection or per watcher), each request within size
// and time limits. Routes (http_api.h): the page's static files, the Server-Sent-Events stream
// GET /api/events, GET /api/state and the JSON POSTs /api/feedback and /api/control, behind a
// session token and an Origin check. docs/web.md lists every limit.
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>

#include "gairl/server/live_session.h"

namespace gairl {

// Every count and size below has an upper bound checked when the server is constructed
// (ConfigError naming the field): nothing is allocated or started from an unchecked option.
struct HttpServerConfig {
  std::string bind = "127.0.0.1";  // listen address: loopback unless the user asks otherwise
  int port = 8765;                 // TCP port; 0 = a free one chosen by the system
  std::string token;               // session token every /api/ request must carry (>= 16 chars)
  std::filesystem::path web_dir;   // the page: index.html, app.js, scene.js, style.css
  size_t max_body = 4096;          // bytes, [0, 1 MiB]; a larger body, chunked or not, is
                                   // answered 413 before it is read
  size_t max_header_bytes = 8192;  // request line + header fields, [1 KiB, 64 KiB]; more: 431
  int max_headers = 64;            // header fields, [1, 1000]; more: 431
  int max_watchers = 32;           // SSE streams at once, [1, 1024] (--max-watchers); one more
                                   // is answered 503
  int max_connections = 512;       // open connections, [1, 8192] and >= max_watchers; one more is
                                   // refused at once (503, closed)
  int max_connections_per_address = 64;  // from one client address, [1, max_connections]
  int threads = 2;                       // I/O threads, [1, 64]; a press's disk write holds one
  double request_timeout_s = 10;  // (0, 3600]: from a request's first byte until its header and
                                  // body are in; a slower client is disconnected
  double idle_timeout_s = 5;      // (0, 3600]: a connection with no request started is closed
  double write_timeout_s = 10;    // (0, 3600]: a reply or stream write not taken by then: closed
  double ping_s = 10;             // (0, 3600]: s of silence before a stream sends an SSE
                                  // comment, so a watcher that went away is noticed
};

class HttpServer {
 public:
  // Checks the config (ConfigError) and reads the page's files (IoError naming the missing one);
  // starts nothing.
  HttpServer(LiveSession& session, HttpServerConfig config);
  ~HttpServer();  // stops
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  // Binds and serves on background threads; returns the port. IoError if binding fails.
  int start();
  // Closes the streams, the connections and the listening socket, joins the threads. Idempotent.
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
