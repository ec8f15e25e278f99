// HttpServer: the HTTP face of a LiveSession on Boost.Beast/Asio: a few I/O threads serve every
// connection asynchronously (no thread per connection or per watcher), each request within size
// and time limits. Routes (http_api.h): the page's static files, the Server-Sent-Events stream
// GET /api/events, GET /api/state and the JSON POSTs /api/feedback and /api/control, behind a
// session token and an Origin check. docs/web.md lists every limit.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "gairl/server/http_config.h"
#include "gairl/server/live_session.h"

namespace gairl {

class HttpRoutes;

class HttpServer {
 public:
  // Checks the config (ConfigError) and reads the page's files (IoError naming the missing one);
  // starts nothing.
  HttpServer(LiveSession& session, HttpServerConfig config);
  // The same server, bounds and checks for another set of routes (the study's, study_api.h):
  // `make_routes` is called once with the checked config, which outlives the routes.
  using RoutesFactory = std::function<std::unique_ptr<HttpRoutes>(const HttpServerConfig&)>;
  HttpServer(const RoutesFactory& make_routes, HttpServerConfig config);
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
