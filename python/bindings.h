// Shared pieces of the Python module _gairl (python/bindings*.cc): JSON <-> Python conversion,
// NumPy copies of Eigen data, and the functions that register each part of the module.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>

#include "gairl/core/space.h"
#include "gairl/core/types.h"
#include "gairl/feedback/feedback_source.h"

namespace gairl {
class Env;
}

namespace gairl::py_bind {

namespace py = pybind11;

// None, bool, int, float, str, list/tuple, dict (str keys) and NumPy scalars/arrays (as lists).
// Anything else throws ConfigError naming `what` and the Python type.
nlohmann::json to_json(py::handle value, const std::string& what);
py::object from_json(const nlohmann::json& value);

// A float32 copy of `v`, shape (n,).
py::array_t<float> vec_to_numpy(const Vec& v);
// A copy of the column-major d x T matrix `m` as a C-ordered (T, d) float32 array.
py::array_t<float> columns_to_numpy(const Mat& m);
// {"kind": "discrete", "n"} or {"kind": "box", "low", "high"} (float32 arrays).
py::dict space_to_py(const Space& s);
// One action of `space` from Python: an integer (anything with __index__) for Discrete, a
// float32-convertible 1-D array of dim values for a Box. Throws InvalidAction naming `what`.
Action action_from_py(const Space& space, py::handle value, const std::string& what);
// The Python value of an action: int for Discrete, a float32 array for a Box.
py::object action_to_py(const Action& a);

// A Python object whose last reference may go on a thread that does not hold the GIL (a
// trainer's or the serve thread): the deleter takes it (bindings_custom_env.cc).
using SharedPyObject = std::shared_ptr<py::object>;
SharedPyObject share_py_object(py::object o);

// A Python gairl.FeedbackSource as the C++ source of a run on `env_id` (bindings_custom_env.cc).
std::unique_ptr<FeedbackSource> feedback_source_from_py(py::object source, const std::string& env_id);
// The frame of env's current state as an (height, width, 3) uint8 array (bindings_render.cc).
py::array_t<uint8_t> render_rgb(const Env& env, int width, int height);

// Python callbacks of a long call that runs with the GIL released (gairl.train, gairl.sweep):
// call() takes the GIL, checks for Ctrl-C (a KeyboardInterrupt) and runs `f`; the first
// exception either raises is kept (later calls do nothing) and raise_pending(), with the GIL,
// raises it with the attribute `attr` = `value` set on it (the folder to continue from).
class PyCallbackGuard {
 public:
  template <class F>
  void call(F&& f) {
    if (error_) return;
    py::gil_scoped_acquire gil;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      f();
    } catch (py::error_already_set& e) {
      error_.emplace(std::move(e));
    }
  }
  bool failed() const { return error_.has_value(); }
  void raise_pending(const char* attr, const std::string& value) {
    if (!error_) return;
    py::error_already_set e = std::move(*error_);
    error_.reset();
    const py::str v(value);
    if (PyObject_SetAttrString(e.value().ptr(), attr, v.ptr()) != 0) PyErr_Clear();
    throw e;
  }

 private:
  std::optional<py::error_already_set> error_;
};

void bind_envs(py::module_& m);
void bind_data(py::module_& m);
void bind_custom_env(py::module_& m);
void bind_train(py::module_& m);       // bindings_train.cc
void bind_experiment(py::module_& m);  // bindings_experiment.cc: sweep, report
void bind_serve(py::module_& m);       // bindings_serve.cc

}  // namespace gairl::py_bind
