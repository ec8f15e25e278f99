// `gairl serve`: a bad --out fails before the address is printed, and --resume continues a session
// killed (SIGKILL) in the middle of its run, computing the run again with the feedback it had been
// given; both feedback logs keep every earlier line and the run finishes.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>

#include "../pipeline/tiny_run.h"
#include "gairl/core/error.h"
#include "gairl/feedback/feedback_log.h"
#include "gairl/server/serve.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

fs::path serve_test_dir(const std::string& name) {
  const fs::path d =
      fs::path(::testing::TempDir()) / ("gairl-serve-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(d);
  return d;
}

// A run of a few seconds at 500 fps (the pipeline tests' tiny run).
ServeOptions serve_test_options() {
  ServeOptions o;
  o.overrides = testing::tiny_run_settings();
  o.port = 0;
  o.fps = 500;
  o.pace = "display";  // lockstep: the run's own steps shown (what --resume computes again)
  o.credit = "shown";
  o.exit_when_done = true;
  o.handle_signals = false;
  return o;
}

// One HTTP/1.1 request on a plain socket; the response body ("" when nothing answered).
std::string serve_test_http(int port, const std::string& method, const std::string& target,
                            const std::string& body = "") {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  ::inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return "";
  }
  std::string req = method + " " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n";
  if (!body.empty())
    req +=
        "Content-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) + "\r\n";
  req += "\r\n" + body;
  bool sent = ::send(fd, req.data(), req.size(), MSG_NOSIGNAL) == static_cast<ssize_t>(req.size());
  std::string res;
  char buf[4096];
  for (ssize_t n; sent && (n = ::recv(fd, buf, sizeof buf, 0)) > 0;) res.append(buf, n);
  ::close(fd);
  const size_t head = res.find("\r\n\r\n");
  return head == std::string::npos ? "" : res.substr(head + 4);
}

std::string serve_test_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Up to the end of the last complete line (what a reader keeps of a log written when killed).
std::string complete_lines(const std::string& s) { return s.substr(0, s.rfind('\n') + 1); }

TEST(ServeResume, BadOutFailsBeforeTheAddressIsPrinted) {
  const fs::path dir = serve_test_dir("bad-out");
  fs::create_directories(dir / "full");
  std::ofstream(dir / "full" / "x") << "x";
  std::ofstream(dir / "file") << "x";
  ServeOptions o = serve_test_options();
  bool ready = false;
  o.on_ready = [&](const std::string&, int) { ready = true; };
  for (const fs::path& out : {dir / "full", dir / "file" / "sub"}) {
    o.out = out.string();
    EXPECT_THROW(serve(o), ConfigError) << out;
  }
  o.out.clear();
  o.resume = (dir / "full").string();  // no run-N folder there
  EXPECT_THROW(serve(o), ConfigError);
  EXPECT_FALSE(ready);
  fs::remove_all(dir);
}

TEST(ServeResume, AKilledSessionResumesAndItsLogsKeepEveryEarlierEvent) {
  const fs::path dir = serve_test_dir("killed");
  const fs::path run = dir / "run-0";
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {  // the session: no gtest macros, leave with _exit
    ::close(fds[0]);
    ServeOptions o = serve_test_options();
    o.out = dir.string();
    o.on_ready = [&](const std::string& url, int) {
      const std::string line = url + "\n";
      if (::write(fds[1], line.data(), line.size()) < 0) ::_exit(4);
    };
    try {
      serve(o);
    } catch (...) {
      ::_exit(3);
    }
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string url;
  for (char c; ::read(fds[0], &c, 1) == 1 && c != '\n';) url += c;
  ::close(fds[0]);
  ASSERT_EQ(url.rfind("http://127.0.0.1:", 0), 0u) << url;
  const int port = std::stoi(url.substr(17));
  const std::string token = url.substr(url.find("token=") + 6);
  // Presses on the frames shown, until the run has logged some of them, then the kill.
  int presses = 0;
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (std::chrono::steady_clock::now() < deadline) {
    const nlohmann::json s = nlohmann::json::parse(
        serve_test_http(port, "GET", "/api/state?token=" + token), nullptr, false);
    const int64_t frames = s.is_object() ? s.value("frames", int64_t{0}) : 0;
    if (frames > 20) {
      const nlohmann::json press = {
          {"value", presses % 2 ? 1 : -1}, {"step_id", frames - 1}, {"client_time", presses}};
      const nlohmann::json r = nlohmann::json::parse(
          serve_test_http(port, "POST", "/api/feedback?token=" + token, press.dump()), nullptr,
          false);
      if (r.is_object() && r.value("ok", false)) ++presses;
    }
    if (presses >= 8 && fs::exists(run / "feedback.jsonl") &&
        load_feedback_log(run / "feedback.jsonl").events.size() >= 3)
      break;
    std::this_thread::sleep_for(30ms);
  }
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the session ended before it was killed: " << status;
  ASSERT_GE(presses, 8);
  ASSERT_GE(load_feedback_log(run / "feedback.jsonl").events.size(), 3u);  // the run took some
  const std::string web_before = complete_lines(serve_test_file(run / "feedback-web.jsonl"));
  const std::string run_before = complete_lines(serve_test_file(run / "feedback.jsonl"));
  const LoadedFeedbackLog web_log = load_feedback_log(run / "feedback-web.jsonl");
  ASSERT_EQ(web_log.events.size(), static_cast<size_t>(presses));
  ASSERT_FALSE(fs::exists(run / "summary.json"));

  ServeOptions o = serve_test_options();
  bool ready = false;
  o.on_ready = [&](const std::string&, int) { ready = true; };
  o.resume = dir.string();
  o.overrides.push_back("alpha=0.5");  // not the session's settings: refused before serving
  try {
    serve(o);
    ADD_FAILURE() << "other settings were accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("'alpha' differs"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(ready);
  o.overrides.pop_back();
  serve(o);  // the run computed again, then live to its end (nobody presses)
  EXPECT_TRUE(ready);
  EXPECT_TRUE(fs::exists(run / "summary.json"));
  EXPECT_FALSE(fs::exists(dir / "run-1"));
  const std::string web_after = serve_test_file(run / "feedback-web.jsonl");
  const std::string run_after = serve_test_file(run / "feedback.jsonl");
  EXPECT_EQ(web_after.substr(0, web_before.size()), web_before);
  EXPECT_EQ(run_after.substr(0, run_before.size()), run_before);
  // Every press acknowledged before the kill reached the run's log, those it had not taken yet
  // included.
  std::set<int64_t> logged;
  for (const FeedbackEvent& e : load_feedback_log(run / "feedback.jsonl").events)
    logged.insert(e.press);
  for (const FeedbackEvent& e : web_log.events) EXPECT_TRUE(logged.count(e.press)) << e.press;
  const nlohmann::json summary = nlohmann::json::parse(std::ifstream(run / "summary.json"));
  EXPECT_EQ(summary["feedback"]["events"].get<int>(), presses);
  // A finished session is not resumed again.
  EXPECT_THROW(serve(o), ConfigError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gairl
