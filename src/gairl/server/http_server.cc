// HttpServer's transport on Boost.Beast/Asio (the only file that includes them: they are slow to
// compile). A fixed number of I/O threads run one io_context; every connection is a chain of
// asynchronous operations on its own strand, each under a deadline (tcp_stream::expires_after):
// idle until a request starts, the whole request (header and body) once it has, each write.
// Sizes are bounded by the parser (header_limit, body_limit: chunked bodies too) and connections
// are counted per client address and in total at accept. Event streams wait on a timer, woken by
// the session's message hook, never in a blocked thread.
#include "gairl/server/http_server.h"

// Beast's string_view as std::string_view (before any Beast header).
#ifndef BOOST_BEAST_USE_STD_STRING_VIEW
#define BOOST_BEAST_USE_STD_STRING_VIEW
#endif

#include <fmt/format.h>

#include <atomic>
#include <boost/asio/dispatch.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>
#include <utility>
#include <vector>

#include "gairl/core/error.h"
#include "gairl/server/http_api.h"

namespace gairl {

namespace {

namespace gbeast = boost::beast;
namespace ghttp = boost::beast::http;
namespace gasio = boost::asio;
using GTcp = boost::asio::ip::tcp;
using GClock = std::chrono::steady_clock;

std::chrono::nanoseconds beast_seconds(double s) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
}

// A client's address, IPv4-mapped IPv6 counted as the IPv4 address it is.
gasio::ip::address beast_client_address(const GTcp::socket& s) {
  boost::system::error_code ec;
  gasio::ip::address a = s.remote_endpoint(ec).address();
  if (a.is_v6() && a.to_v6().is_v4_mapped())
    a = gasio::ip::make_address_v4(gasio::ip::v4_mapped, a.to_v6());
  return a;
}

template <class Body>
void beast_fill(ghttp::response<Body>& res, const HttpReply& r) {
  for (const auto& [k, v] : http_common_headers()) res.set(k, v);
  for (const auto& [k, v] : r.headers) res.set(k, v);
  if (!r.content_type.empty()) res.set(ghttp::field::content_type, r.content_type);
}

class BeastServer;

// One client connection: requests one after another (keep-alive), or an event stream.
class BeastConnection : public std::enable_shared_from_this<BeastConnection> {
 public:
  BeastConnection(BeastServer& server, GTcp::socket socket, gasio::ip::address peer);
  ~BeastConnection();
  void start();
  void poke();  // any thread: a message was published

 private:
  void wait_request();
  void read_header();
  void on_header(gbeast::error_code ec);
  void on_request(gbeast::error_code ec);
  void refuse_request(gbeast::error_code ec);
  void send(const HttpReply& reply, bool keep_alive);
  void linger_close();
  void drain();
  void close();
  void start_events();
  void pump();
  void finish_stream();
  void write_stream(std::string text);

  BeastServer& srv_;
  const HttpServerConfig& cfg_;
  gbeast::tcp_stream stream_;
  gasio::ip::address peer_;
  gbeast::flat_buffer buffer_;
  std::optional<ghttp::request_parser<ghttp::string_body>> parser_;
  bool head_ = false;
  size_t drained_ = 0;
  // event stream
  bool watching_ = false, waiting_ = false, chunked_ = true;
  gasio::steady_timer timer_;
  int64_t cursor_ = 0;
  std::string out_;
  GClock::time_point last_write_;
};

class BeastServer {
 public:
  BeastServer(LiveSession& session, HttpServerConfig cfg)
      : session(session),
        cfg(std::move(cfg)),
        api(session, this->cfg),
        limits(this->cfg.max_connections, this->cfg.max_connections_per_address),
        ioc(this->cfg.threads) {}

  int start();
  void stop();

  bool add_watcher(const std::shared_ptr<BeastConnection>& c);
  void remove_watcher();

  LiveSession& session;
  const HttpServerConfig cfg;
  HttpApi api;
  HttpConnectionLimits limits;  // at accept
  std::atomic<bool> stopping{false};

