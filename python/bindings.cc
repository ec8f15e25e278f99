// The Python module _gairl: errors, conversions, and the environments (one, and a batch stepped
// in C++ with the GIL released). The Gymnasium-facing classes are Python (python/gairl/); this
// file only exposes the C++ objects they wrap. Policies, datasets and the feedback log are in
// bindings_data.cc.
#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "gairl/core/error.h"
#include "gairl/core/paths.h"
#include "gairl/envs/env.h"
#include "gairl/envs/registry.h"
#include "python/bindings.h"
#include "python/step_pool.h"

namespace gairl::py_bind {

nlohmann::json to_json(py::handle value, const std::string& what) {
  if (value.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(value)) return value.cast<bool>();
  if (py::isinstance<py::int_>(value)) {
    // Non-negative integers as unsigned, as nlohmann's parser reads them from a file: readers
    // that ask is_number_unsigned() (a recorded seed) then accept what Python hands them.
    if (value.cast<py::int_>() >= py::int_(0)) return value.cast<uint64_t>();
    return value.cast<int64_t>();
  }
  if (py::isinstance<py::float_>(value)) return value.cast<double>();
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::isinstance<py::dict>(value)) {
    nlohmann::json out = nlohmann::json::object();
    for (auto [k, v] : value.cast<py::dict>()) {
      if (!py::isinstance<py::str>(k))
        throw ConfigError(fmt::format("{}: keys must be strings, got {}", what,
                                      py::repr(k).cast<std::string>()));
      const auto key = k.cast<std::string>();
      out[key] = to_json(v, what + "." + key);
    }
    return out;
  }
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    nlohmann::json out = nlohmann::json::array();
    size_t i = 0;
    for (py::handle v : value) out.push_back(to_json(v, fmt::format("{}[{}]", what, i++)));
    return out;
  }
  if (py::hasattr(value, "tolist") && py::hasattr(value, "dtype"))  // NumPy scalar or array
    return to_json(value.attr("tolist")(), what);
  throw ConfigError(fmt::format("{}: expected None, bool, int, float, str, list or dict, got {}",
                                what, py::str(value.get_type().attr("__name__")).cast<std::string>()));
}

