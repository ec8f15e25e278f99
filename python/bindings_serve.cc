// The Python module _gairl: `gairl serve` in the background (gairl.serve, python/gairl/serving.py).
// serve() runs on a thread of its own; ServeOptions::on_session hands this handle the session,
// and presses, state and stop go through the same LiveSession calls as the page's HTTP routes
// (POST /api/feedback, GET /api/state), so a press from Python is credited and logged as a page
// press and answered only once the feedback log holds it on disk. Every call into the session is
// made with the GIL released (a Python environment's step and scene() take it on the session's
// threads).
#include <fmt/format.h>

#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "gairl/core/error.h"
#include "gairl/server/live_session.h"
#include "gairl/server/serve.h"
#include "python/bindings.h"

namespace gairl::py_bind {
namespace {

// gairl.serve(feedback=…): the Python source as serve's extra source. An exception the Python
// code raises ends the session as an InvalidState naming the source (not a Python error lost
// on the session's thread).
class PyServeFeedback final : public FeedbackSource {
 public:
  PyServeFeedback(std::unique_ptr<FeedbackSource> inner, std::string tag)
      : inner_(std::move(inner)), tag_(std::move(tag)) {}
  void observe(const ShownStep& step) override {
    py::gil_scoped_acquire gil;
    try {
      inner_->observe(step);
    } catch (py::error_already_set& e) {
      throw InvalidState(fmt::format("gairl.serve: the feedback source {} failed on episode {} "
                                     "step {}: {}",
                                     tag_, step.episode, step.step, e.what()));
    }
  }
  std::vector<FeedbackEvent> take_feedback() override { return inner_->take_feedback(); }
  void start_part2() override {
    py::gil_scoped_acquire gil;
    try {
      inner_->start_part2();
    } catch (py::error_already_set& e) {
      throw InvalidState(fmt::format("gairl.serve: the feedback source {} failed in "
                                     "start_part2(): {}",
                                     tag_, e.what()));
    }
  }

 private:
  std::unique_ptr<FeedbackSource> inner_;
  std::string tag_;
};

// The tag of a Python feedback source in the web log: its `name`, else its class's name.
std::string serve_feedback_tag(py::handle source) {
  const py::object name = py::getattr(source, "name", py::none());
  if (!name.is_none()) {
    if (!py::isinstance<py::str>(name) || name.cast<std::string>().empty())
      throw ConfigError(fmt::format("gairl.serve feedback: the source's name must be a non-empty "
                                    "string, got {}",
                                    py::repr(name).cast<std::string>()));
    return name.cast<std::string>();
  }
  return py::str(source.get_type().attr("__name__")).cast<std::string>();
}

ServeOptions serve_options_from_py(py::dict d) {
  ServeOptions o;
  o.config = d["config"].cast<std::string>();
  o.overrides = d["overrides"].cast<std::vector<std::string>>();
  o.bind = d["bind"].cast<std::string>();
  o.port = d["port"].cast<int>();
  o.fps = d["fps"].cast<double>();
  o.pace = d["pace"].cast<std::string>();
  o.minutes = d["minutes"].cast<double>();
  o.part1_share = d["part1_share"].cast<double>();
  o.wait_start = d["wait_start"].cast<bool>();
  o.out = d["out"].cast<std::string>();
  o.resume = d["resume"].cast<std::string>();
  o.replay = d["replay"].cast<std::string>();
  o.watch = d["watch"].cast<std::string>();
  o.simulated = d["simulated"].cast<bool>();
  o.credit = d["credit"].cast<std::string>();
  o.max_watchers = d["max_watchers"].cast<int>();
  o.episodes = d["episodes"].cast<int>();
  o.exit_when_done = d["exit_when_done"].cast<bool>();
  o.seed = d["seed"].cast<uint64_t>();
  o.handle_signals = false;  // Python keeps its own Ctrl-C; stop() ends the session
  if (!d["feedback"].is_none()) {
    o.feedback_tag = serve_feedback_tag(d["feedback"]);
    o.feedback = [src = share_py_object(d["feedback"]),
                  tag = o.feedback_tag](const std::string& env) {
      py::gil_scoped_acquire gil;
      return std::unique_ptr<FeedbackSource>(
          std::make_unique<PyServeFeedback>(feedback_source_from_py(*src, env), tag));
    };
  }
  return o;
}

class PyServeHandle {
 public:
  explicit PyServeHandle(ServeOptions o) {
    o.on_session = [this](LiveSession* s) {
      std::lock_guard lk(mu_);
      session_ = s;
    };
    o.on_ready = [this](const std::string& url, int port) {
      std::lock_guard lk(mu_);
      url_ = url;
      port_ = port;
      cv_.notify_all();
    };
    thread_ = std::thread([this, o = std::move(o)] {
      std::exception_ptr error;
      try {
        serve(o);
      } catch (...) {
        error = std::current_exception();
      }
      std::lock_guard lk(mu_);
      error_ = error;
      done_ = true;
      cv_.notify_all();
    });
  }
  ~PyServeHandle() {
    py::gil_scoped_release nogil;
    stop_and_join();
  }