 private:
  void accept();
  void on_accept(gbeast::error_code ec, GTcp::socket socket);
  void refuse(GTcp::socket& socket, const std::string& why);
  void wake_watchers();

  std::mutex watch_mu_;
  std::vector<std::weak_ptr<BeastConnection>> watchers_;
  std::atomic<bool> wake_pending_{false};
  // Destroyed first (declared last): its pending handlers own the connections.
  gasio::io_context ioc;
  std::optional<GTcp::acceptor> acceptor_;
  std::optional<gasio::steady_timer> retry_;
  std::vector<std::thread> threads_;
};

// ---- connection ----

BeastConnection::BeastConnection(BeastServer& server, GTcp::socket socket, gasio::ip::address peer)
    : srv_(server),
      cfg_(server.cfg),
      stream_(std::move(socket)),
      peer_(std::move(peer)),
      buffer_(server.cfg.max_header_bytes + server.cfg.max_body),
      timer_(stream_.get_executor()) {}

BeastConnection::~BeastConnection() {
  if (watching_) srv_.remove_watcher();
  srv_.limits.release(peer_.to_string());
}

void BeastConnection::start() {
  gasio::dispatch(stream_.get_executor(), [self = shared_from_this()] { self->wait_request(); });
}

// Idle until the first byte of a request (the idle deadline), then the request deadline.
void BeastConnection::wait_request() {
  if (buffer_.size() > 0) return read_header();
  stream_.expires_after(beast_seconds(cfg_.idle_timeout_s));
  stream_.async_read_some(buffer_.prepare(std::min<size_t>(1024, buffer_.max_size())),
                          [self = shared_from_this()](gbeast::error_code ec, size_t n) {
                            if (ec) return self->close();
                            self->buffer_.commit(n);
                            self->read_header();
                          });
}

void BeastConnection::read_header() {
  parser_.emplace();
  head_ = false;
  parser_->header_limit(static_cast<uint32_t>(cfg_.max_header_bytes));
  parser_->body_limit(cfg_.max_body);
  // One deadline for the header and the body together: trickling cannot stretch it.
  stream_.expires_after(beast_seconds(cfg_.request_timeout_s));
  ghttp::async_read_header(
      stream_, buffer_, *parser_,
      [self = shared_from_this()](gbeast::error_code ec, size_t) { self->on_header(ec); });
}

void BeastConnection::on_header(gbeast::error_code ec) {
  if (ec) return refuse_request(ec);
  const auto& req = parser_->get();
  if (std::distance(req.begin(), req.end()) > cfg_.max_headers)
    return send(http_error_reply(431, fmt::format("more than {} header fields", cfg_.max_headers)),
                false);
  for (const auto f : {ghttp::field::authorization, ghttp::field::origin, ghttp::field::host,
                       ghttp::field::content_type})
    if (req.count(f) > 1)
      return send(http_error_reply(400, fmt::format("header {} given more than once",
                                                    std::string(ghttp::to_string(f)))),
                  false);
  if (parser_->is_done()) return on_request({});
  auto read_body = [self = shared_from_this()] {
    ghttp::async_read(self->stream_, self->buffer_, *self->parser_,
                      [self](gbeast::error_code e, size_t) { self->on_request(e); });
  };
  if (gbeast::iequals(req[ghttp::field::expect], "100-continue")) {
    auto cont = std::make_shared<std::string>("HTTP/1.1 100 Continue\r\n\r\n");
    gasio::async_write(stream_, gasio::buffer(*cont),
                       [self = shared_from_this(), cont, read_body](gbeast::error_code e, size_t) {
                         if (e) return self->close();
                         read_body();
                       });
    return;
  }
  read_body();
}

// A request that could not be read: too large (413, 431), malformed (400) or too slow (closed).
void BeastConnection::refuse_request(gbeast::error_code ec) {
  if (ec == ghttp::error::body_limit)
    return send(http_error_reply(413, fmt::format("the body is over {} bytes", cfg_.max_body)),
                false);
  if (ec == ghttp::error::header_limit || ec == ghttp::error::buffer_overflow)
    return send(http_error_reply(
                    431, fmt::format("the request header is over {} bytes", cfg_.max_header_bytes)),
                false);
  if (ec == gbeast::error::timeout || ec == ghttp::error::end_of_stream ||
      ec == gasio::error::eof || ec == gasio::error::operation_aborted ||
      ec == gasio::error::connection_reset || ec == ghttp::error::partial_message)
    return close();
  send(http_error_reply(400, "malformed HTTP request (" + ec.message() + ")"), false);
}

void BeastConnection::on_request(gbeast::error_code ec) {
  if (ec) return refuse_request(ec);
  const auto& req = parser_->get();
  HttpRequestView v;
  v.method = req.method_string();
  v.target = req.target();
  v.authorization = req[ghttp::field::authorization];
  v.host = req[ghttp::field::host];
  v.content_type = req[ghttp::field::content_type];
  v.has_origin = req.find(ghttp::field::origin) != req.end();
  v.origin = req[ghttp::field::origin];
  v.body = req.body();
  head_ = req.method() == ghttp::verb::head;
  const HttpReply reply = srv_.api.handle(v);
  if (reply.events) return start_events();
  send(reply, req.keep_alive() && !srv_.stopping);
}

void BeastConnection::send(const HttpReply& reply, bool keep_alive) {
  const unsigned version = parser_ && parser_->is_header_done() ? parser_->get().version() : 11;
  auto res = std::make_shared<ghttp::response<ghttp::string_body>>(
      static_cast<ghttp::status>(reply.status), version);
  beast_fill(*res, reply);
  res->body() = reply.body;
  res->keep_alive(keep_alive);
  res->prepare_payload();
  if (head_) res->body().clear();  // Content-Length stays the GET's
  stream_.expires_after(beast_seconds(cfg_.write_timeout_s));
  ghttp::async_write(stream_, *res,
                     [self = shared_from_this(), res, keep_alive](gbeast::error_code ec, size_t) {
                       if (ec) return self->close();
                       if (!keep_alive) return self->linger_close();
                       self->parser_.reset();
                       self->wait_request();
                     });
}

// After refusing a request whose body was not read: stop sending, then read and drop what the
// client still sends (1 s, 1 MiB at most) before closing, so that the reply is not lost to a
// reset.
void BeastConnection::linger_close() {
  gbeast::error_code ec;
  stream_.socket().shutdown(GTcp::socket::shutdown_send, ec);
  stream_.expires_after(std::chrono::seconds(1));
  buffer_.clear();
  drain();
}

void BeastConnection::drain() {
  stream_.async_read_some(buffer_.prepare(std::min<size_t>(4096, buffer_.max_size())),
                          [self = shared_from_this()](gbeast::error_code ec, size_t n) {
                            self->drained_ += n;
                            if (ec || self->drained_ > (1u << 20)) return self->close();
                            self->drain();
                          });
}

void BeastConnection::close() {
  gbeast::error_code ec;
  stream_.socket().shutdown(GTcp::socket::shutdown_both, ec);
  stream_.close();
  timer_.cancel();
}

// ---- event stream ----

void BeastConnection::start_events() {
  if (!srv_.add_watcher(shared_from_this()))
    return send(
        http_error_reply(503, fmt::format("too many watchers (at most {})", cfg_.max_watchers)),
        false);
  watching_ = true;
  const auto& req = parser_->get();
  chunked_ = req.version() >= 11;  // HTTP/1.0: the stream ends with the connection
  auto res = std::make_shared<ghttp::response<ghttp::empty_body>>(ghttp::status::ok, req.version());
  HttpReply head;
  head.content_type = "text/event-stream";
  head.headers.emplace_back("X-Accel-Buffering", "no");
  beast_fill(*res, head);
  res->keep_alive(false);
  if (chunked_) res->chunked(true);
  auto sr = std::make_shared<ghttp::response_serializer<ghttp::empty_body>>(*res);
  // EventSource reconnects one second after a drop.
  out_ = "retry: 1000\n\n";
  for (const std::string& m : srv_.session.hello(cursor_)) out_ += m;
  stream_.expires_after(beast_seconds(cfg_.write_timeout_s));
  ghttp::async_write_header(stream_, *sr,
                            [self = shared_from_this(), res, sr](gbeast::error_code ec, size_t) {
                              if (ec) return self->close();
                              self->write_stream(std::move(self->out_));
                            });
}

// Sends what was published since the cursor, a ping after ping_s of silence, or waits on the
// timer until the next message (poke) or the ping is due.
void BeastConnection::pump() {
  if (srv_.stopping) return close();
  bool closed = false;
  std::vector<std::string> msgs =
      srv_.session.wait_messages(cursor_, std::chrono::milliseconds(0), closed);
  if (closed) return finish_stream();
  std::string text;
  for (const std::string& m : msgs) text += m;
  if (text.empty()) {
    const auto due = last_write_ + beast_seconds(cfg_.ping_s);
    if (GClock::now() < due) {
      waiting_ = true;
      timer_.expires_at(due);
      timer_.async_wait([self = shared_from_this()](gbeast::error_code) {
        self->waiting_ = false;
        self->pump();
      });
      return;
    }
    text = ": ping\n\n";
  }
  write_stream(std::move(text));
}

void BeastConnection::write_stream(std::string text) {
  out_ = std::move(text);
  last_write_ = GClock::now();
  stream_.expires_after(beast_seconds(cfg_.write_timeout_s));
  auto done = [self = shared_from_this()](gbeast::error_code ec, size_t) {
    if (ec) return self->close();
    self->pump();
  };
  if (chunked_)
    gasio::async_write(stream_, ghttp::make_chunk(gasio::buffer(out_)), std::move(done));
  else
    gasio::async_write(stream_, gasio::buffer(out_), std::move(done));
}

// The session stopped: the stream's last chunk, so that the client sees a complete answer.
void BeastConnection::finish_stream() {
  if (!chunked_) return linger_close();
  stream_.expires_after(beast_seconds(cfg_.write_timeout_s));
  gasio::async_write(
      stream_, ghttp::make_chunk_last(),
      [self = shared_from_this()](gbeast::error_code, size_t) { self->linger_close(); });
}

void BeastConnection::poke() {
  gasio::post(stream_.get_executor(), [self = shared_from_this()] {
    if (self->waiting_) self->timer_.cancel();
  });
}

// ---- server ----

bool BeastServer::add_watcher(const std::shared_ptr<BeastConnection>& c) {
  // Counted before the check so that many clients arriving at once cannot all slip in.
  if (session.watchers.fetch_add(1) >= cfg.max_watchers) {
    session.watchers.fetch_sub(1);
    return false;
  }
  std::lock_guard lk(watch_mu_);
  std::erase_if(watchers_, [](const auto& w) { return w.expired(); });
  watchers_.push_back(c);
  return true;
}

void BeastServer::remove_watcher() { session.watchers.fetch_sub(1); }

// From the publishing thread: one wake-up in flight at a time, which pokes every stream on its
// own strand.
void BeastServer::wake_watchers() {
  if (wake_pending_.exchange(true)) return;
  gasio::post(ioc, [this] {
    wake_pending_ = false;
    std::vector<std::shared_ptr<BeastConnection>> live;
    {
      std::lock_guard lk(watch_mu_);
      for (const auto& w : watchers_)
        if (auto c = w.lock()) live.push_back(std::move(c));
    }
    for (auto& c : live) c->poke();
  });
}

void BeastServer::accept() {
  acceptor_->async_accept(gasio::make_strand(ioc), [this](gbeast::error_code ec, GTcp::socket s) {
    on_accept(ec, std::move(s));
  });
}

void BeastServer::on_accept(gbeast::error_code ec, GTcp::socket socket) {
  if (stopping || ec == gasio::error::operation_aborted) return;
  if (ec) {  // out of file descriptors, say: try again shortly rather than spin
    retry_->expires_after(std::chrono::milliseconds(50));
    retry_->async_wait([this](gbeast::error_code e) {
      if (!e) accept();
    });
    return;
  }
  const gasio::ip::address peer = beast_client_address(socket);
  std::string why;
  if (limits.admit(peer.to_string(), why)) {
    gbeast::error_code ignored;
    socket.set_option(GTcp::no_delay(true), ignored);
    std::make_shared<BeastConnection>(*this, std::move(socket), peer)->start();
  } else {
    refuse(socket, why);
  }
  accept();
}

// A connection over the limits: one 503 written without waiting (dropped if the socket cannot
// take it at once), then closed; nothing of it is read or queued.
void BeastServer::refuse(GTcp::socket& s, const std::string& why) {
  const HttpReply r = http_error_reply(503, why);
  ghttp::response<ghttp::string_body> res(ghttp::status::service_unavailable, 11);
  beast_fill(res, r);
  res.body() = r.body;
  res.keep_alive(false);
  res.prepare_payload();
  std::ostringstream os;
  os << res;
  const std::string text = os.str();
  gbeast::error_code ec;
  s.non_blocking(true, ec);
  s.write_some(gasio::buffer(text), ec);
  s.shutdown(GTcp::socket::shutdown_both, ec);
  s.close(ec);
}

int BeastServer::start() {
  gbeast::error_code ec;
  GTcp::resolver resolver(ioc);
  const auto found =
      resolver.resolve(cfg.bind, std::to_string(cfg.port),
                       GTcp::resolver::passive | GTcp::resolver::numeric_service, ec);
  auto fail = [&](const gbeast::error_code& e) {
    return IoError(fmt::format("cannot listen on {}:{} ({})", cfg.bind, cfg.port, e.message()));
  };
  if (ec) throw fail(ec);
  if (found.empty()) throw fail(gasio::error::host_not_found);
  const GTcp::endpoint ep = found.begin()->endpoint();
  acceptor_.emplace(ioc);
  if (acceptor_->open(ep.protocol(), ec)) throw fail(ec);
  acceptor_->set_option(gasio::socket_base::reuse_address(true), ec);
  if (acceptor_->bind(ep, ec)) throw fail(ec);
  if (acceptor_->listen(gasio::socket_base::max_listen_connections, ec)) throw fail(ec);
  const int port = acceptor_->local_endpoint().port();
  api.set_port(port);
  retry_.emplace(ioc);
  session.set_message_hook([this] { wake_watchers(); });
  accept();
  for (int i = 0; i < cfg.threads; ++i)
    threads_.emplace_back([this] {
      // A handler that throws loses its connection (closed as its owner is released), never
      // the thread.
      for (;;) {
        try {
          ioc.run();
          return;
        } catch (const std::exception&) {
        }
      }
    });
  return port;
}

void BeastServer::stop() {
  stopping = true;
  session.set_message_hook({});
  ioc.stop();
  for (std::thread& t : threads_) t.join();
  threads_.clear();
}

}  // namespace

struct HttpServer::Impl {
  std::unique_ptr<BeastServer> server;
  int port = -1;
};

HttpServer::HttpServer(LiveSession& session, HttpServerConfig config)
    : impl_(std::make_unique<Impl>()) {
  validate_http_server_config(config);
  reserve_http_descriptors(config.max_connections);
  impl_->server = std::make_unique<BeastServer>(session, std::move(config));
}

HttpServer::~HttpServer() { stop(); }

int HttpServer::start() {
  if (impl_->port >= 0) return impl_->port;
  if (!impl_->server) throw InvalidState("HttpServer: start() after stop()");
  impl_->port = impl_->server->start();
  return impl_->port;
}

// Joins the I/O threads, then destroys the connections with the io_context that owns them.
void HttpServer::stop() {
  if (!impl_->server) return;
  impl_->server->stop();
  impl_->server.reset();
}

int HttpServer::port() const { return impl_->port; }

}  // namespace gairl