py::object from_json(const nlohmann::json& value) {
  switch (value.type()) {
    case nlohmann::json::value_t::null:
      return py::none();
    case nlohmann::json::value_t::boolean:
      return py::bool_(value.get<bool>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(value.get<int64_t>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(value.get<uint64_t>());
    case nlohmann::json::value_t::number_float:
      return py::float_(value.get<double>());
    case nlohmann::json::value_t::string:
      return py::str(value.get<std::string>());
    case nlohmann::json::value_t::array: {
      py::list out;
      for (const auto& v : value) out.append(from_json(v));
      return py::object(std::move(out));
    }
    case nlohmann::json::value_t::object: {
      py::dict out;
      for (const auto& [k, v] : value.items()) out[py::str(k)] = from_json(v);
      return py::object(std::move(out));
    }
    default:
      return py::none();  // binary and discarded values do not occur in gairl's documents
  }
}

py::array_t<float> vec_to_numpy(const Vec& v) {
  py::array_t<float> out(static_cast<py::ssize_t>(v.size()));
  if (v.size() > 0) std::memcpy(out.mutable_data(), v.data(), sizeof(float) * v.size());
  return out;
}

py::array_t<float> columns_to_numpy(const Mat& m) {
  py::array_t<float> out({static_cast<py::ssize_t>(m.cols()), static_cast<py::ssize_t>(m.rows())});
  if (m.size() > 0) std::memcpy(out.mutable_data(), m.data(), sizeof(float) * m.size());
  return out;
}

py::dict space_to_py(const Space& s) {
  py::dict d;
  if (s.is_discrete()) {
    d["kind"] = "discrete";
    d["n"] = s.n();
  } else {
    d["kind"] = "box";
    d["low"] = vec_to_numpy(s.low());
    d["high"] = vec_to_numpy(s.high());
  }
  return d;
}

Action action_from_py(const Space& space, py::handle value, const std::string& what) {
  if (space.is_discrete()) {
    // An int (or NumPy integer: __index__), not a bool; one outside the space is rejected by
    // Space::check, with its message, when the environment steps.
    if (!PyBool_Check(value.ptr()) && PyIndex_Check(value.ptr())) {
      const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(value.ptr()));
      if (!index) throw py::error_already_set();
      int overflow = 0;
      const long long i = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
      using Limits = std::numeric_limits<int>;
      if (overflow == 0 && i >= Limits::min() && i <= Limits::max())
        return Action::discrete(static_cast<int>(i));
    }
    throw InvalidAction(fmt::format("{}: expected an integer in {}, got {}", what,
                                    space.describe(), py::repr(value).cast<std::string>()));
  }
  const auto arr = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(value);
  if (!arr || arr.ndim() != 1 || arr.shape(0) != space.dim())
    throw InvalidAction(fmt::format("{}: expected a float32 array of shape ({},) in {}, got {}",
                                    what, space.dim(), space.describe(),
                                    py::repr(value).cast<std::string>()));
  return Action::box(Eigen::Map<const Vec>(arr.data(), space.dim()));
}

py::object action_to_py(const Action& a) {
  if (a.is_discrete()) return py::int_(a.index);
  return vec_to_numpy(a.values);
}

namespace {

py::dict spec_to_py(const EnvSpec& s) {
  py::dict d;
  d["id"] = s.id;
  d["max_episode_steps"] = s.max_episode_steps > 0 ? py::object(py::int_(s.max_episode_steps))
                                                    : py::object(py::none());
  d["reward_threshold"] = s.reward_threshold != 0 ? py::object(py::float_(s.reward_threshold))
                                                   : py::object(py::none());
  return d;
}

// One environment: the object gairl.make's Python class wraps.
class PyEnvCore {
 public:
  PyEnvCore(const std::string& id, py::handle options)
      : env_(make_env(id, to_json(options, id + " options"))) {}

  py::array_t<float> reset(std::optional<uint64_t> seed) {
    return vec_to_numpy(seed ? env_->reset(*seed) : env_->reset());
  }
  py::array_t<float> reset_replay(py::handle episode) {
    return vec_to_numpy(env_->reset_replay(to_json(episode, env_->id() + " replay episode")));
  }
  // Gymnasium's (obs, reward, terminated, truncated, info), info a fresh empty dict.
  py::tuple step(py::handle action) {
    StepResult r = env_->step(action_from_py(env_->action_space(), action, what_action_));
    return py::make_tuple(vec_to_numpy(r.obs), r.reward, r.terminated, r.truncated, py::dict());
  }
  const Env& env() const { return *env_; }

 private:
  std::unique_ptr<Env> env_;
  std::string what_action_ = env_->id() + " action";  // error context, built once
};

// num_envs copies of one task stepped together; an episode that ends is reset at once
// (Gymnasium 0.29's autoreset), its last observation returned beside the new one.
class PyVectorCore {
 public:
  PyVectorCore(const std::string& id, int num_envs, py::handle options, int threads) {
    if (num_envs < 1)
      throw ConfigError(fmt::format("{}: num_envs must be at least 1, got {}", id, num_envs));
    if (threads < 1)
      throw ConfigError(fmt::format("{}: threads must be at least 1, got {}", id, threads));
    const nlohmann::json opts = to_json(options, id + " options");
    for (int i = 0; i < num_envs; ++i) envs_.push_back(make_env(id, opts));
    pool_ = std::make_unique<StepPool>(std::min(threads, num_envs));
    const Space& space = first().action_space();
    acts_.assign(envs_.size(), space.is_discrete() ? Action::discrete(0)
                                                   : Action::box(Vec::Zero(space.dim())));
    final_obs_.assign(envs_.size() * static_cast<size_t>(obs_dim()), 0.f);
    what_actions_ = first().id() + " actions";
  }
  int threads() const { return pool_->threads(); }

  int num_envs() const { return static_cast<int>(envs_.size()); }
  const Env& first() const { return *envs_.front(); }
  int obs_dim() const { return first().observation_space().dim(); }

  py::array_t<float> reset(const std::vector<std::optional<uint64_t>>& seeds) {
    if (seeds.size() != envs_.size())
      throw ConfigError(fmt::format("{}: reset needs {} seeds (one per environment), got {}",
                                    first().id(), envs_.size(), seeds.size()));
    py::array_t<float> obs({num_envs(), obs_dim()});
    float* o = obs.mutable_data();
    const size_t d = static_cast<size_t>(obs_dim());
    py::gil_scoped_release nogil;
    pool_->run(envs_.size(), [&](size_t i) {
      const Vec v = seeds[i] ? envs_[i]->reset(*seeds[i]) : envs_[i]->reset();
      std::memcpy(o + i * d, v.data(), sizeof(float) * v.size());
    });
    return obs;
  }

  // Gymnasium 0.29's (obs, rewards, terminated, truncated, info): fresh arrays on every call;
  // info is {} unless some episode ended (final_info_dict).
  py::tuple step(py::handle actions) {
    parse_actions(actions);
    const py::ssize_t n = num_envs(), d = obs_dim();
    py::array_t<float> obs({n, d});
    py::array_t<double> rewards(n);
    py::array_t<bool> terminated(n), truncated(n);
    float* o = obs.mutable_data();
    float* f = final_obs_.data();
    double* r = rewards.mutable_data();
    bool* te = terminated.mutable_data();
    bool* tr = truncated.mutable_data();
    {
      py::gil_scoped_release nogil;
      pool_->run(static_cast<size_t>(n), [&](size_t i) {
        StepResult s = envs_[i]->step(acts_[i]);
        r[i] = s.reward;
        te[i] = s.terminated;
        tr[i] = s.truncated;
        if (s.terminated || s.truncated) {
          std::memcpy(f + i * d, s.obs.data(), sizeof(float) * d);
          s.obs = envs_[i]->reset();
        }
        std::memcpy(o + i * d, s.obs.data(), sizeof(float) * d);
      });
    }
    return py::make_tuple(obs, rewards, terminated, truncated, final_info_dict(te, tr));
  }

 private:
  // Empty unless an episode ended; then "final_observation" and "final_info" (object arrays: the
  // ended episode's last observation, a fresh float32 array, and its info {} at those indices,
  // None elsewhere) and their masks "_final_observation", "_final_info" (two bool arrays).
  py::dict final_info_dict(const bool* te, const bool* tr) const {
    py::dict info;
    const py::ssize_t n = num_envs(), d = obs_dim();
    bool any = false;
    for (py::ssize_t i = 0; i < n && !any; ++i) any = te[i] || tr[i];
    if (!any) return info;
    py::array_t<bool> mask(n), mask2(n);
    bool* m = mask.mutable_data();
    for (py::ssize_t i = 0; i < n; ++i) m[i] = te[i] || tr[i];
    std::memcpy(mask2.mutable_data(), m, sizeof(bool) * static_cast<size_t>(n));
    const std::vector<py::ssize_t> shape{n};
    py::array last_obs(object_dtype_, shape), last_info(object_dtype_, shape);
    auto** lo = static_cast<PyObject**>(last_obs.mutable_data());
    auto** li = static_cast<PyObject**>(last_info.mutable_data());
    for (py::ssize_t i = 0; i < n; ++i) {
      py::object ob = py::none(), in = py::none();
      if (m[i]) {
        py::array_t<float> row(d);
        std::memcpy(row.mutable_data(), final_obs_.data() + i * d, sizeof(float) * d);
        ob = std::move(row);
        in = py::dict();
      }
      // NumPy zero-fills a new object array (NULL slots); release whatever is there all the same.
      PyObject* old_obs = std::exchange(lo[i], ob.release().ptr());
      PyObject* old_info = std::exchange(li[i], in.release().ptr());
      Py_XDECREF(old_obs);
      Py_XDECREF(old_info);
    }
    info["final_observation"] = last_obs;
    info["_final_observation"] = mask;
    info["final_info"] = last_info;
    info["_final_info"] = mask2;
    return info;
  }

  // Every action is checked before any environment steps, so a bad batch changes nothing. The
  // actions go into acts_ (kept across calls: no allocation per step).
  void parse_actions(py::handle actions) {
    const Space& space = first().action_space();
    const std::string& what = what_actions_;
    const auto n = static_cast<size_t>(num_envs());
    if (space.is_discrete()) {
      const py::array arr = py::array::ensure(actions);
      if (!arr || arr.ndim() != 1 || static_cast<size_t>(arr.shape(0)) != n ||
          (arr.dtype().kind() != 'i' && arr.dtype().kind() != 'u'))
        throw InvalidAction(fmt::format("{}: expected an integer array of shape ({},), got {}",
                                        what, n, py::repr(actions).cast<std::string>()));
      const auto ints = py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(arr);
      for (size_t i = 0; i < n; ++i) {
        const int64_t v = ints.data()[i];
        if (v < 0 || v >= space.n())  // also the values an int would not hold
          throw InvalidAction(fmt::format("{}[{}]: index {} is outside {} (expected 0 … {})", what,
                                          i, v, space.describe(), space.n() - 1));
        acts_[i].index = static_cast<int>(v);
      }
      return;
    }
    const auto arr = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(actions);
    if (!arr || arr.ndim() != 2 || static_cast<size_t>(arr.shape(0)) != n ||
        arr.shape(1) != space.dim())
      throw InvalidAction(fmt::format("{}: expected a float32 array of shape ({}, {}), got {}",
                                      what, n, space.dim(), py::repr(actions).cast<std::string>()));
    for (size_t i = 0; i < n; ++i)
      acts_[i].values = Eigen::Map<const Vec>(arr.data() + i * space.dim(), space.dim());
    for (size_t i = 0; i < n; ++i)
      if (!space.contains(acts_[i])) space.check(acts_[i], fmt::format("{}[{}]", what, i));
  }

  std::vector<std::unique_ptr<Env>> envs_;
  std::unique_ptr<StepPool> pool_;
  std::vector<Action> acts_;      // the batch being stepped, one per environment
  std::vector<float> final_obs_;  // num_envs x obs_dim: the last observations of ended episodes
  std::string what_actions_;      // error context, built once
  py::dtype object_dtype_ = py::dtype("O");
};

}  // namespace

void bind_envs(py::module_& m) {
  m.def("env_ids", &env_ids, "Every environment id gairl.make accepts.");
  m.def("add_data_root", [](const std::string& root) { add_data_root(root); }, py::arg("root"),
        "Searches ROOT (laid out as share/gairl/: web/, mujoco/) for data files after "
        "$GAIRL_DATA_DIR; the package adds its own share/ folder.");
  m.def("find_data", [](const std::string& rel) { return find_data(rel).string(); },
        py::arg("rel"), "Where a data file such as 'web/index.html' is found (IoError naming "
        "every place searched when none has it).");
  py::class_<PyEnvCore>(m, "EnvCore", "One C++ environment (wrapped by gairl.make's class).")
      .def(py::init<const std::string&, py::handle>(), py::arg("id"), py::arg("options"))
      .def("reset", &PyEnvCore::reset, py::arg("seed") = py::none())
      .def("reset_replay", &PyEnvCore::reset_replay, py::arg("episode"))
      .def("step", &PyEnvCore::step, py::arg("action"))
      .def("render_rgb", [](const PyEnvCore& e, int w, int h) { return render_rgb(e.env(), w, h); })
      .def_property_readonly("spec", [](const PyEnvCore& e) { return spec_to_py(e.env().spec()); })
      .def_property_readonly("observation_space",
                             [](const PyEnvCore& e) { return space_to_py(e.env().observation_space()); })
      .def_property_readonly("action_space",
                             [](const PyEnvCore& e) { return space_to_py(e.env().action_space()); })
      .def_property_readonly("elapsed_steps", [](const PyEnvCore& e) { return e.env().elapsed_steps(); });
  py::class_<PyVectorCore>(m, "VectorCore", "num_envs C++ environments stepped together.")
      .def(py::init<const std::string&, int, py::handle, int>(), py::arg("id"),
           py::arg("num_envs"), py::arg("options"), py::arg("threads") = 1)
      .def("reset", &PyVectorCore::reset, py::arg("seeds"))
      .def("step", &PyVectorCore::step, py::arg("actions"))
      .def_property_readonly("num_envs", &PyVectorCore::num_envs)
      .def_property_readonly("threads", &PyVectorCore::threads)
      .def_property_readonly("spec", [](const PyVectorCore& v) { return spec_to_py(v.first().spec()); })
      .def_property_readonly("observation_space",
                             [](const PyVectorCore& v) { return space_to_py(v.first().observation_space()); })
      .def_property_readonly("action_space",
                             [](const PyVectorCore& v) { return space_to_py(v.first().action_space()); });
}

}  // namespace gairl::py_bind

PYBIND11_MODULE(_gairl, m) {
  namespace py = pybind11;
  m.doc() = "gairl's C++ core (import gairl, not this module)";
  // Base first: pybind11 tries translators newest first, so the subclasses are matched before it.
  auto& error = py::register_exception<gairl::Error>(m, "Error", PyExc_RuntimeError);
  py::register_exception<gairl::InvalidAction>(m, "InvalidAction", error.ptr());
  py::register_exception<gairl::InvalidState>(m, "InvalidState", error.ptr());
  py::register_exception<gairl::ConfigError>(m, "ConfigError", error.ptr());
  py::register_exception<gairl::IoError>(m, "IoError", error.ptr());
  py::register_exception<gairl::TrainingDiverged>(m, "TrainingDiverged", error.ptr());
  py::register_exception<gairl::ShapeError>(m, "ShapeError", error.ptr());
  gairl::py_bind::bind_envs(m);
  gairl::py_bind::bind_data(m);
  gairl::py_bind::bind_custom_env(m);
  gairl::py_bind::bind_train(m);
  gairl::py_bind::bind_experiment(m);
  gairl::py_bind::bind_serve(m);
}
