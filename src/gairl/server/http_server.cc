// HttpServer: routes, token and Origin checks, body limits and the SSE stream of `gairl serve`.
#include "gairl/server/http_server.h"

#include <arpa/inet.h>
#include <fmt/format.h>
#include <httplib.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <thread>
#include <utility>

#include "gairl/core/error.h"

namespace gairl {

// A served file of the page (outside the anonymous namespace: HttpServer::Impl holds them).
struct StaticFile {
  std::string body;
  std::string mime;
};

namespace {

// The page's files: only these are served (never a listing, never node_modules/).
const std::map<std::string, std::pair<std::string, std::string>> kStatic = {
    {"/", {"index.html", "text/html; charset=utf-8"}},
    {"/index.html", {"index.html", "text/html; charset=utf-8"}},
    {"/app.js", {"app.js", "text/javascript; charset=utf-8"}},
    {"/scene.js", {"scene.js", "text/javascript; charset=utf-8"}},
    {"/style.css", {"style.css", "text/css; charset=utf-8"}},
};

// Equal-time comparison, so the token cannot be guessed byte by byte from response times.
bool same(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char d = 0;
  for (size_t i = 0; i < a.size(); ++i) d |= static_cast<unsigned char>(a[i] ^ b[i]);
  return d == 0;
}

void set_common_headers(httplib::Response& res) {
  res.set_header("Cache-Control", "no-store");
  res.set_header("X-Content-Type-Options", "nosniff");
  // The token is in the page's address: never send it on as a Referer.
  res.set_header("Referrer-Policy", "no-referrer");
  res.set_header("X-Frame-Options", "DENY");
}

void json_reply(httplib::Response& res, int status, const nlohmann::json& j) {
  res.status = status;
  res.set_content(j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace),
                  "application/json");
}

void error_reply(httplib::Response& res, int status, const std::string& message) {
  json_reply(res, status, {{"error", message}, {"status", status}});
}

}  // namespace

struct HttpServer::Impl {
  LiveSession& session;
  HttpServerConfig cfg;
  httplib::Server svr;
  std::map<std::string, StaticFile> files;
  std::thread thread;
  std::atomic<bool> stopping{false};
  int port = -1;

  Impl(LiveSession& s, HttpServerConfig c) : session(s), cfg(std::move(c)) {}

  bool authorised(const httplib::Request& req) const {
    const std::string auth = req.get_header_value("Authorization");
    const std::string bearer = "Bearer ";
    if (auth.size() > bearer.size() && auth.compare(0, bearer.size(), bearer) == 0 &&
        same(auth.substr(bearer.size()), cfg.token))
      return true;
    return req.has_param("token") && same(req.get_param_value("token"), cfg.token);
  }

  // A POST from a page of another origin (a site the user visits that targets this port) is
  // refused; requests without Origin (curl, scripts) carry the token and are allowed.
  bool origin_ok(const httplib::Request& req) const {
    if (!req.has_header("Origin")) return true;
    const std::string origin = req.get_header_value("Origin");
    const std::string p = std::to_string(port);
    if (origin == "http://127.0.0.1:" + p || origin == "http://localhost:" + p ||
        origin == "http://[::1]:" + p)
      return true;
    // Bound to another address on request: the page is then loaded from that host.
    const std::string host = req.get_header_value("Host");
    return !host.empty() && origin == "http://" + host;
  }

  template <class F>
  void guarded(const httplib::Request& req, httplib::Response& res, F&& f) {
    set_common_headers(res);
    try {
      f();
    } catch (const ConfigError& e) {
      error_reply(res, 400, e.what());
    } catch (const InvalidState& e) {
      error_reply(res, 409, e.what());
    } catch (const std::exception& e) {
      error_reply(res, 500, std::string(req.path) + ": " + e.what());
    }
  }

  nlohmann::json body_json(const httplib::Request& req, const std::string& what) const {
    const std::string type = req.get_header_value("Content-Type");
    if (type.rfind("application/json", 0) != 0)
      throw ConfigError(what + ": Content-Type must be application/json");
    try {
      return nlohmann::json::parse(req.body);
    } catch (const nlohmann::json::parse_error& e) {
      throw ConfigError(what + ": malformed JSON (" + e.what() + ")");
    }
  }

