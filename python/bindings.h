// Shared pieces of the Python module _gairl (python/bindings*.cc): JSON <-> Python conversion,
// NumPy copies of Eigen data, and the functions that register each part of the module.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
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

// A Python gairl.FeedbackSource as the C++ source of a run on `env_id` (bindings_custom_env.cc).
std::unique_ptr<FeedbackSource> feedback_source_from_py(py::object source, const std::string& env_id);
// The frame of env's current state as an (height, width, 3) uint8 array (bindings_render.cc).
py::array_t<uint8_t> render_rgb(const Env& env, int width, int height);

void bind_envs(py::module_& m);
void bind_data(py::module_& m);
void bind_custom_env(py::module_& m);
void bind_train(py::module_& m);  // bindings_train.cc

}  // namespace gairl::py_bind
