// Test helper: a dynamic vector from values. Fixed-size Eigen temporaries (Vector3f …) trip
// GCC 12's false -Warray-bounds/-Wuninitialized inside the AVX-512 intrinsics under
// -march=native, so the rl tests build their small vectors with this.
#pragma once

#include <initializer_list>

#include "gairl/core/types.h"

namespace gairl::testing {

inline Vec vals(std::initializer_list<float> v) {
  Vec out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (float x : v) out(i++) = x;
  return out;
}

}  // namespace gairl::testing
