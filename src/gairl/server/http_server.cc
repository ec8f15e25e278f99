// HttpServer: the config's bounds, the routes (http_api) and the Beast transport
// (http_transport) put together; the session token and the loopback test.
#include "gairl/server/http_server.h"

#include <arpa/inet.h>
#include <fmt/format.h>
#include <sys/resource.h>

#include <random>

#include "gairl/core/error.h"
#include "gairl/server/http_api.h"
#include "gairl/server/http_transport.h"

namespace gairl {

namespace {

// ConfigError naming the field (and --max-watchers by its option name) for a bound that
// HttpServerConfig's comments document.
void validate_http_server_config(const HttpServerConfig& c) {
  auto count = [](const char* name, long long v, long long lo, long long hi) {
    if (v < lo || v > hi)
      throw ConfigError(fmt::format("{} must be in [{}, {}] (got {})", name, lo, hi, v));
  };
  auto seconds = [](const char* name, double v) {
    if (!(v > 0 && v <= 3600))
      throw ConfigError(
          fmt::format("HttpServerConfig.{} must be in (0, 3600] s (got {})", name, v));
  };
  if (c.token.size() < 16)
    throw ConfigError("HttpServer: the session token must have at least 16 characters");
  count("--max-watchers", c.max_watchers, 1, 1024);
  count("HttpServerConfig.max_body", static_cast<long long>(std::min<size_t>(c.max_body, 1 << 30)),
        0, 1 << 20);
  count("HttpServerConfig.max_header_bytes",
        static_cast<long long>(std::min<size_t>(c.max_header_bytes, 1 << 30)), 1024, 64 << 10);
  count("HttpServerConfig.max_headers", c.max_headers, 1, 1000);
  count("HttpServerConfig.max_connections", c.max_connections, 1, 8192);
  if (c.max_connections < c.max_watchers)
    throw ConfigError(
        fmt::format("--max-watchers ({}) must not exceed HttpServerConfig.max_connections ({})",
                    c.max_watchers, c.max_connections));
  count("HttpServerConfig.max_connections_per_address", c.max_connections_per_address, 1,
        c.max_connections);
  count("HttpServerConfig.threads", c.threads, 1, 64);
  seconds("request_timeout_s", c.request_timeout_s);
  seconds("idle_timeout_s", c.idle_timeout_s);
  seconds("write_timeout_s", c.write_timeout_s);
  seconds("ping_s", c.ping_s);
}

// Each connection holds a socket: the descriptor limit must allow max_connections of them.
void reserve_http_descriptors(int max_connections) {
  const rlim_t need = static_cast<rlim_t>(max_connections) + 64;
  rlimit rl{};
  if (getrlimit(RLIMIT_NOFILE, &rl) != 0 || rl.rlim_cur >= need) return;
  if (rl.rlim_max >= need) {
    rl.rlim_cur = need;
    if (setrlimit(RLIMIT_NOFILE, &rl) == 0) return;
  }
  throw ConfigError(fmt::format(
      "HttpServerConfig.max_connections {} needs {} file descriptors; the limit is {} (ulimit -n)",
      max_connections, need, static_cast<unsigned long long>(rl.rlim_cur)));
}

}  // namespace

struct HttpServer::Impl {
  HttpServerConfig cfg;
  std::unique_ptr<HttpRoutes> api;
  std::unique_ptr<HttpTransport> transport;
  int port = -1;
};

HttpServer::HttpServer(LiveSession& session, HttpServerConfig config)
    : HttpServer(
          [&session](const HttpServerConfig& c) { return std::make_unique<HttpApi>(session, c); },
          std::move(config)) {}

HttpServer::HttpServer(const RoutesFactory& make_routes, HttpServerConfig config)
    : impl_(std::make_unique<Impl>()) {
  validate_http_server_config(config);
  reserve_http_descriptors(config.max_connections);
  impl_->cfg = std::move(config);
  impl_->api = make_routes(impl_->cfg);
  impl_->transport = make_http_transport(*impl_->api, impl_->cfg);
}

HttpServer::~HttpServer() { stop(); }

int HttpServer::start() {
  if (impl_->port >= 0) return impl_->port;
  if (!impl_->transport) throw InvalidState("HttpServer: start() after stop()");
  impl_->port = impl_->transport->start();
  return impl_->port;
}

// Joins the I/O threads, then closes the connections with the transport that owns them.
void HttpServer::stop() {
  if (!impl_->transport) return;
  impl_->transport->stop();
  impl_->transport.reset();
}

int HttpServer::port() const { return impl_->port; }

std::string make_session_token() {
  std::random_device rd;  // /dev/urandom on Linux
  std::string t;
  for (int i = 0; i < 4; ++i) t += fmt::format("{:08x}", static_cast<uint32_t>(rd()));
  return t;
}

bool is_loopback_address(const std::string& a) {
  if (a == "localhost" || a == "::1") return true;
  in_addr v4{};
  if (inet_pton(AF_INET, a.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
  return false;
}

}  // namespace gairl
