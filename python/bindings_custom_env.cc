// The Python module _gairl, third part: your own environment and your own feedback. A Python
// object with Gymnasium's Env API becomes a C++ Env (PyCallbackEnv, calling back into Python
// with the GIL taken per call) registered under an id for as long as a CustomEnvHandle lives,
// so every trainer and the whole pipeline make it by id; a Python gairl.FeedbackSource becomes
// a C++ FeedbackSource (PyCallbackFeedback) for gairl.run(feedback=…).
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cmath>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "gairl/core/error.h"
#include "gairl/core/rng.h"
#include "gairl/envs/custom_envs.h"
#include "gairl/envs/env.h"
#include "gairl/envs/registry.h"
#include "gairl/envs/scene_json.h"
#include "gairl/feedback/feedback_event.h"
#include "gairl/server/frame_image.h"
#include "python/bindings.h"

namespace gairl::py_bind {

SharedPyObject share_py_object(py::object o) {
  return SharedPyObject(new py::object(std::move(o)), [](py::object* p) {
    py::gil_scoped_acquire gil;
    delete p;
  });
}

namespace {

std::string py_type_name(py::handle o) {
  return py::str(o.get_type().attr("__name__")).cast<std::string>();
}

// {"kind": "discrete", "n"} or {"kind": "box", "low", "high"}: space_to_py's inverse.
Space space_from_py(py::handle value, const std::string& what) {
  const py::dict d = py::reinterpret_borrow<py::dict>(value);
  const auto kind = d["kind"].cast<std::string>();
  if (kind == "discrete") {
    const int n = d["n"].cast<int>();
    if (n < 1) throw ConfigError(fmt::format("{}: Discrete(n) needs n >= 1, got {}", what, n));
    return Space::discrete(n);
  }
  using Floats = py::array_t<float, py::array::c_style | py::array::forcecast>;
  const auto low = Floats::ensure(d["low"]), high = Floats::ensure(d["high"]);
  if (!low || !high || low.ndim() != 1 || high.ndim() != 1 || low.shape(0) != high.shape(0) ||
      low.shape(0) < 1)
    throw ConfigError(fmt::format("{}: a Box must be one-dimensional, shape (d,) with d >= 1",
                                  what));
  const auto dim = static_cast<Eigen::Index>(low.shape(0));
  return Space::box(Eigen::Map<const Vec>(low.data(), dim), Eigen::Map<const Vec>(high.data(), dim));
}

// A Python Gymnasium environment as a C++ Env. Seeding: a reset after Env::reset(seed) (which
// reseeds the Env's generator, seen as its state differing from the one the last reset left)
// calls the Python reset(seed=d) with d drawn from that generator; a reset that continues the
// stream calls the Python reset() without a seed, which continues the Python environment's own
// stream (Gymnasium's rule). The same seed gives the same episodes on every run, and the Python
// environment builds its generator only when seeded (NumPy's default_rng(seed) costs ~18 us).
class PyCallbackEnv final : public Env, public FramePicture {
 public:
  PyCallbackEnv(EnvSpec spec, Space obs, Space act, py::object env)
      : Env(std::move(spec), std::move(obs), std::move(act)),
        env_(std::move(env)),
        reset_(env_.attr("reset")),
        step_(env_.attr("step")),
        scene_(py::hasattr(env_, "scene") ? py::object(env_.attr("scene"))
                                          : py::object(py::none())),
        render_(scene_.is_none() && renders_rgb_arrays(env_) ? py::object(env_.attr("render"))
                                                             : py::object(py::none())) {}

  ~PyCallbackEnv() override {
    py::gil_scoped_acquire gil;
    try {
      if (py::hasattr(env_, "close")) env_.attr("close")();
    } catch (const py::error_already_set&) {  // a destructor must not throw; close() is a courtesy
    }
    reset_ = step_ = scene_ = render_ = env_ = py::object();
  }

  // The environment's scene() (a dict in Scene::to_json's form, docs/python.md) when it has
  // one: what the live page and render() draw; else an empty scene.
  Scene scene() const override {
    py::gil_scoped_acquire gil;
    if (scene_.is_none()) return Scene{};
    const std::string what = id() + ": scene()";
    return scene_from_json(to_json(scene_(), what), what);
  }

  // Without scene(): its render() frame (rgb_array), which the live page shows instead.
  std::optional<RgbImage> frame_picture() const override {
    if (render_.is_none()) return std::nullopt;
    py::gil_scoped_acquire gil;
    return render_frame();
  }

