// HttpServer's transport on Boost.Beast/Asio (the only file that includes them: they are slow to
// compile). A fixed number of I/O threads run one io_context; every connection is a chain of
// asynchronous operations on its own strand, each under a deadline (tcp_stream::expires_after):
// idle until a request starts, the whole request (header and body) once it has, each write.
// Sizes are bounded by the parser (header_limit, body_limit: chunked bodies too) and connections
// are counted per client address and in total at accept. Event streams wait on a timer, woken by
// the session's message hook, never in a blocked thread.
#include "gairl/server/http_transport.h"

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
#include <boost/asio/write.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/string.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/parser.hpp>
#include <boost/beast/http/read.hpp>
#include <boost/beast/http/string_body.hpp>
#include <chrono>
#include <mutex>
#include <optional>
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

class BeastServer;
class BeastConnection;

// The completion handler of every operation of a connection: one type, so that each Asio/Beast
// operation is instantiated once (compile time), holding the connection alive until it runs.
struct BeastStep {
  std::shared_ptr<BeastConnection> self;
  void (BeastConnection::*next)(gbeast::error_code, size_t);
  void operator()(gbeast::error_code ec, size_t n) const { ((*self).*next)(ec, n); }
  void operator()(gbeast::error_code ec) const { ((*self).*next)(ec, 0); }
};

// One client connection: requests one after another (keep-alive), or an event stream.
class BeastConnection : public std::enable_shared_from_this<BeastConnection> {
 public:
  BeastConnection(BeastServer& server, GTcp::socket socket, std::string peer);
  ~BeastConnection();
  void start();
  void poke();  // any thread: a message was published

 private:
  using Next = void (BeastConnection::*)(gbeast::error_code, size_t);
  BeastStep then(Next next) { return BeastStep{shared_from_this(), next}; }
  void wait_request(gbeast::error_code = {}, size_t = 0);
  void on_first_bytes(gbeast::error_code ec, size_t n);
  void on_header(gbeast::error_code ec, size_t);
  void read_body(gbeast::error_code ec, size_t);
  void on_request(gbeast::error_code ec, size_t);
  void refuse_request(gbeast::error_code ec);
  void send(const HttpReply& reply, bool keep_alive);
  void write(std::string text, Next next);
  void on_written(gbeast::error_code ec, size_t);
  void linger_close(gbeast::error_code = {}, size_t = 0);
  void drain(gbeast::error_code ec, size_t n);
  void close(gbeast::error_code = {}, size_t = 0);
  void start_events(std::shared_ptr<const HttpRoutes> own);
  // The routes of this connection's event stream: the reply's own, else the server's.
  const HttpRoutes& stream_routes() const;
  void pump(gbeast::error_code = {}, size_t = 0);

  BeastServer& srv_;
  const HttpServerConfig& cfg_;
  gbeast::tcp_stream stream_;
  std::string peer_;
  gbeast::flat_buffer buffer_;
  std::optional<ghttp::request_parser<ghttp::string_body>> parser_;
  std::string out_;  // the bytes being written (one write at a time), then after_write_
  Next after_write_ = nullptr;
  bool head_ = false;
  size_t drained_ = 0;
  // event stream
  bool watching_ = false, waiting_ = false, chunked_ = true;
  std::shared_ptr<const HttpRoutes> own_stream_;
  gasio::steady_timer timer_;
  int64_t cursor_ = 0;
  GClock::time_point last_write_;
};

class BeastServer : public HttpTransport {
 public:
  BeastServer(HttpRoutes& api, const HttpServerConfig& cfg)
      : cfg(cfg),
        api(api),
        limits(cfg.max_connections, cfg.max_connections_per_address),
        ioc(cfg.threads) {}
  ~BeastServer() override { stop(); }

  int start() override;
  void stop() override;

  // Counts the stream in its routes (`own`: a reply's own, else the server's) and, for its own
  // routes, hooks their messages to the streams' wake-up.
  bool add_watcher(const std::shared_ptr<BeastConnection>& c,
                   const std::shared_ptr<const HttpRoutes>& own);

  const HttpServerConfig& cfg;
  HttpRoutes& api;
  HttpConnectionLimits limits;        // at accept
  std::atomic<bool> stopping{false};  // connections close; no keep-alive, no more stream writes

 private:
  void accept();
  void on_accept(gbeast::error_code ec, GTcp::socket socket);
  void refuse(GTcp::socket& socket, const std::string& why);
  void wake_watchers();

