// Tensor construction and conversion (byte copies; the host is little-endian, as checked below).
#include "gairl/nn/tensor.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <bit>
#include <cstring>

#include "gairl/core/error.h"

namespace gairl {

static_assert(std::endian::native == std::endian::little,
              "safetensors data is little-endian; a big-endian host would need byte swaps");

const char* dtype_name(DType d) {
  switch (d) {
    case DType::kF32:
      return "F32";
    case DType::kF64:
      return "F64";
    case DType::kI64:
      return "I64";
  }
  return "?";
}

int dtype_size(DType d) { return d == DType::kF32 ? 4 : 8; }

int64_t Tensor::numel() const {
  int64_t n = 1;
  for (int64_t s : shape) n *= s;
  return n;
}

std::string Tensor::shape_string() const { return fmt::format("[{}]", fmt::join(shape, ", ")); }

std::string Tensor::describe() const {
  return fmt::format("{} {}", dtype_name(dtype), shape_string());
}

namespace {
template <typename V>
Tensor make(DType d, std::vector<int64_t> shape, const V* values) {
  Tensor t;
  t.dtype = d;
  t.shape = std::move(shape);
  t.data.resize(static_cast<size_t>(t.numel()) * sizeof(V));
  if (!t.data.empty()) std::memcpy(t.data.data(), values, t.data.size());
  return t;
}

template <typename V>
std::vector<V> values_of(const Tensor& t, DType d, const std::string& what) {
  if (t.dtype != d)
    throw IoError(fmt::format("{}: is {}, expected {}", what, t.describe(), dtype_name(d)));
  std::vector<V> out(t.data.size() / sizeof(V));
  if (!out.empty()) std::memcpy(out.data(), t.data.data(), out.size() * sizeof(V));
  return out;
}
}  // namespace

Tensor Tensor::f32(std::vector<int64_t> shape, const float* values) {
  return make(DType::kF32, std::move(shape), values);
}
Tensor Tensor::f64(std::vector<int64_t> shape, const double* values) {
  return make(DType::kF64, std::move(shape), values);
}
Tensor Tensor::i64(std::vector<int64_t> shape, const int64_t* values) {
  return make(DType::kI64, std::move(shape), values);
}
Tensor Tensor::from_vec(const Vec& v) { return f32({v.size()}, v.data()); }
Tensor Tensor::from_vec(const VecD& v) { return f64({v.size()}, v.data()); }
Tensor Tensor::from_matrix(const Mat& m) {
  const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> r = m;
  return f32({m.rows(), m.cols()}, r.data());
}
Tensor Tensor::scalar_i64(int64_t value) { return i64({}, &value); }

void Tensor::expect(DType d, const std::vector<int64_t>& expected_shape,
                    const std::string& what) const {
  if (dtype != d || shape != expected_shape) {
    Tensor e;
    e.dtype = d;
    e.shape = expected_shape;
    throw IoError(fmt::format("{}: is {}, expected {}", what, describe(), e.describe()));
  }
}

std::vector<float> Tensor::to_f32(const std::string& what) const {
  return values_of<float>(*this, DType::kF32, what);
}
std::vector<double> Tensor::to_f64(const std::string& what) const {
  return values_of<double>(*this, DType::kF64, what);
}
std::vector<int64_t> Tensor::to_i64(const std::string& what) const {
  return values_of<int64_t>(*this, DType::kI64, what);
}

Vec Tensor::to_vec(const std::string& what) const {
  const std::vector<float> v = to_f32(what);
  return Eigen::Map<const Vec>(v.data(), static_cast<Eigen::Index>(v.size()));
}

Mat Tensor::to_matrix(const std::string& what) const {
  if (shape.size() != 2)
    throw IoError(fmt::format("{}: is {}, expected a matrix [rows, cols]", what, describe()));
  const std::vector<float> v = to_f32(what);
  return Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      v.data(), shape[0], shape[1]);
}

const Tensor& tensor_at(const TensorMap& tensors, const std::string& name,
                        const std::string& source) {
  auto it = tensors.find(name);
  if (it == tensors.end()) throw IoError(fmt::format("{}: tensor '{}' is missing", source, name));
  return it->second;
}

}  // namespace gairl