  // Until the page is served (its address) or serve() failed (its error raised).
  void wait_ready() {
    py::gil_scoped_release nogil;
    std::unique_lock lk(mu_);
    cv_.wait(lk, [&] { return done_ || !url_.empty(); });
    if (url_.empty()) rethrow_locked();
  }
  std::string url() const {
    std::lock_guard lk(mu_);
    return url_;
  }
  int port() const {
    std::lock_guard lk(mu_);
    return port_;
  }
  bool running() const {
    std::lock_guard lk(mu_);
    return !done_;
  }

  py::object state() {
    nlohmann::json j;
    {
      py::gil_scoped_release nogil;
      std::lock_guard lk(mu_);
      j = session_ ? session_->state() : nlohmann::json{{"status", "ended"}};
    }
    return from_json(j);
  }

  // The last frame the page was sent (its "id" is the step_id presses name); None before one.
  py::object last_frame() {
    nlohmann::json frame;
    {
      py::gil_scoped_release nogil;
      std::lock_guard lk(mu_);
      if (session_) frame = last_frame_locked();
    }
    return frame.is_null() ? py::object(py::none()) : from_json(frame);
  }

  // A press as POST /api/feedback makes it: on `step_id` (None: the last frame sent), at the
  // session's present time.
  py::object press(double value, std::optional<int64_t> step_id) {
    nlohmann::json ack;
    {
      py::gil_scoped_release nogil;
      std::lock_guard lk(mu_);
      if (!session_) throw InvalidState("gairl.serve: press(): the session has ended");
      nlohmann::json body = {{"value", value}, {"client_time", session_->now()}};
      if (!step_id) {
        const nlohmann::json frame = last_frame_locked();
        if (frame.is_null())
          throw InvalidState("gairl.serve: press(): no frame has been shown yet to credit");
        body["step_id"] = frame["id"];
      } else {
        body["step_id"] = *step_id;
      }
      ack = session_->feedback(body);
    }
    return from_json(ack);
  }

  // Ends the session (as Ctrl-C does on the command line) and waits for serve() to return;
  // raises serve()'s error, if it failed.
  void stop() {
    {
      py::gil_scoped_release nogil;
      stop_and_join();
    }
    std::lock_guard lk(mu_);
    rethrow_locked();
  }

  // Waits (up to timeout_s; < 0: no limit) for serve() to end by itself (exit_when_done,
  // episodes); true when it has.
  bool wait(double timeout_s) {
    py::gil_scoped_release nogil;
    std::unique_lock lk(mu_);
    const auto ended = [&] { return done_; };
    if (timeout_s < 0)
      cv_.wait(lk, ended);
    else
      cv_.wait_for(lk, std::chrono::duration<double>(timeout_s), ended);
    return done_;
  }

 private:
  nlohmann::json last_frame_locked() const {
    int64_t cursor = 0;
    for (const std::string& m : session_->hello(cursor)) {
      const std::string head = "event: frame\ndata: ";
      if (m.rfind(head, 0) != 0) continue;
      return nlohmann::json::parse(m.substr(head.size()), nullptr, false);
    }
    return nullptr;
  }
  void stop_and_join() {
    {
      std::lock_guard lk(mu_);
      if (session_) session_->stop();
    }
    if (thread_.joinable()) thread_.join();
  }
  void rethrow_locked() {
    if (!error_) return;
    std::exception_ptr e = error_;
    error_ = nullptr;
    std::rethrow_exception(e);
  }

  mutable std::mutex mu_;
  std::condition_variable cv_;
  LiveSession* session_ = nullptr;
  std::string url_;
  int port_ = 0;
  bool done_ = false;
  std::exception_ptr error_;
  std::thread thread_;
};

}  // namespace

void bind_serve(py::module_& m) {
  py::class_<PyServeHandle>(m, "ServeHandle")
      .def(py::init([](py::dict options) {
             auto h = std::make_unique<PyServeHandle>(serve_options_from_py(options));
             h->wait_ready();
             return h;
           }),
           py::arg("options"))
      .def_property_readonly("url", &PyServeHandle::url)
      .def_property_readonly("port", &PyServeHandle::port)
      .def_property_readonly("running", &PyServeHandle::running)
      .def("state", &PyServeHandle::state)
      .def("last_frame", &PyServeHandle::last_frame)
      .def("press", &PyServeHandle::press, py::arg("value"), py::arg("step_id") = py::none())
      .def("stop", &PyServeHandle::stop)
      .def("wait", &PyServeHandle::wait, py::arg("timeout_s") = -1.0);
}

}  // namespace gairl::py_bind