  std::mutex watch_mu_;
  std::vector<std::weak_ptr<BeastConnection>> watchers_;
  std::vector<std::weak_ptr<const HttpRoutes>> own_streams_;  // their hooks are cleared at stop
  std::atomic<bool> wake_pending_{false};
  std::atomic<bool> stop_called_{false};
  // Destroyed first (declared last): its pending handlers own the connections.
  gasio::io_context ioc;
  std::optional<GTcp::acceptor> acceptor_;
  std::optional<gasio::steady_timer> retry_;
  std::vector<std::thread> threads_;
};

// ---- connection ----

BeastConnection::BeastConnection(BeastServer& server, GTcp::socket socket, std::string peer)
    : srv_(server),
      cfg_(server.cfg),
      stream_(std::move(socket)),
      peer_(std::move(peer)),
      buffer_(server.cfg.max_header_bytes + server.cfg.max_body),
      timer_(stream_.get_executor()) {}

BeastConnection::~BeastConnection() {
  if (watching_) stream_routes().remove_watcher();
  srv_.limits.release(peer_);
}

void BeastConnection::start() {
  gasio::dispatch(stream_.get_executor(), [self = shared_from_this()] { self->wait_request(); });
}

// Idle until the first bytes of a request (the idle deadline), then the request deadline.
void BeastConnection::wait_request(gbeast::error_code, size_t) {
  parser_.reset();
  if (buffer_.size() > 0) return on_first_bytes({}, 0);
  stream_.expires_after(beast_seconds(cfg_.idle_timeout_s));
  stream_.async_read_some(buffer_.prepare(std::min<size_t>(1024, buffer_.max_size())),
                          then(&BeastConnection::on_first_bytes));
}

void BeastConnection::on_first_bytes(gbeast::error_code ec, size_t n) {
  if (ec) return close();
  buffer_.commit(n);
  parser_.emplace();
  head_ = false;
  parser_->header_limit(static_cast<uint32_t>(cfg_.max_header_bytes));
  parser_->body_limit(cfg_.max_body);
  // One deadline for the header and the body together: trickling cannot stretch it.
  stream_.expires_after(beast_seconds(cfg_.request_timeout_s));
  ghttp::async_read_header(stream_, buffer_, *parser_, then(&BeastConnection::on_header));
}

void BeastConnection::on_header(gbeast::error_code ec, size_t) {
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
  if (parser_->is_done()) return on_request({}, 0);
  if (gbeast::iequals(req[ghttp::field::expect], "100-continue"))
    return write("HTTP/1.1 100 Continue\r\n\r\n", &BeastConnection::read_body);
  read_body({}, 0);
}

