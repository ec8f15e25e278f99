// The Python module _gairl: `gairl train` and `gairl eval` as calls (gairl.train, gairl.eval in
// python/gairl/train.py). Training runs with the GIL released; a watcher (TrainHooks) hands its
// progress to a Python callback at most every 0.1 s, and checks for Ctrl-C there: a
// KeyboardInterrupt (or any exception of the callback) ends the training at its next saved
// checkpoint, so the folder is left resumable, and is raised with `run_dir` set on it.
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gairl/envs/env.h"
#include "gairl/envs/registry.h"
#include "gairl/imitation/gail_train.h"
#include "gairl/rl/evaluate.h"
#include "gairl/rl/policy.h"
#include "gairl/rl/train_hooks.h"
#include "gairl/rl/trainers.h"
#include "python/bindings.h"

namespace gairl::py_bind {
namespace {

struct PyTrainStop {};  // thrown from the checkpoint hook: ends the training there

class PyTrainWatch {
 public:
  explicit PyTrainWatch(py::object callback) : callback_(std::move(callback)) {
    hooks_.progress = [this](int64_t done, int64_t total) { progress(done, total); };
    hooks_.checkpoint = [this](const std::filesystem::path& dir) {
      run_dir_ = dir.string();
      if (guard_.failed()) throw PyTrainStop{};
    };
  }
  const TrainHooks* hooks() const { return &hooks_; }
  // After the training, with the GIL: raises what the callback or Ctrl-C raised, if anything.
  void raise_pending(const std::string& run_dir) {
    guard_.raise_pending("run_dir", run_dir_.empty() ? run_dir : run_dir_);
  }
  const std::string& checkpointed_dir() const { return run_dir_; }

 private:
  void progress(int64_t done, int64_t total) {
    const auto now = std::chrono::steady_clock::now();
    if (guard_.failed() || (done < total && now - last_ < std::chrono::milliseconds(100))) return;
    last_ = now;
    guard_.call([&] {
      if (!callback_.is_none()) callback_(done, total);
    });
  }

  py::object callback_;
  TrainHooks hooks_;
  PyCallbackGuard guard_;
  std::chrono::steady_clock::time_point last_{};
  std::string run_dir_;
};

py::dict train_call(py::dict request, py::object callback) {
  TrainRequest req;
  req.algo = request["algo"].cast<std::string>();
  req.env_id = request["env"].cast<std::string>();
  req.config = request["config"].cast<std::string>();
  req.overrides = request["overrides"].cast<std::vector<std::string>>();
  req.steps = request["steps"].cast<int64_t>();
  if (!request["seed"].is_none()) req.seed = request["seed"].cast<uint64_t>();
  req.out_dir = request["out"].cast<std::string>();
  req.demos = request["demos"].cast<std::string>();
  req.resume = request["resume"].cast<std::string>();
  req.checkpoint_every = request["checkpoint_every"].cast<int64_t>();
  req.progress = request["progress_line"].cast<bool>();
  PyTrainWatch watch(std::move(callback));
  std::optional<TrainResult> result;
  {
    py::gil_scoped_release nogil;
    ScopedTrainHooks scope(watch.hooks());
    try {
      result = run_training(req);
    } catch (const PyTrainStop&) {
    }
  }
  watch.raise_pending(result ? result->run_dir.string() : watch.checkpointed_dir());
  py::dict out = py::reinterpret_borrow<py::dict>(from_json(result->summary));
  out["run_dir"] = result->run_dir.string();
  return out;
}

py::dict eval_call(const Policy& policy, const std::string& env_id, py::handle options,
                   int episodes, uint64_t seed) {
  std::unique_ptr<Env> env =
      make_env(env_id.empty() ? policy.env_id() : env_id, to_json(options, "env options"));
  check_policy_spaces(policy, *env);
  EvalResult r;
  {
    py::gil_scoped_release nogil;
    r = evaluate(policy, *env, episodes, seed);
  }
  return py::reinterpret_borrow<py::dict>(from_json(r.to_json()));
}

}  // namespace

void bind_train(py::module_& m) {
  register_imitation_trainers();
  m.def("train", &train_call, py::arg("request"), py::arg("callback"));
  m.def("evaluate", &eval_call, py::arg("policy"), py::arg("env_id"), py::arg("options"),
        py::arg("episodes"), py::arg("seed"));
  m.def("trainers", [] {
    std::vector<std::string> names;
    for (const TrainerInfo& t : trainers()) names.push_back(t.algo);
    return names;
  });
}

}  // namespace gairl::py_bind