  void routes() {
    svr.set_payload_max_length(cfg.max_body);
    svr.set_keep_alive_timeout(2);
    const int threads = cfg.threads > 0 ? cfg.threads : 2 * cfg.max_watchers + 8;
    svr.new_task_queue = [threads] {
      return new httplib::ThreadPool(static_cast<size_t>(threads));
    };

    svr.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
      if (req.path.rfind("/api/", 0) != 0) return httplib::Server::HandlerResponse::Unhandled;
      set_common_headers(res);
      if (!authorised(req)) {
        res.set_header("WWW-Authenticate", "Bearer");
        error_reply(res, 401,
                    "a valid session token is required (the token= in the address "
                    "gairl serve printed, or Authorization: Bearer …)");
        return httplib::Server::HandlerResponse::Handled;
      }
      if (req.method != "GET" && req.method != "HEAD" && !origin_ok(req)) {
        error_reply(res, 403,
                    "requests from origin " + req.get_header_value("Origin") + " are refused");
        return httplib::Server::HandlerResponse::Handled;
      }
      return httplib::Server::HandlerResponse::Unhandled;
    });

    for (const auto& [route, file] : kStatic) {
      const std::string name = file.first;
      svr.Get(route, [this, name](const httplib::Request&, httplib::Response& res) {
        set_common_headers(res);
        res.set_header("Content-Security-Policy",
                       "default-src 'self'; img-src 'self' data:; frame-ancestors 'none'");
        const StaticFile& f = files.at(name);
        res.set_content(f.body, f.mime.c_str());
      });
    }
    svr.Get("/favicon.ico",
            [](const httplib::Request&, httplib::Response& res) { res.status = 204; });

    svr.Get("/api/state", [this](const httplib::Request& req, httplib::Response& res) {
      guarded(req, res, [&] { json_reply(res, 200, session.state()); });
    });
    svr.Post("/api/feedback", [this](const httplib::Request& req, httplib::Response& res) {
      guarded(req, res, [&] {
        json_reply(res, 200, session.feedback(body_json(req, "POST /api/feedback")));
      });
    });
    svr.Post("/api/control", [this](const httplib::Request& req, httplib::Response& res) {
      guarded(req, res,
              [&] { json_reply(res, 200, session.control(body_json(req, "POST /api/control"))); });
    });
    svr.Get("/api/events", [this](const httplib::Request& req, httplib::Response& res) {
      set_common_headers(res);
      // Counted before the check so that many clients arriving at once cannot all slip in.
      if (session.watchers.fetch_add(1) >= cfg.max_watchers) {
        session.watchers.fetch_sub(1);
        error_reply(res, 503, fmt::format("too many watchers (at most {})", cfg.max_watchers));
        return;
      }
      struct Stream {
        int64_t cursor = 0;
        std::vector<std::string> pending;
        std::chrono::steady_clock::time_point last_write = std::chrono::steady_clock::now();
      };
      auto st = std::make_shared<Stream>();
      // EventSource reconnects one second after a drop.
      st->pending.push_back("retry: 1000\n\n");
      for (std::string& m : session.hello(st->cursor)) st->pending.push_back(std::move(m));
      (void)req;
      res.set_header("X-Accel-Buffering", "no");
      res.set_chunked_content_provider(
          "text/event-stream",
          [this, st](size_t, httplib::DataSink& sink) {
            if (stopping) return false;
            if (st->pending.empty()) {
              bool closed = false;
              st->pending =
                  session.wait_messages(st->cursor, std::chrono::milliseconds(250), closed);
              if (closed || stopping) return false;
            }
            const auto now = std::chrono::steady_clock::now();
            if (st->pending.empty()) {
              if (std::chrono::duration<double>(now - st->last_write).count() < cfg.ping_s)
                return true;
              st->pending.push_back(": ping\n\n");
            }
            for (const std::string& m : st->pending)
              if (!sink.write(m.data(), m.size())) return false;
            st->pending.clear();
            st->last_write = now;
            return true;
          },
          [this](bool) { session.watchers.fetch_sub(1); });
    });
  }
};

HttpServer::HttpServer(LiveSession& session, HttpServerConfig config)
    : impl_(std::make_unique<Impl>(session, std::move(config))) {
  if (impl_->cfg.token.size() < 16)
    throw ConfigError("HttpServer: the session token must have at least 16 characters");
  if (impl_->cfg.max_watchers < 1)
    throw ConfigError(fmt::format("--max-watchers must be >= 1 (got {})", impl_->cfg.max_watchers));
  for (const auto& [route, file] : kStatic) {
    (void)route;
    if (impl_->files.count(file.first)) continue;
    const std::filesystem::path p = impl_->cfg.web_dir / file.first;
    std::ifstream in(p, std::ios::binary);
    if (!in) throw IoError(fmt::format("{}: the page's file cannot be read", p.string()));
    std::ostringstream ss;
    ss << in.rdbuf();
    impl_->files[file.first] = StaticFile{ss.str(), file.second};
  }
  impl_->routes();
}

HttpServer::~HttpServer() { stop(); }

int HttpServer::start() {
  Impl& m = *impl_;
  if (m.port >= 0) return m.port;
  if (m.cfg.port == 0) {
    m.port = m.svr.bind_to_any_port(m.cfg.bind);
  } else {
    m.port = m.svr.bind_to_port(m.cfg.bind, m.cfg.port) ? m.cfg.port : -1;
  }
  if (m.port < 0)
    throw IoError(fmt::format("cannot listen on {}:{} (address in use or not available)",
                              m.cfg.bind, m.cfg.port));
  m.thread = std::thread([&m] { m.svr.listen_after_bind(); });
  // stop() only reaches a server that is running: wait for the listener to be up.
  for (int i = 0; i < 5000 && !m.svr.is_running(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return m.port;
}

void HttpServer::stop() {
  Impl& m = *impl_;
  m.stopping = true;
  if (m.thread.joinable()) {
    m.svr.stop();
    m.thread.join();
  }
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
