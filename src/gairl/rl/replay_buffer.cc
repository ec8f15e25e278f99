// Ring-buffer storage, uniform sampling and checkpoint tensors of the replay buffer.
#include "gairl/rl/replay_buffer.h"

#include <fmt/format.h>

#include "gairl/core/error.h"

namespace gairl {

ReplayBuffer::ReplayBuffer(int capacity, int obs_dim, int act_dim) : capacity_(capacity) {
  if (capacity < 1 || obs_dim < 1 || act_dim < 1)
    throw ConfigError(fmt::format(
        "replay buffer needs capacity, observation and action sizes >= 1 (got {}, {}, {})",
        capacity, obs_dim, act_dim));
  obs_.setZero(obs_dim, capacity);
  next_obs_.setZero(obs_dim, capacity);
  act_.setZero(act_dim, capacity);
  reward_.setZero(capacity);
  terminated_.setZero(capacity);
  truncated_.setZero(capacity);
}

void ReplayBuffer::add(const Vec& obs, const float* action, double env_reward, const Vec& next_obs,
                       bool terminated, bool truncated) {
  if (obs.size() != obs_.rows() || next_obs.size() != obs_.rows())
    throw ShapeError(fmt::format("replay buffer: observation has {} values, expected {}",
                                 obs.size() == obs_.rows() ? next_obs.size() : obs.size(),
                                 obs_.rows()));
  obs_.col(next_) = obs;
  next_obs_.col(next_) = next_obs;
  act_.col(next_) = Eigen::Map<const Vec>(action, act_.rows());
  reward_[next_] = static_cast<float>(env_reward);
  terminated_[next_] = terminated ? 1.0f : 0.0f;
  truncated_[next_] = truncated ? 1.0f : 0.0f;
  next_ = (next_ + 1) % capacity_;
  if (size_ < capacity_) ++size_;
  ++total_added_;
}

void ReplayBuffer::append(const ReplayBuffer& other) {
  if (&other == this) throw InvalidState("replay buffer: append() of the buffer to itself");
  if (other.obs_dim() != obs_dim() || other.act_dim() != act_dim())
    throw ShapeError(fmt::format(
        "replay buffer: appending transitions of {} observation / {} action values to a buffer of "
        "{} / {}",
        other.obs_dim(), other.act_dim(), obs_dim(), act_dim()));
  // The oldest slot is 0 until the ring is full, then the one to be overwritten next.
  const int first = other.size_ < other.capacity_ ? 0 : other.next_;
  for (int k = 0; k < other.size_; ++k) {
    const int i = (first + k) % other.capacity_;
    add(other.obs_.col(i), other.act_.col(i).data(), other.reward_[i], other.next_obs_.col(i),
        other.terminated_[i] != 0.0f, other.truncated_[i] != 0.0f);
  }
}

void ReplayBuffer::sample(int n, Rng& rng, TransitionBatch& out) const {
  if (size_ == 0) throw InvalidState("replay buffer: sample() called while empty");
  out.indices.resize(n);
  for (int j = 0; j < n; ++j) out.indices[j] = rng.integer(size_);
  gather(out.indices, out);
}

void ReplayBuffer::gather(const std::vector<int>& slots, TransitionBatch& out) const {
  const auto n = static_cast<Eigen::Index>(slots.size());
  out.obs.resize(obs_.rows(), n);
  out.next_obs.resize(obs_.rows(), n);
  out.actions.resize(act_.rows(), n);
  out.env_reward.resize(n);
  out.terminated.resize(n);
  out.truncated.resize(n);
  if (&out.indices != &slots) out.indices = slots;
  for (Eigen::Index j = 0; j < n; ++j) {
    const int i = slots[j];
    if (i < 0 || i >= size_)
      throw InvalidState(fmt::format("replay buffer: slot {} is not filled (size {})", i, size_));
    out.obs.col(j) = obs_.col(i);
    out.next_obs.col(j) = next_obs_.col(i);
    out.actions.col(j) = act_.col(i);
    out.env_reward[j] = reward_[i];
    out.terminated[j] = terminated_[i];
    out.truncated[j] = truncated_[i];
  }
}

void ReplayBuffer::save(TensorMap& out, const std::string& prefix) const {
  // Column-major [dim, size] storage is row-major [size, dim]: one row per transition.
  const int64_t n = size_;
  out[prefix + "obs"] = Tensor::f32({n, obs_.rows()}, obs_.data());
  out[prefix + "next_obs"] = Tensor::f32({n, obs_.rows()}, next_obs_.data());
  out[prefix + "actions"] = Tensor::f32({n, act_.rows()}, act_.data());
  out[prefix + "rewards"] = Tensor::f32({n}, reward_.data());
  out[prefix + "terminated"] = Tensor::f32({n}, terminated_.data());
  out[prefix + "truncated"] = Tensor::f32({n}, truncated_.data());
  const int64_t cursor[3] = {next_, size_, total_added_};
  out[prefix + "cursor"] = Tensor::i64({3}, cursor);
}

void ReplayBuffer::load(const TensorMap& in, const std::string& prefix, const std::string& source) {
  auto get = [&](const std::string& name) -> const Tensor& {
    auto it = in.find(prefix + name);
    if (it == in.end())
      throw IoError(fmt::format("{}: replay buffer tensor '{}' is missing", source, prefix + name));
    return it->second;
  };
  const Tensor& cursor = get("cursor");
  cursor.expect(DType::kI64, {3}, fmt::format("{}: {}cursor", source, prefix));
  const std::vector<int64_t> c = cursor.to_i64();
  if (c[1] < 0 || c[1] > capacity_ || c[0] < 0 || c[0] >= capacity_ || c[2] < c[1])
    throw IoError(
        fmt::format("{}: {}cursor [next {}, size {}, added {}] does not fit a buffer of "
                    "capacity {}",
                    source, prefix, c[0], c[1], c[2], capacity_));
  const int64_t n = c[1];
  auto matrix = [&](const std::string& name, Mat& dst) {
    const Tensor& t = get(name);
    t.expect(DType::kF32, {n, dst.rows()}, fmt::format("{}: {}{}", source, prefix, name));
    const std::vector<float> v = t.to_f32();
    std::copy(v.begin(), v.end(), dst.data());
  };
  auto vector = [&](const std::string& name, Vec& dst) {
    const Tensor& t = get(name);
    t.expect(DType::kF32, {n}, fmt::format("{}: {}{}", source, prefix, name));
    const std::vector<float> v = t.to_f32();
    std::copy(v.begin(), v.end(), dst.data());
  };
  matrix("obs", obs_);
  matrix("next_obs", next_obs_);
  matrix("actions", act_);
  vector("rewards", reward_);
  vector("terminated", terminated_);
  vector("truncated", truncated_);
  next_ = static_cast<int>(c[0]);
  size_ = static_cast<int>(n);
  total_added_ = c[2];
}

}  // namespace gairl