 protected:
  Vec reset_impl() override {
    std::optional<uint64_t> seed;
    if (!last_engine_ || rng().engine() != *last_engine_) seed = rng().next_u64();
    last_engine_ = rng().engine();
    py::gil_scoped_acquire gil;
    const py::object r = seed ? reset_(py::arg("seed") = *seed) : reset_();
    if (!py::isinstance<py::tuple>(r) || py::len(r) != 2)
      throw InvalidState(fmt::format("{}: reset() must return (obs, info) as Gymnasium's does, got {}",
                                     id(), py::repr(r).cast<std::string>()));
    return observation(r.cast<py::tuple>()[0], "reset()");
  }

  StepResult step_impl(const Action& action) override {
    Action a = action;  // finite values outside the Box reach step() clipped, inside its bounds
    if (!a.is_discrete()) a.values = a.values.cwiseMax(action_space().low()).cwiseMin(action_space().high());
    py::gil_scoped_acquire gil;
    const py::object r = step_(action_to_py(a));
    if (!py::isinstance<py::tuple>(r) || py::len(r) != 5)
      throw InvalidState(fmt::format(
          "{}: step() must return (obs, reward, terminated, truncated, info) as Gymnasium 0.26+ "
          "does, got {}",
          id(), py::repr(r).cast<std::string>()));
    const auto t = r.cast<py::tuple>();
    StepResult s;
    s.obs = observation(t[0], "step()");
    s.reward = PyFloat_AsDouble(t[1].ptr());
    if (PyErr_Occurred()) {
      PyErr_Clear();
      throw InvalidState(fmt::format("{}: step() returned the reward {}; expected a number", id(),
                                     py::repr(t[1]).cast<std::string>()));
    }
    s.terminated = py::bool_(t[2]);
    s.truncated = py::bool_(t[3]);
    return s;
  }

 private:
  Vec observation(py::handle o, const char* call) const {
    const int d = observation_space().dim();
    const auto arr = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(o);
    if (!arr || arr.ndim() != 1 || arr.shape(0) != d)
      throw ShapeError(fmt::format("{}: {} returned the observation {}; the observation space is {}",
                                   id(), call, py::repr(o).cast<std::string>(),
                                   observation_space().describe()));
    Vec v = Eigen::Map<const Vec>(arr.data(), d);
    if (!v.allFinite())
      throw InvalidState(fmt::format("{}: {} returned a non-finite observation {}", id(), call,
                                     py::repr(o).cast<std::string>()));
    return v;
  }

  // An environment without scene() shows its render() frames when it renders RGB arrays: it has
  // render() and its render_mode (if it has one) is "rgb_array".
  static bool renders_rgb_arrays(const py::object& env) {
    if (!py::hasattr(env, "render")) return false;
    if (!py::hasattr(env, "render_mode")) return true;
    const py::object mode = env.attr("render_mode");
    return py::isinstance<py::str>(mode) && mode.cast<std::string>() == "rgb_array";
  }

  // render()'s frame, checked: an (H, W, 3) uint8 array (GIL held).
  RgbImage render_frame() const {
    const py::object f = render_();
    const std::string expected = "expected an (H, W, 3) uint8 array of RGB pixels "
                                 "(render_mode=\"rgb_array\")";
    if (!py::isinstance<py::array>(f))
      throw ConfigError(fmt::format("{}: render() returned {}; {}", id(),
                                    py::repr(f).cast<std::string>().substr(0, 80), expected));
    const auto a = py::reinterpret_borrow<py::array>(f);
    if (a.ndim() != 3 || a.shape(2) != 3 || !a.dtype().is(py::dtype::of<uint8_t>())) {
      std::string shape;
      for (py::ssize_t k = 0; k < a.ndim(); ++k)
        shape += (k ? ", " : "") + std::to_string(a.shape(k));
      throw ConfigError(fmt::format("{}: render() returned an array of shape ({}) and dtype {}; {}",
                                    id(), shape, py::str(a.dtype()).cast<std::string>(), expected));
    }
    const auto c = py::array_t<uint8_t, py::array::c_style>::ensure(f);  // a copy if strided
    RgbImage img;
    img.height = static_cast<int>(std::min<py::ssize_t>(c.shape(0), INT32_MAX));
    img.width = static_cast<int>(std::min<py::ssize_t>(c.shape(1), INT32_MAX));
    if (img.height <= kFrameImageLimit && img.width <= kFrameImageLimit)
      img.pixels.assign(c.data(), c.data() + c.size());
    return img;  // a side above the limit: frame_image_scene_json refuses it by its size
  }

