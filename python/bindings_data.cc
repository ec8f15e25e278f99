// The Python module _gairl, second part: saved policies, demonstration datasets (Minari layout),
// the feedback log and whole GAIRL runs, converted to and from NumPy arrays and Python dicts.
#include <fmt/format.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "gairl/core/error.h"
#include "gairl/envs/registry.h"
#include "gairl/feedback/feedback_log.h"
#include "gairl/imitation/dataset.h"
#include "gairl/pipeline/gairl_trainer.h"
#include "gairl/rl/policy.h"
#include "gairl/rl/run_output.h"
#include "gairl/server/web_feedback.h"
#include "python/bindings.h"

namespace gairl::py_bind {
namespace {

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

// Observations for a policy: (obs_dim,) or (N, obs_dim). Returns the rows; `batched` says which.
std::vector<Vec> policy_inputs(const Policy& p, py::handle obs, bool* batched) {
  const auto arr = FloatArray::ensure(obs);
  const int d = p.observation_space().dim();
  if (!arr || arr.ndim() < 1 || arr.ndim() > 2 || arr.shape(arr.ndim() - 1) != d)
    throw ShapeError(fmt::format("{} policy ({}): observations must have shape ({},) or (N, {}), got {}",
                                 p.algo(), p.env_id(), d, d,
                                 arr ? py::repr(arr.attr("shape")).cast<std::string>()
                                     : py::repr(obs).cast<std::string>()));
  *batched = arr.ndim() == 2;
  const py::ssize_t n = *batched ? arr.shape(0) : 1;
  std::vector<Vec> rows;
  rows.reserve(static_cast<size_t>(n));
  for (py::ssize_t i = 0; i < n; ++i) rows.emplace_back(Eigen::Map<const Vec>(arr.data() + i * d, d));
  return rows;
}

py::object policy_act(const Policy& p, py::handle obs) {
  bool batched = false;
  const std::vector<Vec> rows = policy_inputs(p, obs, &batched);
  if (!batched) return action_to_py(p.act(rows[0]));
  const auto n = static_cast<py::ssize_t>(rows.size());
  if (p.action_space().is_discrete()) {
    py::array_t<int64_t> out(n);
    for (py::ssize_t i = 0; i < n; ++i) out.mutable_data()[i] = p.act(rows[i]).index;
    return py::object(std::move(out));
  }
  const int d = p.action_space().dim();
  py::array_t<float> out({n, static_cast<py::ssize_t>(d)});
  for (py::ssize_t i = 0; i < n; ++i)
    std::memcpy(out.mutable_data() + i * d, p.act(rows[i]).values.data(), sizeof(float) * d);
  return py::object(std::move(out));
}

// The network's output for each observation (Q-values of a DQN policy).
py::array_t<float> policy_outputs(const Policy& p, py::handle obs) {
  bool batched = false;
  const std::vector<Vec> rows = policy_inputs(p, obs, &batched);
  Mat out(p.net().config().sizes.back(), static_cast<Eigen::Index>(rows.size()));
  for (size_t i = 0; i < rows.size(); ++i)
    out.col(static_cast<Eigen::Index>(i)) = p.net().forward(p.net_input(rows[i]));
  if (!batched) return vec_to_numpy(out.col(0));
  return columns_to_numpy(out);
}

void require_kind(const Policy& p, PolicyKind kind, const char* method) {
  if (p.kind() != kind)
    throw InvalidState(fmt::format("{}() needs a {} policy; this {} policy ({}) is {}", method,
                                   policy_kind_name(kind), p.algo(), p.env_id(),
                                   policy_kind_name(p.kind())));
}

void bind_policy(py::module_& m) {
  py::class_<Policy>(m, "PolicyCore", "A saved policy folder (policy.json + model.safetensors).")
      .def_static("load", [](const std::string& dir) { return Policy::load(dir); }, py::arg("folder"))
      .def("act", &policy_act, py::arg("obs"))
      .def("q_values", [](const Policy& p, py::handle obs) {
             require_kind(p, PolicyKind::kQGreedy, "q_values");
             return policy_outputs(p, obs);
           }, py::arg("obs"))
      .def("mean_action", [](const Policy& p, py::handle obs) {
             require_kind(p, PolicyKind::kGaussian, "mean_action");
             return policy_outputs(p, obs);
           }, py::arg("obs"))
      .def("save", [](const Policy& p, const std::string& dir) { p.save(dir); }, py::arg("folder"))
      .def_property_readonly("kind", [](const Policy& p) { return std::string(policy_kind_name(p.kind())); })
      .def_property_readonly("algo", &Policy::algo)
      .def_property_readonly("env_id", &Policy::env_id)
      .def_property_readonly("observation_space", [](const Policy& p) { return space_to_py(p.observation_space()); })
      .def_property_readonly("action_space", [](const Policy& p) { return space_to_py(p.action_space()); })
      .def_property_readonly("extra", [](const Policy& p) { return from_json(p.extra); });
}

py::dict episode_to_py(const Episode& e, int index, bool discrete_actions) {
  const auto T = static_cast<py::ssize_t>(e.steps());
  py::dict d;
  d["id"] = index;
  d["observations"] = columns_to_numpy(e.observations);
  if (discrete_actions) {
    py::array_t<int64_t> a(T);
    for (py::ssize_t t = 0; t < T; ++t) a.mutable_data()[t] = static_cast<int64_t>(e.actions(0, t));
    d["actions"] = a;
  } else {
    d["actions"] = columns_to_numpy(e.actions);
  }
  d["rewards"] = py::array_t<double>(T, e.rewards.data());
  py::array_t<bool> term(T), trunc(T);
  for (py::ssize_t t = 0; t < T; ++t) {
    term.mutable_data()[t] = e.terminations[t] != 0;
    trunc.mutable_data()[t] = e.truncations[t] != 0;
  }
  d["terminations"] = term;
  d["truncations"] = trunc;
  return d;
}

// A (rows, cols) float32 array as a cols x rows column-major matrix; ShapeError naming `what`.
Mat rows_to_columns(py::handle value, py::ssize_t cols, const std::string& what) {
  const auto arr = FloatArray::ensure(value);
  if (!arr || arr.ndim() != 2 || arr.shape(1) != cols)
    throw ShapeError(fmt::format("{}: expected a float32 array of shape (T, {}), got {}", what, cols,
                                 py::repr(value).cast<std::string>()));
  Mat m(cols, arr.shape(0));
  if (m.size() > 0) std::memcpy(m.data(), arr.data(), sizeof(float) * m.size());
  return m;
}

std::vector<uint8_t> flags_from_py(py::handle value) {
  const auto arr = py::array_t<uint8_t, py::array::c_style | py::array::forcecast>::ensure(value);
  if (!arr || arr.ndim() != 1) return {};
  return std::vector<uint8_t>(arr.data(), arr.data() + arr.shape(0));
}

Episode episode_from_py(py::handle ep, const DatasetInfo& info, const std::string& what) {
  if (!py::isinstance<py::dict>(ep))
    throw ConfigError(fmt::format("{}: expected a dict of arrays (or gairl.EpisodeData), got {}", what,
                                  py::repr(ep).cast<std::string>()));
  const py::dict d = py::reinterpret_borrow<py::dict>(ep);
  for (const char* key : {"observations", "actions", "rewards", "terminations", "truncations"})
    if (!d.contains(key)) throw ConfigError(fmt::format("{}: missing '{}'", what, key));
  Episode e;
  e.observations = rows_to_columns(d["observations"], info.observation_space.dim(), what + ".observations");
  const Space& as = info.action_space;
  if (as.is_discrete()) {
    const auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(d["actions"]);
    if (!a || a.ndim() != 1) throw ShapeError(what + ".actions: expected a 1-D integer array");
    e.actions = Eigen::Map<const Mat>(a.data(), 1, a.shape(0));
  } else {
    e.actions = rows_to_columns(d["actions"], as.dim(), what + ".actions");
  }
  const auto r = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(d["rewards"]);
  if (!r || r.ndim() != 1) throw ShapeError(what + ".rewards: expected a 1-D float array");
  e.rewards.assign(r.data(), r.data() + r.shape(0));
  e.terminations = flags_from_py(d["terminations"]);
  e.truncations = flags_from_py(d["truncations"]);
  return e;  // write_dataset checks every length and value against the spaces
}

void bind_dataset(py::module_& m) {
  m.def("read_dataset", [](const std::string& dir) {
    const Dataset d = read_dataset(dir);
    py::list episodes;
    for (size_t i = 0; i < d.episodes.size(); ++i)
      episodes.append(episode_to_py(d.episodes[i], static_cast<int>(i), d.info.action_space.is_discrete()));
    py::dict out;
    out["env_id"] = d.info.env_id;
    out["observation_space"] = space_to_py(d.info.observation_space);
    out["action_space"] = space_to_py(d.info.action_space);
    out["episodes"] = episodes;
    return out;
  }, py::arg("folder"), "Reads and validates a Minari-layout dataset folder.");
  m.def("write_dataset", [](const std::string& dir, const std::string& env_id, py::list episodes,
                            py::dict info) {
    Dataset d;
    d.info = dataset_info_for(*make_env(env_id));
    d.info.dataset_id = info.contains("dataset_id") ? info["dataset_id"].cast<std::string>()
                                                     : fmt::format("gairl/{}/python-v0", env_id);
    const std::pair<const char*, std::string*> fields[] = {
        {"algorithm_name", &d.info.algorithm_name}, {"author", &d.info.author},
        {"author_email", &d.info.author_email},     {"code_permalink", &d.info.code_permalink},
        {"description", &d.info.description}};
    for (const auto& [key, field] : fields)
      if (info.contains(key)) *field = info[key].cast<std::string>();
    for (size_t i = 0; i < episodes.size(); ++i)
      d.episodes.push_back(episode_from_py(episodes[i], d.info, fmt::format("episodes[{}]", i)));
    write_dataset(dir, d);
  }, py::arg("folder"), py::arg("env_id"), py::arg("episodes"), py::arg("info"));
}

void bind_feedback_log(py::module_& m) {
  m.def("load_feedback_log", [](const std::string& path) {
    const LoadedFeedbackLog log = load_feedback_log(path);
    // A web log's presses of serve's own source: their tag, from the control record before each.
    std::map<int64_t, std::string> tags;
    for (const nlohmann::json& c : log.controls)
      if (c.value("control", "") == kSourceControl && c.contains("press") &&
          c["press"].is_number_integer() && c.contains("tag") && c["tag"].is_string())
        tags[c["press"].get<int64_t>()] = c["tag"].get<std::string>();
    py::list events;
    for (const FeedbackEvent& e : log.events) {
      nlohmann::json j = gairl::to_json(e);
      if (auto it = tags.find(e.press); it != tags.end()) j["tag"] = it->second;
      events.append(from_json(j));
    }
    py::dict out;
    out["header"] = from_json(gairl::to_json(log.header));
    out["events"] = events;
    out["torn_tail"] = log.torn_tail;
    out["warning"] = log.warning;
    return out;
  }, py::arg("path"), "Reads a feedback log (JSON Lines).");
}

// gairl.run's progress callback: every progress line of the run (python/gairl/data.py) goes to
// progress(stage, steps, line), with the GIL, on the thread that wrote it; a curve evaluation's
// line ("  dqnd   step    1500  return …", part2.cc and stage_agents.cc) gives the agent and its
// env steps, any other line its stage (the text before ':') and steps None. Ctrl-C, or an
// exception of the callback, throws PyRunStop there: the run ends as a killed one does, its
// folder resumable (its finished stages and agent checkpoints kept).
struct PyRunStop {};

void py_run_progress(PyCallbackGuard& guard, const py::object& callback, const std::string& line) {
  guard.call([&] {
    char name[64];
    long long steps = 0;
    if (std::sscanf(line.c_str(), " %63s step %lld return", name, &steps) == 2) {
      callback(std::string(name), steps, line);
    } else {
      const size_t colon = line.find(':');
      callback(line.substr(0, colon == std::string::npos ? 0 : colon), py::none(), line);
    }
  });
  if (guard.failed()) throw PyRunStop{};
}

// `gairl run` (apps/cmd_run.cc): the run folder is locked as there; without `resume` a folder
// that already holds a run is refused by run_gairl itself, with it a killed (or interrupted) run
// continues, settings checked (gairl.sweep's workers, python/gairl/_sweep_worker.py, pass
// --resume and --gairl-only so). progress: a bool (stage lines on stderr) or a callable.
void bind_run(py::module_& m) {
  m.def("run", [](const std::string& config, const std::vector<std::string>& overrides,
                  const std::string& out, int jobs, py::object progress, py::object feedback,
                  bool resume, bool gairl_only) {
    const GairlRunConfig cfg = load_gairl_config(config, overrides);
    // A Python gairl.FeedbackSource replaces the config's (feedback.source = "external").
    const std::unique_ptr<FeedbackSource> source =
        feedback.is_none() ? nullptr : feedback_source_from_py(feedback, cfg.env);
    const std::filesystem::path dir =
        out.empty() ? default_run_dir(cfg.env, "gairl", static_cast<uint64_t>(cfg.seed))
                    : std::filesystem::path(out);
    PyCallbackGuard guard;
    GairlRunOptions opt;
    opt.out_dir = dir;
    if (PyCallable_Check(progress.ptr()))
      opt.log = [&](const std::string& line) { py_run_progress(guard, progress, line); };
    else
      opt.progress = progress.cast<bool>();
    opt.jobs = jobs;
    opt.source = source.get();
    opt.resume = resume;
    opt.gairl_only = gairl_only;
    nlohmann::json summary;
    {
      py::gil_scoped_release nogil;
      RunFolderLock lock(dir);
      try {
        summary = run_gairl(cfg, opt).summary;
      } catch (const PyRunStop&) {
      } catch (...) {
        lock.release_if_unused();  // a run refused before it wrote anything leaves no folder
        throw;
      }
    }
    guard.raise_pending("run_dir", dir.string());
    py::dict result = py::reinterpret_borrow<py::dict>(from_json(summary));
    result["run_dir"] = dir.string();
    return result;
  }, py::arg("config"), py::arg("overrides"), py::arg("out"), py::arg("jobs"), py::arg("progress"),
     py::arg("feedback") = py::none(), py::arg("resume") = false, py::arg("gairl_only") = false);
}

}  // namespace

void bind_data(py::module_& m) {
  bind_policy(m);
  bind_dataset(m);
  bind_feedback_log(m);
  bind_run(m);
}

}  // namespace gairl::py_bind