void BeastConnection::read_body(gbeast::error_code ec, size_t) {
  if (ec) return close();
  ghttp::async_read(stream_, buffer_, *parser_, then(&BeastConnection::on_request));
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

void BeastConnection::on_request(gbeast::error_code ec, size_t) {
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
  if (reply.events) return start_events(reply.stream);
  send(reply, req.keep_alive() && !srv_.stopping);
}

// The answer; then the next request, or (keep_alive false) the end of the connection.
void BeastConnection::send(const HttpReply& reply, bool keep_alive) {
  const bool header = parser_ && parser_->is_header_done();
  const int minor = header && parser_->get().version() == 10 ? 0 : 1;
  write(http_response_text(reply, minor, keep_alive, head_),
        keep_alive ? &BeastConnection::wait_request : &BeastConnection::linger_close);
}

// Writes `text` under the write deadline; `next` runs after it (close() on an error).
void BeastConnection::write(std::string text, Next next) {
  out_ = std::move(text);
  after_write_ = next;
  stream_.expires_after(beast_seconds(cfg_.write_timeout_s));
  gasio::async_write(stream_, gasio::buffer(out_), then(&BeastConnection::on_written));
}

void BeastConnection::on_written(gbeast::error_code ec, size_t) {
  if (ec) return close();
  (this->*after_write_)({}, 0);
}

// After an answer that ends the connection (its request's body perhaps unread): stop sending,
// then read and drop what the client still sends (1 s, 1 MiB at most) before closing, so that
// the answer is not lost to a reset.
void BeastConnection::linger_close(gbeast::error_code, size_t) {
  gbeast::error_code ignored;
  stream_.socket().shutdown(GTcp::socket::shutdown_send, ignored);
  stream_.expires_after(std::chrono::seconds(1));
  buffer_.clear();
  drain({}, 0);
}

void BeastConnection::drain(gbeast::error_code ec, size_t n) {
  buffer_.clear();
  drained_ += n;
  if (ec || drained_ > (1u << 20)) return close();
  stream_.async_read_some(buffer_.prepare(std::min<size_t>(4096, buffer_.max_size())),
                          then(&BeastConnection::drain));
}

void BeastConnection::close(gbeast::error_code, size_t) {
  gbeast::error_code ignored;
  stream_.socket().shutdown(GTcp::socket::shutdown_both, ignored);
  stream_.close();
  timer_.cancel();
}

// ---- event stream ----

const HttpRoutes& BeastConnection::stream_routes() const {
  return own_stream_ ? *own_stream_ : srv_.api;
}

void BeastConnection::start_events(std::shared_ptr<const HttpRoutes> own) {
  own_stream_ = std::move(own);
  if (!srv_.add_watcher(shared_from_this(), own_stream_))
    return send(
        http_error_reply(503, fmt::format("too many watchers (at most {})", cfg_.max_watchers)),
        false);
  watching_ = true;
  const int minor = parser_->get().version() == 10 ? 0 : 1;
  chunked_ = minor == 1;  // HTTP/1.0: the stream ends with the connection
  const std::string first = stream_routes().stream_hello(cursor_);
  last_write_ = GClock::now();
  write(http_stream_head_text(minor) + (chunked_ ? http_chunk(first) : first),
        &BeastConnection::pump);
}

// Sends what was published since the cursor, a ping after ping_s of silence, or waits on the
// timer until the next message (poke) or the ping is due; at the session's end the last chunk.
void BeastConnection::pump(gbeast::error_code, size_t) {
  waiting_ = false;
  if (srv_.stopping) return close();
  bool closed = false;
  std::string text = stream_routes().stream_news(cursor_, closed);
  if (closed) {  // what was published before the stop still goes out, then the stream's end
    if (!chunked_)
      return text.empty() ? linger_close() : write(std::move(text), &BeastConnection::linger_close);
    return write((text.empty() ? "" : http_chunk(text)) + http_chunk(""),
                 &BeastConnection::linger_close);
  }
  if (text.empty()) {
    const auto due = last_write_ + beast_seconds(cfg_.ping_s);
    if (GClock::now() < due) {
      waiting_ = true;
      timer_.expires_at(due);
      timer_.async_wait(then(&BeastConnection::pump));
      return;
    }
    text = ": ping\n\n";
  }
  last_write_ = GClock::now();
  write(chunked_ ? http_chunk(text) : std::move(text), &BeastConnection::pump);
}

void BeastConnection::poke() {
  gasio::post(stream_.get_executor(), [self = shared_from_this()] {
    if (self->waiting_) self->timer_.cancel();
  });
}

// ---- server ----

bool BeastServer::add_watcher(const std::shared_ptr<BeastConnection>& c,
                              const std::shared_ptr<const HttpRoutes>& own) {
  if (!(own ? own->add_watcher() : api.add_watcher())) return false;
  std::lock_guard lk(watch_mu_);
  std::erase_if(watchers_, [](const auto& w) { return w.expired(); });
  watchers_.push_back(c);
  if (own) {
    std::erase_if(own_streams_, [](const auto& w) { return w.expired(); });
    own_streams_.push_back(own);
    own->set_message_hook([this] { wake_watchers(); });
  }
  return true;
}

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
  const std::string peer = beast_client_address(socket).to_string();
  std::string why;
  if (limits.admit(peer, why)) {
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
  const std::string text = http_response_text(http_error_reply(503, why), 1, false, false);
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
  api.set_message_hook([this] { wake_watchers(); });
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
  if (stop_called_.exchange(true)) return;
  // A session that has stopped ends its streams itself: each watcher is sent what was published
  // before the stop (the run's or episode's last frames and record) and then the stream's end.
  // Up to a second for those writes, so that `--exit-when-done` does not cut them off; then
  // the I/O threads stop whatever is left.
  if (!threads_.empty() && api.streams_ending())
    for (int i = 0; i < 100 && api.watchers() > 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  stopping = true;
  api.set_message_hook({});
  ioc.stop();
  for (std::thread& t : threads_) t.join();
  threads_.clear();
  // No I/O thread runs now to set a hook again: the routes of the streams that are still alive
  // (their owner may outlive the server) stop calling into it.
  std::lock_guard lk(watch_mu_);
  for (const auto& w : own_streams_)
    if (auto r = w.lock()) r->set_message_hook({});
  own_streams_.clear();
}

}  // namespace

std::unique_ptr<HttpTransport> make_http_transport(HttpRoutes& api,
                                                   const HttpServerConfig& config) {
  return std::make_unique<BeastServer>(api, config);
}

}  // namespace gairl