  py::object env_, reset_, step_, scene_, render_;
  std::optional<std::mt19937_64> last_engine_;  // the generator as the last reset left it
};

// Registers `make` (a callable returning a fresh Python environment, checked by the Python
// side) under `id` until close(): the registration gairl.run / gairl.demos.record hold.
class CustomEnvHandle {
 public:
  CustomEnvHandle(py::object make, const std::string& id, py::dict info) {
    EnvSpec spec{id, info["max_episode_steps"].cast<int>(), info["reward_threshold"].cast<double>()};
    if (spec.max_episode_steps < 0)
      throw ConfigError(fmt::format("{}: max_episode_steps must be >= 0 (0: none), got {}", id,
                                    spec.max_episode_steps));
    Space obs = space_from_py(info["observation_space"], id + " observation_space");
    Space act = space_from_py(info["action_space"], id + " action_space");
    if (obs.is_discrete())
      throw ConfigError(fmt::format("{}: the observation space must be a Box, not {}", id,
                                    obs.describe()));
    TaskProfile p;
    p.id = id;
    p.feedback_scale = info["feedback_scale"].cast<int>();
    if (p.feedback_scale < 2)
      throw ConfigError(fmt::format("{}: feedback_scale N must be >= 2 (R_h in {{+N, +1, -1, -N}}), "
                                    "got {}", id, p.feedback_scale));
    p.default_alpha = info["alpha"].cast<double>();
    if (!(p.default_alpha >= 0))
      throw ConfigError(fmt::format("{}: alpha must be >= 0, got {}", id, p.default_alpha));
    p.judgement_margin = act.is_discrete() ? 0.0 : kContinuousJudgementMargin;
    p.label_optimal = p.label_suboptimal = id;
    p.entry_point = info["entry_point"].cast<std::string>();
    p.entry_kwargs = nlohmann::json::object();
    p.reference.note = "a custom environment: no reference return";
    registration_ = std::make_unique<CustomEnvRegistration>(
        std::move(p), [make = share_py_object(std::move(make)), spec, obs, act]() {
          py::gil_scoped_acquire gil;
          return std::unique_ptr<Env>(std::make_unique<PyCallbackEnv>(spec, obs, act, (*make)()));
        });
  }

  void close() { registration_.reset(); }
  bool registered() const { return registration_ != nullptr; }

 private:
  std::unique_ptr<CustomEnvRegistration> registration_;
};

// A Python gairl.FeedbackSource: feedback(obs, action, episode, step, info) on every shown step
// returns its presses (None, a value, a dict naming the step, or a list of those).
class PyCallbackFeedback final : public FeedbackSource {
 public:
  PyCallbackFeedback(py::object source, const std::string& env_id)
      : source_(std::move(source)),
        feedback_(source_.attr("feedback")),
        what_(py_type_name(source_) + ".feedback()"),
        scale_(feedback_scale(env_id)),
        origin_(feedback_origin_from_string(
            py::getattr(source_, "origin", py::str("simulated")).cast<std::string>())) {}

  ~PyCallbackFeedback() override {
    py::gil_scoped_acquire gil;
    feedback_ = source_ = py::object();
  }

  void observe(const ShownStep& s) override {
    py::gil_scoped_acquire gil;
    py::dict info;
    info["run"] = s.run;
    info["next_obs"] = vec_to_numpy(s.next_obs);
    info["reward"] = s.reward ? py::object(py::float_(*s.reward)) : py::object(py::none());
    info["terminated"] = s.terminated;
    info["truncated"] = s.truncated;
    info["shown_time"] = s.shown_time;
    const py::object r = feedback_(vec_to_numpy(s.obs), action_to_py(s.action), s.episode, s.step, info);
    if (py::isinstance<py::list>(r) || py::isinstance<py::tuple>(r)) {
      for (py::handle p : r) add_press(p, s);
    } else {
      add_press(r, s);
    }
  }

  std::vector<FeedbackEvent> take_feedback() override {
    std::vector<FeedbackEvent> out;
    out.swap(ready_);
    return out;
  }

  void start_part2() override {
    py::gil_scoped_acquire gil;
    if (py::hasattr(source_, "start_part2")) source_.attr("start_part2")();
  }

