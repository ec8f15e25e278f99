// Named tensors: the dtype/shape/bytes triple a safetensors file stores, with conversions from and
// to Eigen vectors and matrices. Used for network weights, optimiser state and checkpoints.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "gairl/core/types.h"

namespace gairl {

enum class DType { kF32, kF64, kI64 };

const char* dtype_name(DType d);  // "F32", "F64", "I64" (safetensors spelling)
int dtype_size(DType d);          // bytes per element

struct Tensor {
  DType dtype = DType::kF32;
  std::vector<int64_t> shape;  // C (row-major) order, as safetensors and PyTorch use; [] = scalar
  std::vector<unsigned char> data;  // numel() · dtype_size(dtype) little-endian bytes

  int64_t numel() const;             // product of shape (1 for a scalar)
  std::string shape_string() const;  // "[100, 4]"
  std::string describe() const;      // "F32 [100, 4]"

  static Tensor f32(std::vector<int64_t> shape, const float* values);
  static Tensor f64(std::vector<int64_t> shape, const double* values);
  static Tensor i64(std::vector<int64_t> shape, const int64_t* values);
  static Tensor from_vec(const Vec& v);   // F32 [n]
  static Tensor from_vec(const VecD& v);  // F64 [n]
  // F32 [rows, cols] in row-major order (so a [out, in] weight reads as PyTorch's).
  static Tensor from_matrix(const Mat& m);
  static Tensor scalar_i64(int64_t value);  // I64 []

  // Throws IoError "<what>: is F64 [3], expected F32 [2]" unless dtype and shape are as given.
  void expect(DType d, const std::vector<int64_t>& expected_shape, const std::string& what) const;
  // Element values; throw IoError naming `what` when the dtype differs.
  std::vector<float> to_f32(const std::string& what = "tensor") const;
  std::vector<double> to_f64(const std::string& what = "tensor") const;
  std::vector<int64_t> to_i64(const std::string& what = "tensor") const;
  Vec to_vec(const std::string& what = "tensor") const;  // F32, any shape, flattened in C order
  // F32 [rows, cols] into a column-major matrix.
  Mat to_matrix(const std::string& what = "tensor") const;

  bool operator==(const Tensor& o) const = default;
};

// Sorted by name, as safetensors orders names.
using TensorMap = std::map<std::string, Tensor>;
// tensors[name]; IoError "<source>: tensor '<name>' is missing" when it is not there.
const Tensor& tensor_at(const TensorMap& tensors, const std::string& name,
                        const std::string& source);
// The __metadata__ entry of a safetensors file: string → string.
using TensorMetadata = std::map<std::string, std::string>;

}  // namespace gairl
