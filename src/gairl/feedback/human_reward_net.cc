// The human reward network H(s, a), its labelled-pair buffers and its RMSprop training.
#include "gairl/feedback/human_reward_net.h"

#include <fmt/format.h>

#include <cmath>

#include "gairl/core/error.h"
#include "gairl/core/settings.h"

namespace gairl {

void HumanRewardNetConfig::validate(const SettingsContext& c) const {
  c.require(!hidden.empty(), "hidden", "a non-empty list of widths", hidden);
  for (int h : hidden) c.require(h > 0, "hidden", "a list of widths > 0", hidden);
  c.require(lr > 0 && std::isfinite(lr), "lr", "> 0", lr);
  c.require(batch_size > 0, "batch_size", "> 0", batch_size);
  c.require(updates_per_feedback >= 0, "updates_per_feedback", ">= 0", updates_per_feedback);
  c.require(buffer_size > 0, "buffer_size", "> 0", buffer_size);
}

// ---- LabelledPairs ----

LabelledPairs::LabelledPairs(int obs_dim, int act_dim, int capacity)
    : obs_dim_(obs_dim), act_dim_(act_dim), capacity_(capacity) {
  if (obs_dim < 1 || act_dim < 1 || capacity < 1)
    throw ConfigError(
        fmt::format("LabelledPairs: dimensions and capacity must be >= 1 (got obs {}, "
                    "action {}, capacity {})",
                    obs_dim, act_dim, capacity));
  fb_obs_.resize(obs_dim, capacity);
  fb_act_.resize(act_dim, capacity);
  fb_label_.resize(capacity);
  fb_weight_.resize(capacity);
}

void LabelledPairs::add_demonstrations(const Mat& obs, const Mat& actions) {
  if (obs.rows() != obs_dim_ || actions.rows() != act_dim_ || obs.cols() != actions.cols())
    throw ShapeError(fmt::format(
        "LabelledPairs: demonstrations are obs [{}, {}] and actions [{}, {}], expected [{}, N] "
        "and [{}, N]",
        obs.rows(), obs.cols(), actions.rows(), actions.cols(), obs_dim_, act_dim_));
  Mat o(obs_dim_, demos_ + obs.cols()), a(act_dim_, demos_ + actions.cols());
  if (demos_ > 0) {
    o.leftCols(demos_) = demo_obs_;
    a.leftCols(demos_) = demo_act_;
  }
  o.rightCols(obs.cols()) = obs;
  a.rightCols(actions.cols()) = actions;
  demo_obs_ = std::move(o);
  demo_act_ = std::move(a);
  demos_ += static_cast<int>(obs.cols());
}

void LabelledPairs::add(const Vec& obs, const Vec& action_flat, double label, double weight) {
  if (obs.size() != obs_dim_ || action_flat.size() != act_dim_)
    throw ShapeError(fmt::format(
        "LabelledPairs: pair has {} observation and {} action values, expected {} and {}",
        obs.size(), action_flat.size(), obs_dim_, act_dim_));
  if (!std::isfinite(label))
    throw ConfigError(fmt::format("LabelledPairs: label must be finite (got {})", label));
  if (!(weight > 0 && weight <= 1))
    throw ConfigError(fmt::format("LabelledPairs: weight must be in (0, 1] (got {})", weight));
  fb_obs_.col(next_) = obs;
  fb_act_.col(next_) = action_flat;
  fb_label_(next_) = static_cast<float>(label);
  fb_weight_(next_) = static_cast<float>(weight);
  next_ = (next_ + 1) % capacity_;
  if (feedback_size_ < capacity_) ++feedback_size_;
}

void LabelledPairs::sample(int n, Rng& rng, Mat& obs, Mat& actions, Vec& labels,
                           Vec& weights) const {
  if (size() == 0) throw InvalidState("LabelledPairs: cannot sample from an empty buffer");
  obs.resize(obs_dim_, n);
  actions.resize(act_dim_, n);
  labels.resize(n);
  weights.resize(n);
  for (int j = 0; j < n; ++j) {
    const int i = rng.integer(size());
    if (i < demos_) {
      obs.col(j) = demo_obs_.col(i);
      actions.col(j) = demo_act_.col(i);
      labels(j) = 1.0f;
      weights(j) = 1.0f;
    } else {
      const int k = i - demos_;
      obs.col(j) = fb_obs_.col(k);
      actions.col(j) = fb_act_.col(k);
      labels(j) = fb_label_(k);
      weights(j) = fb_weight_(k);
    }
  }
}

// ---- HumanRewardNet ----

namespace {
MlpConfig hrn_mlp(const Space& obs, const Space& act, int scale, const HumanRewardNetConfig& c) {
  MlpConfig m;
  m.sizes.push_back(obs.flat_dim() + act.flat_dim());
  for (int h : c.hidden) m.sizes.push_back(h);
  m.sizes.push_back(1);
  m.hidden = Activation::kRelu;
  m.output = Activation::kTanh;
  m.output_scale = static_cast<float>(scale);  // N·tanh: H spans the range of R_h (paper)
  return m;
}

Rng seeded(uint64_t seed) { return Rng(seed); }
}  // namespace

HumanRewardNet::HumanRewardNet(const Space& observation_space, const Space& action_space, int scale,
                               const HumanRewardNetConfig& config, uint64_t seed)
    : config_(config),
      obs_space_(observation_space),
      act_space_(action_space),
      scale_(scale),
      rng_(seed),
      opt_(1) {
  validate_settings(config_, SettingsContext{"human reward net settings", "", nullptr});
  if (scale < 1)
    throw ConfigError(fmt::format("HumanRewardNet: scale N must be >= 1 (got {})", scale));
  Rng init_rng = seeded(rng_.next_u64());
  net_ = Mlp(hrn_mlp(obs_space_, act_space_, scale, config_), init_rng);
  RmspropConfig rc;
  rc.lr = static_cast<float>(config_.lr);
  opt_ = Rmsprop(net_.num_params(), rc);
}

LabelledPairs HumanRewardNet::make_buffer() const {
  return LabelledPairs(obs_space_.flat_dim(), act_space_.flat_dim(), config_.buffer_size);
}

void HumanRewardNet::check(const Mat& obs, const Mat& actions, const char* what) const {
  if (obs.rows() != obs_space_.flat_dim() || actions.rows() != act_space_.flat_dim() ||
      obs.cols() != actions.cols())
    throw ShapeError(fmt::format(
        "HumanRewardNet {}: obs [{}, {}] and actions [{}, {}] do not fit {} × {} (expected [{}, "
        "B] and [{}, B])",
        what, obs.rows(), obs.cols(), actions.rows(), actions.cols(), obs_space_.describe(),
        act_space_.describe(), obs_space_.flat_dim(), act_space_.flat_dim()));
}

void HumanRewardNet::predict(const Mat& obs, const Mat& actions, Vec& out) const {
  check(obs, actions, "predict");
  x_.resize(obs.rows() + actions.rows(), obs.cols());
  x_.topRows(obs.rows()) = obs;
  x_.bottomRows(actions.rows()) = actions;
  const Mat& y = net_.forward_batch(x_, cache_);
  out = y.row(0).transpose();
}

double HumanRewardNet::predict(const Vec& obs, const Action& a) const {
  Mat o = obs;
  Mat act = act_space_.encode(a);
  Vec out;
  predict(o, act, out);
  return out(0);
}

HumanRewardTrainStats HumanRewardNet::train(const LabelledPairs& pairs, int updates) {
  if (pairs.obs_dim() != obs_space_.flat_dim() || pairs.act_dim() != act_space_.flat_dim())
    throw ShapeError(fmt::format(
        "HumanRewardNet: buffer holds {}-value observations and {}-value actions, the net "
        "expects {} and {}",
        pairs.obs_dim(), pairs.act_dim(), obs_space_.flat_dim(), act_space_.flat_dim()));
  if (pairs.size() == 0) throw InvalidState("HumanRewardNet: no labelled pairs to train on");
  if (updates < 0) updates = config_.updates_per_feedback;
  HumanRewardTrainStats stats;
  const int B = config_.batch_size;
  MlpCache cache;
  for (int u = 0; u < updates; ++u) {
    pairs.sample(B, rng_, b_obs_, b_act_, b_label_, b_weight_);
    x_.resize(b_obs_.rows() + b_act_.rows(), B);
    x_.topRows(b_obs_.rows()) = b_obs_;
    x_.bottomRows(b_act_.rows()) = b_act_;
    const Mat& y = net_.forward_batch(x_, cache);
    const double wsum = b_weight_.cast<double>().sum();
    dy_.resize(1, B);
    double loss = 0;
    for (int j = 0; j < B; ++j) {
      const double d = double(y(0, j)) - double(b_label_(j));
      loss += b_weight_(j) * d * d;
      dy_(0, j) = static_cast<float>(2.0 * b_weight_(j) * d / wsum);
    }
    net_.backward(cache, dy_);
    opt_.step(net_);
    ++updates_;
    stats.updates++;
    stats.loss = loss / wsum;
  }
  return stats;
}

void LabelledPairs::save_state(TensorMap& tensors, nlohmann::json& state,
                               const std::string& prefix) const {
  tensors[prefix + "obs"] = Tensor::from_matrix(fb_obs_.leftCols(feedback_size_));
  tensors[prefix + "act"] = Tensor::from_matrix(fb_act_.leftCols(feedback_size_));
  tensors[prefix + "label"] = Tensor::from_vec(Vec(fb_label_.head(feedback_size_)));
  tensors[prefix + "weight"] = Tensor::from_vec(Vec(fb_weight_.head(feedback_size_)));
  state = {{"feedback", feedback_size_}, {"next", next_}, {"capacity", capacity_}};
}

void LabelledPairs::load_state(const TensorMap& tensors, const nlohmann::json& state,
                               const std::string& prefix, const std::string& source) {
  try {
    const int n = state.at("feedback").get<int>(), next = state.at("next").get<int>();
    if (state.at("capacity").get<int>() != capacity_ || n < 0 || n > capacity_ || next < 0 ||
        next >= capacity_)
      throw IoError(
          fmt::format("{}: {}: a buffer of capacity {} with {} pairs, expected capacity {}", source,
                      prefix, state.at("capacity").get<int>(), n, capacity_));
    const std::string w = source + ": " + prefix;
    tensor_at(tensors, prefix + "obs", source).expect(DType::kF32, {obs_dim_, n}, w + "obs");
    tensor_at(tensors, prefix + "act", source).expect(DType::kF32, {act_dim_, n}, w + "act");
    tensor_at(tensors, prefix + "label", source).expect(DType::kF32, {n}, w + "label");
    tensor_at(tensors, prefix + "weight", source).expect(DType::kF32, {n}, w + "weight");
    fb_obs_.leftCols(n) = tensor_at(tensors, prefix + "obs", source).to_matrix(w + "obs");
    fb_act_.leftCols(n) = tensor_at(tensors, prefix + "act", source).to_matrix(w + "act");
    fb_label_.head(n) = tensor_at(tensors, prefix + "label", source).to_vec(w + "label");
    fb_weight_.head(n) = tensor_at(tensors, prefix + "weight", source).to_vec(w + "weight");
    feedback_size_ = n;
    next_ = next;
  } catch (const nlohmann::json::exception& e) {
    throw IoError(fmt::format("{}: malformed {} state ({})", source, prefix, e.what()));
  }
}

void HumanRewardNet::save_state(TensorMap& tensors, nlohmann::json& state,
                                const std::string& prefix) const {
  tensors[prefix + "params"] = Tensor::from_vec(Vec(net_.params()));
  opt_.save_state(tensors, prefix + "rmsprop/");
  state = {{"rng_state", rng_.state()}, {"updates", updates_}};
}

void HumanRewardNet::load_state(const TensorMap& tensors, const nlohmann::json& state,
                                const std::string& prefix, const std::string& source) {
  try {
    const Tensor& p = tensor_at(tensors, prefix + "params", source);
    p.expect(DType::kF32, {static_cast<int64_t>(net_.num_params())},
             source + ": " + prefix + "params");
    net_.set_params(p.to_vec(source + ": " + prefix + "params"));
    opt_.load_state(tensors, prefix + "rmsprop/", source);
    rng_.set_state(state.at("rng_state").get<std::string>());
    updates_ = state.at("updates").get<int64_t>();
  } catch (const nlohmann::json::exception& e) {
    throw IoError(fmt::format("{}: malformed {} state ({})", source, prefix, e.what()));
  }
}

}  // namespace gairl
