// The transport behind HttpServer: Boost.Beast on Asio, in http_transport.cc, the only file
// that includes them (they are slow to compile). A fixed number of I/O threads run one
// io_context; every connection is a chain of asynchronous operations under deadlines, counted at
// accept; requests go to HttpRoutes (http_api.h), event streams wait on timers woken by the
// session's messages.
#pragma once

#include <memory>

#include "gairl/server/http_config.h"

namespace gairl {

class HttpRoutes;

class HttpTransport {
 public:
  virtual ~HttpTransport() = default;
  // Binds (IoError naming the address) and serves on config.threads threads; returns the port.
  virtual int start() = 0;
  // Joins the threads; the connections close when the transport is destroyed.
  virtual void stop() = 0;
};

// `api` and `config` (already checked) must outlive the transport.
std::unique_ptr<HttpTransport> make_http_transport(HttpRoutes& api, const HttpServerConfig& config);

}  // namespace gairl
