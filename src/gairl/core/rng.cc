// Rng seeding (SplitMix64-scrambled, so nearby seeds give unrelated streams) and state I/O.
#include "gairl/core/rng.h"

#include <sstream>

#include "gairl/core/error.h"
#include "gairl/core/streams.h"

namespace gairl {

namespace {
// SplitMix64's output function of seed + k golden-ratio increments.
uint64_t splitmix64_at(uint64_t seed, uint64_t k) {
  uint64_t z = seed + 0x9e3779b97f4a7c15ULL * k;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
}  // namespace

void Rng::reseed(uint64_t seed) { gen_.seed(splitmix64_at(seed, 1)); }

uint64_t stream_seed(uint64_t seed, Stream stream) {
  return splitmix64_at(seed, static_cast<uint64_t>(stream) + 1);
}

std::string Rng::state() const {
  std::ostringstream os;
  os << gen_;
  return os.str();
}

void Rng::set_state(const std::string& s) {
  std::istringstream is(s);
  std::mt19937_64 g;
  is >> g;
  if (is.fail()) throw IoError("RNG state is not a saved mt19937_64 state");
  gen_ = g;
}

}  // namespace gairl
