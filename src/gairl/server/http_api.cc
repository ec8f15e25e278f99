// HttpApi: routes, token and Origin checks, Content-Type and JSON bodies, config bounds.
#include "gairl/server/http_api.h"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "gairl/core/error.h"
#include "gairl/server/json_body.h"
#include "gairl/server/live_session.h"

namespace gairl {

namespace {

// The page's files: only these are served (never a listing, never node_modules/).
const HttpFiles kHttpStatic = {
    {"/", {"index.html", "text/html; charset=utf-8"}},
    {"/index.html", {"index.html", "text/html; charset=utf-8"}},
    {"/app.js", {"app.js", "text/javascript; charset=utf-8"}},
    {"/scene.js", {"scene.js", "text/javascript; charset=utf-8"}},
    {"/style.css", {"style.css", "text/css; charset=utf-8"}},
};

std::string http_lower(std::string_view s) {
  std::string out(s);
  for (char& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return out;
}

std::string_view http_trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

int http_hex(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

const HttpFiles& http_live_page_routes() { return kHttpStatic; }

bool http_same(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char d = 0;
  for (size_t i = 0; i < a.size(); ++i) d |= static_cast<unsigned char>(a[i] ^ b[i]);
  return d == 0;
}

std::string http_query_value(std::string_view query, std::string_view key) {
  while (!query.empty()) {
    const size_t amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view() : query.substr(amp + 1);
    const size_t eq = pair.find('=');
    if (pair.substr(0, eq) != key || eq == std::string_view::npos) continue;
    std::string out;
    const std::string_view v = pair.substr(eq + 1);
    for (size_t i = 0; i < v.size(); ++i) {
      if (v[i] == '%' && i + 2 < v.size() && http_hex(v[i + 1]) >= 0 && http_hex(v[i + 2]) >= 0) {
        out += static_cast<char>(http_hex(v[i + 1]) * 16 + http_hex(v[i + 2]));
        i += 2;
      } else {
        out += v[i] == '+' ? ' ' : v[i];
      }
    }
    return out;
  }
  return "";
}

bool http_is_json_type(std::string_view type) {
  const size_t semi = type.find(';');
  if (http_lower(http_trim(type.substr(0, semi))) != "application/json") return false;
  if (semi == std::string_view::npos) return true;
  std::string param = http_lower(http_trim(type.substr(semi + 1)));
  return param == "charset=utf-8" || param == "charset=\"utf-8\"";
}

std::string http_cut(std::string_view s, size_t n) {
  return s.size() <= n ? std::string(s) : std::string(s.substr(0, n)) + "…";
}

HttpReply http_json_reply(int status, const nlohmann::json& j) {
  HttpReply r;
  r.status = status;
  r.content_type = "application/json";
  r.body = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  return r;
}

std::string_view http_bearer(std::string_view authorization) {
  constexpr std::string_view bearer = "Bearer ";
  if (authorization.size() <= bearer.size() || authorization.substr(0, bearer.size()) != bearer)
    return {};
  return authorization.substr(bearer.size());
}

// Bound to another address on request: the page is then loaded from that host.
bool http_origin_ok(const HttpRequestView& r, int port) {
  if (!r.has_origin) return true;
  const std::string p = std::to_string(port);
  if (r.origin == "http://127.0.0.1:" + p || r.origin == "http://localhost:" + p ||
      r.origin == "http://[::1]:" + p)
    return true;
  return !r.host.empty() && r.origin == "http://" + std::string(r.host);
}

const std::vector<std::pair<std::string, std::string>>& http_common_headers() {
  static const std::vector<std::pair<std::string, std::string>> h = {
      {"Cache-Control", "no-store"},
      {"X-Content-Type-Options", "nosniff"},
      // The token is in the page's address: never send it on as a Referer.
      {"Referrer-Policy", "no-referrer"},
      {"X-Frame-Options", "DENY"},
  };
  return h;
}

HttpReply http_error_reply(int status, const std::string& message) {
  return http_json_reply(status, {{"error", message}, {"status", status}});
}

namespace {
const char* http_reason(int status) {
  switch (status) {
    case 200:
      return "OK";
    case 204:
      return "No Content";
    case 400:
      return "Bad Request";
    case 401:
      return "Unauthorized";
    case 403:
      return "Forbidden";
    case 404:
      return "Not Found";
    case 405:
      return "Method Not Allowed";
    case 409:
      return "Conflict";
    case 413:
      return "Content Too Large";
    case 431:
      return "Request Header Fields Too Large";
    case 503:
      return "Service Unavailable";
    default:
      return status < 500 ? "Client Error" : "Server Error";
  }
}

std::string http_head_lines(int status, int minor, const HttpReply& r) {
  std::string t = fmt::format("HTTP/1.{} {} {}\r\n", minor, status, http_reason(status));
  for (const auto& [k, v] : http_common_headers()) t += k + ": " + v + "\r\n";
  for (const auto& [k, v] : r.headers) t += k + ": " + v + "\r\n";
  if (!r.content_type.empty()) t += "Content-Type: " + r.content_type + "\r\n";
  return t;
}
}  // namespace

std::string http_response_text(const HttpReply& r, int minor, bool keep_alive, bool head) {
  std::string t = http_head_lines(r.status, minor, r);
  if (r.status != 204) t += fmt::format("Content-Length: {}\r\n", r.body.size());
  if (!keep_alive)
    t += "Connection: close\r\n";
  else if (minor == 0)
    t += "Connection: keep-alive\r\n";
  t += "\r\n";
  if (!head && r.status != 204) t += r.body;
  return t;
}

std::string http_stream_head_text(int minor) {
  HttpReply r;
  r.content_type = "text/event-stream";
  r.headers.emplace_back("X-Accel-Buffering", "no");
  return http_head_lines(200, minor, r) + (minor >= 1 ? "Transfer-Encoding: chunked\r\n" : "") +
         "Connection: close\r\n\r\n";
}

std::string http_chunk(std::string_view data) {
  return fmt::format("{:x}\r\n{}\r\n", data.size(), data);  // empty: "0\r\n\r\n", the last
}

bool HttpConnectionLimits::admit(const std::string& address, std::string& why) {
  std::lock_guard lk(mu_);
  if (total_ >= max_total_) {
    why = fmt::format("too many connections (at most {})", max_total_);
    return false;
  }
  auto it = per_address_.try_emplace(address, 0).first;
  if (it->second >= max_per_address_) {
    why = fmt::format("too many connections from {} (at most {})", address, max_per_address_);
    return false;
  }
  ++it->second;
  ++total_;
  return true;
}

void HttpConnectionLimits::release(const std::string& address) {
  std::lock_guard lk(mu_);
  --total_;
  auto it = per_address_.find(address);
  if (it != per_address_.end() && --it->second <= 0) per_address_.erase(it);
}

HttpFiles http_read_files(const std::filesystem::path& dir, const HttpFiles& routes) {
  HttpFiles files;
  for (const auto& [route, file] : routes) {
    const std::filesystem::path p = dir / file.first;
    std::ifstream in(p, std::ios::binary);
    if (!in) throw IoError(fmt::format("{}: the page's file cannot be read", p.string()));
    std::ostringstream ss;
    ss << in.rdbuf();
    files[route] = {ss.str(), file.second};
  }
  return files;
}

HttpReply http_file_reply(const HttpFiles& files, const HttpRequestView& r, std::string_view path) {
  if (const auto f = files.find(std::string(path)); f != files.end()) {
    if (r.method != "GET" && r.method != "HEAD")
      return http_error_reply(405, std::string(path) + " answers GET only");
    HttpReply res;
    res.content_type = f->second.second;
    res.body = f->second.first;
    res.headers.emplace_back("Content-Security-Policy",
                             "default-src 'self'; img-src 'self' data:; frame-ancestors 'none'");
    return res;
  }
  if (path == "/favicon.ico") {
    HttpReply res;
    res.status = 204;
    return res;
  }
  return http_error_reply(404, "no such page: " + http_cut(path, 100));
}

HttpApi::HttpApi(LiveSession& session, const HttpServerConfig& config)
    : session_(session),
      token_(config.token),
      max_watchers_(config.max_watchers),
      files_(http_read_files(config.web_dir, kHttpStatic)) {}

bool HttpApi::authorised(const HttpRequestView& r, std::string_view query) const {
  const std::string_view bearer = http_bearer(r.authorization);
  if (!bearer.empty() && http_same(bearer, token_)) return true;
  return http_same(http_query_value(query, "token"), token_);
}

HttpReply HttpApi::handle(const HttpRequestView& r) const {
  const size_t q = r.target.find('?');
  const std::string_view path = r.target.substr(0, q);
  const std::string_view query = q == std::string_view::npos ? "" : r.target.substr(q + 1);
  const bool get = r.method == "GET" || r.method == "HEAD";
  if (path.substr(0, 5) == "/api/") {
    if (!authorised(r, query)) {
      HttpReply e = http_error_reply(401,
                                     "a valid session token is required (the token= in the "
                                     "address gairl serve printed, or Authorization: Bearer …)");
      e.headers.emplace_back("WWW-Authenticate", "Bearer");
      return e;
    }
    if (!get && !http_origin_ok(r, port_.load()))
      return http_error_reply(403,
                              "requests from origin " + http_cut(r.origin, 100) + " are refused");
    return route_api(r, path);
  }
  return http_file_reply(files_, r, path);
}

HttpReply HttpApi::route_api(const HttpRequestView& r, std::string_view path) const {
  const std::string where = std::string(r.method.substr(0, 8)) + " " + http_cut(path, 40);
  const bool post = path == "/api/feedback" || path == "/api/control";
  if (!post && path != "/api/state" && path != "/api/events")
    return http_error_reply(404, "no such route: " + where);
  if (post != (r.method == "POST") || (!post && r.method != "GET"))
    return http_error_reply(405,
                            std::string(path) + " answers " + (post ? "POST" : "GET") + " only");
  try {
    if (path == "/api/events") {
      HttpReply res;
      res.events = true;
      return res;
    }
    if (path == "/api/state") return http_json_reply(200, session_.state());
    if (!http_is_json_type(r.content_type))
      throw ConfigError(fmt::format(
          "{}: Content-Type must be application/json (optionally ; charset=utf-8), got '{}'", where,
          http_cut(r.content_type, 60)));
    const nlohmann::json body = parse_json_body(r.body, where);
    return http_json_reply(
        200, path == "/api/feedback" ? session_.feedback(body) : session_.control(body));
  } catch (const ConfigError& e) {
    return http_error_reply(400, e.what());
  } catch (const InvalidState& e) {
    return http_error_reply(409, e.what());
  } catch (const std::exception& e) {
    return http_error_reply(500, where + ": " + e.what());
  }
}

std::string HttpApi::stream_hello(int64_t& cursor) const {
  std::string out = "retry: 1000\n\n";  // EventSource reconnects one second after a drop
  for (const std::string& m : session_.hello(cursor)) out += m;
  return out;
}

std::string HttpApi::stream_news(int64_t& cursor, bool& closed) const {
  std::string out;
  for (const std::string& m : session_.wait_messages(cursor, std::chrono::milliseconds(0), closed))
    out += m;
  return out;
}

bool HttpApi::add_watcher() const {
  // Counted before the check so that many clients arriving at once cannot all slip in.
  if (session_.watchers.fetch_add(1) >= max_watchers_) {
    session_.watchers.fetch_sub(1);
    return false;
  }
  return true;
}

void HttpApi::remove_watcher() const { session_.watchers.fetch_sub(1); }

int HttpApi::watchers() const { return session_.watchers.load(); }

bool HttpApi::streams_ending() const { return session_.stopped(); }

void HttpApi::set_message_hook(std::function<void()> hook) const {
  session_.set_message_hook(std::move(hook));
}

}  // namespace gairl
