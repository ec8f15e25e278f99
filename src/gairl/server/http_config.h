// HttpServerConfig: the address, token, page and every limit of `gairl serve`'s HTTP server
// (http_server.h), in a header of its own so that the transport (http_transport.cc) need not
// parse the session's headers.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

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

}  // namespace gairl