 private:
  double press_value(py::handle v) const {
    if (py::isinstance<py::bool_>(v) || !(py::isinstance<py::int_>(v) || py::isinstance<py::float_>(v) ||
                                         py::hasattr(v, "__float__")))
      throw ConfigError(fmt::format("{}: a press value must be a number, got {}", what_,
                                    py::repr(v).cast<std::string>()));
    return v.cast<double>();
  }

  // None or 0: no press; a number: a press on the step shown; a dict {value, episode, step,
  // weight}: a press on an earlier shown step (episode and step default to the one shown).
  void add_press(py::handle p, const ShownStep& s) {
    if (p.is_none()) return;
    FeedbackEvent e;
    e.run = s.run;
    e.episode = s.episode;
    e.step = s.step;
    if (py::isinstance<py::dict>(p)) {
      const auto d = py::reinterpret_borrow<py::dict>(p);
      if (!d.contains("value"))
        throw ConfigError(fmt::format("{}: a press dict needs 'value', got {}", what_,
                                      py::repr(p).cast<std::string>()));
      e.value = press_value(d["value"]);
      if (d.contains("episode")) e.episode = d["episode"].cast<int>();
      if (d.contains("step")) e.step = d["step"].cast<int>();
      if (d.contains("weight")) e.weight = d["weight"].cast<double>();
    } else if (py::isinstance<py::str>(p) || py::isinstance<py::bytes>(p)) {
      throw ConfigError(fmt::format("{}: expected None, a value (+N, +1, -1, -N), a dict "
                                    "{{value, episode, step, weight}} or a list of them, got {}",
                                    what_, py::repr(p).cast<std::string>()));
    } else {
      e.value = press_value(p);
      if (e.value == 0) return;
    }
    check_feedback_value(e.value, scale_, what_ + " value");
    if (!(e.weight > 0 && e.weight <= 1))
      throw ConfigError(fmt::format("{}: weight must be in (0, 1], got {}", what_, e.weight));
    if (e.step_id() > s.id() || e.step < 0 || e.episode < 0)
      throw ConfigError(fmt::format("{}: a press names episode {} step {}, not a step shown so far "
                                    "(the latest is episode {} step {})",
                                    what_, e.episode, e.step, s.episode, s.step));
    e.source = origin_;
    e.time_given = e.time_received = s.shown_time;
    e.press = presses_++;
    e.received_at = s.id();
    ready_.push_back(std::move(e));
  }

  py::object source_, feedback_;
  std::string what_;
  int scale_;
  FeedbackOrigin origin_;
  int64_t presses_ = 0;
  std::vector<FeedbackEvent> ready_;
};

// Steps/s of `steps` random-action steps of a registered or built-in id, stepped from C++ with
// the GIL released (the callback's cost per step, bench/python_custom_env_bench.py).
double time_env_steps(const std::string& id, int64_t steps, uint64_t seed) {
  std::unique_ptr<Env> env = make_env(id);
  py::gil_scoped_release nogil;
  Rng rng(seed);
  const Space& space = env->action_space();
  env->reset(seed);
  const auto t0 = std::chrono::steady_clock::now();
  for (int64_t i = 0; i < steps; ++i) {
    Action a = Action::discrete(0);
    if (space.is_discrete()) {
      a.index = rng.integer(space.n());
    } else {
      a = Action::box(space.low());
      for (Eigen::Index k = 0; k < a.values.size(); ++k)
        a.values[k] = static_cast<float>(rng.uniform(space.low()[k], space.high()[k]));
    }
    const StepResult r = env->step(a);
    if (r.terminated || r.truncated) env->reset();
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return static_cast<double>(steps) / s;  // `env` goes after the GIL is back
}

}  // namespace

std::unique_ptr<FeedbackSource> feedback_source_from_py(py::object source, const std::string& env_id) {
  return std::make_unique<PyCallbackFeedback>(std::move(source), env_id);
}

void bind_custom_env(py::module_& m) {
  py::class_<CustomEnvHandle>(m, "CustomEnvHandle",
                              "A Python environment registered under an id (gairl.custom).")
      .def(py::init<py::object, const std::string&, py::dict>(), py::arg("make"), py::arg("id"),
           py::arg("info"))
      .def("close", &CustomEnvHandle::close)
      .def_property_readonly("registered", &CustomEnvHandle::registered);
  m.def("time_env_steps", &time_env_steps, py::arg("id"), py::arg("steps"), py::arg("seed") = 0,
        "Random-action steps/s of an environment stepped from C++ (benchmarks).");
}

}  // namespace gairl::py_bind
