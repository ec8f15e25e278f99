// LunarLander-v2 dynamics on Box2D 2.4.1, following Gymnasium 0.29.1 (environments.md section 3).
#include "gairl/envs/box2d/lunar_lander.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "gairl/core/error.h"
#include "gairl/envs/factories.h"
#include "gairl/envs/options.h"

namespace gairl {
namespace {
using namespace lunar;

// pybox2d hands Python floats (float64) to Box2D, which stores float32: compute in double, round
// once, as it does.
b2Vec2 v2(double x, double y) { return b2Vec2(static_cast<float>(x), static_cast<float>(y)); }

Space observation_space_v2() {
  // Gymnasium 0.26–0.29 bounds; they do not affect the dynamics (environments.md 3.11).
  const float pi = static_cast<float>(M_PI);
  Vec low(8), high(8);
  low << -1.5f, -1.5f, -5.f, -5.f, -pi, -5.f, -0.f, -0.f;
  high << 1.5f, 1.5f, 5.f, 5.f, pi, 5.f, 1.f, 1.f;
  return Space::box(low, high);
}

// One [d0, d1] pair of a recorded `dispersions` list, or IoError naming its index.
std::array<double, 2> dispersion_pair(const nlohmann::json& j, size_t i) {
  const std::string where = fmt::format("dispersions[{}]", i);
  if (!j.is_array() || j.size() != 2)
    throw IoError(fmt::format("{}: expected [d0, d1], two numbers in [-1, 1], got {}", where,
                              json_excerpt(j)));
  std::array<double, 2> d{};
  for (size_t k = 0; k < 2; ++k) {
    if (!j[k].is_number() || !(std::abs(j[k].get<double>()) <= 1.0))
      throw IoError(fmt::format("{}[{}]: expected a number in [-1, 1], got {}", where, k,
                                json_excerpt(j[k])));
    d[k] = j[k].get<double>();
  }
  return d;
}

// Velocity iterations of the reset's internal step (see advance()); 1000 is well inside the
// converged range (the reference agreement is the same from 400 to 4000).
constexpr int kSettleVelocityIterations = 1000;

double wind_wave(int k) { return std::tanh(std::sin(0.02 * k) + std::sin(M_PI * 0.01 * k)); }

// Where the lander's hull starts (the legs beside it): the top middle of the world.
constexpr double kLanderStartX = kW / 2, kLanderStartY = kH;

}  // namespace

LunarLanderOptions LunarLanderOptions::from_json(const nlohmann::json& j, const std::string& id) {
  check_options(id, j, {"gravity", "enable_wind", "wind_power", "turbulence_power"});
  constexpr double kAny = std::numeric_limits<double>::max();
  LunarLanderOptions o;
  o.gravity = number_option(id, j, "gravity", o.gravity, -12.0, 0.0);
  if (o.gravity == -12.0 || o.gravity == 0.0)  // Gymnasium asserts −12 < g < 0 (open interval)
    throw ConfigError(
        fmt::format("{}: option 'gravity' must be in (-12, 0), exclusive (got {})", id, o.gravity));
  o.enable_wind = bool_option(id, j, "enable_wind", o.enable_wind);
  o.wind_power = number_option(id, j, "wind_power", o.wind_power, -kAny, kAny);
  o.turbulence_power = number_option(id, j, "turbulence_power", o.turbulence_power, -kAny, kAny);
  return o;
}

void LunarLander::ContactFlags::BeginContact(b2Contact* contact) {
  const b2Body* a = contact->GetFixtureA()->GetBody();
  const b2Body* b = contact->GetFixtureB()->GetBody();
  if (a == lander || b == lander) game_over = true;
  for (int i = 0; i < 2; ++i)
    if (a == legs[i] || b == legs[i]) leg_contact[i] = true;
}

void LunarLander::ContactFlags::EndContact(b2Contact* contact) {
  const b2Body* a = contact->GetFixtureA()->GetBody();
  const b2Body* b = contact->GetFixtureB()->GetBody();
  for (int i = 0; i < 2; ++i)
    if (a == legs[i] || b == legs[i]) leg_contact[i] = false;
}

LunarLander::LunarLander(bool continuous, LunarLanderOptions options)
    : Env(EnvSpec{continuous ? "LunarLanderContinuous-v2" : "LunarLander-v2", 1000, 200},
          observation_space_v2(), continuous ? Space::box(2, -1.f, 1.f) : Space::discrete(4)),
      continuous_(continuous),
      options_(options) {}

LunarLander::~LunarLander() = default;

std::array<double, 2> LunarLander::next_dispersion() {
  if (next_recorded_ < recorded_dispersions_.size()) return recorded_dispersions_[next_recorded_++];
  const double d0 = rng().uniform(-1.0, 1.0);
  const double d1 = rng().uniform(-1.0, 1.0);
  return {d0, d1};
}

Vec LunarLander::reset_impl() {
  recorded_dispersions_.clear();
  next_recorded_ = 0;
  // Draw order of environments.md 3.13: 12 terrain heights, then the force (x first).
  std::array<double, kChunks + 1> heights;
  for (double& h : heights) h = rng().uniform(0.0, kH / 2);
  std::array<double, 2> force;
  for (double& f : force) f = rng().uniform(-kInitialRandom, kInitialRandom);
  return start_episode(heights, force);
}

Vec LunarLander::reset_replay_impl(const nlohmann::json& episode) {
  const VecD h = episode_vector(episode, "terrain_heights", kChunks + 1,
                                "LunarLander raw terrain heights, before flattening and smoothing");
  const VecD f = episode_vector(episode, "initial_force", 2, "LunarLander initial force [fx, fy]");
  std::array<double, kChunks + 1> heights;
  for (int i = 0; i <= kChunks; ++i) heights[i] = h(i);
  const std::array<double, 2> force = {f(0), f(1)};
  auto it = episode.find("dispersions");
  if (it == episode.end() || !it->is_array())
    throw IoError(fmt::format(
        "dispersions: expected an array of [d0, d1] pairs (LunarLander engine draws), got {}",
        it == episode.end() ? std::string("nothing (missing)") : json_excerpt(*it)));
  std::vector<std::array<double, 2>> dispersions;
  dispersions.reserve(it->size());
  for (size_t i = 0; i < it->size(); ++i) dispersions.push_back(dispersion_pair((*it)[i], i));
  // Draws past the end of the recording come from rng(); seeding it from the episode's `seed`
  // makes a replay depend on the episode alone, not on what this environment ran before.
  if (episode.contains("seed")) {
    const nlohmann::json& seed = episode["seed"];
    if (!seed.is_number_unsigned())
      throw IoError(
          fmt::format("seed: expected a non-negative integer, got {}", json_excerpt(seed)));
    rng().reseed(seed.get<uint64_t>());
  }
  recorded_dispersions_.clear();
  Vec obs = start_episode(heights, force);
  // Installed after the internal no-op step, which fires no engine and so needs no recorded
  // draw (the reference files hold one pair per recorded step).
  recorded_dispersions_ = std::move(dispersions);
  next_recorded_ = 0;
  return obs;
}

Vec LunarLander::start_episode(const std::array<double, kChunks + 1>& raw_heights,
                               const std::array<double, 2>& force) {
  // A fresh world per episode: v2 reuses its world, which makes episodes depend on the ones
  // before (Gymnasium issue #728); a new world keeps same-seed episodes identical.
  world_.reset();
  contacts_ = ContactFlags();
  world_ = std::make_unique<b2World>(b2Vec2(0.0f, static_cast<float>(options_.gravity)));
  world_->SetContactListener(&contacts_);
  prev_shaping_.reset();
  last_throttle_ = Throttle();

  // Body and fixture creation follow Gymnasium's order, since Box2D's body, fixture and joint
  // lists (and so its solver order) depend on it.
  build_terrain(raw_heights);
  build_lander(force);
  if (options_.enable_wind && !wind_drawn_) {
    // numpy randint(-9999, 9999): the upper bound is exclusive.
    wind_idx_ = rng().integer(19998) - 9999;
    torque_idx_ = rng().integer(19998) - 9999;
    wind_drawn_ = true;
  }

  build_legs();
  contacts_.lander = lander_;
  contacts_.legs = {legs_[0], legs_[1]};

  // reset() returns the observation of one no-op step; its reward only sets prev_shaping.
  return advance(Throttle()).obs;
}

void LunarLander::build_terrain(const std::array<double, kChunks + 1>& raw_heights) {
  // Terrain (environments.md 3.4): flatten five heights around the pad, then smooth with 0.33
  // (not 1/3) and Python's wrap-around for height[-1].
  std::array<double, kChunks + 1> height = raw_heights;
  for (int i = kChunks / 2 - 2; i <= kChunks / 2 + 2; ++i) height[i] = kHelipadY;
  std::array<double, kChunks> chunk_x;
  for (int i = 0; i < kChunks; ++i) chunk_x[i] = kW / (kChunks - 1) * i;
  for (int i = 0; i < kChunks; ++i) {
    const double prev = height[i == 0 ? kChunks : i - 1];
    smooth_y_[i] = 0.33 * (prev + height[i] + height[i + 1]);
  }

  // The moon: the floor edge, then one edge per terrain chunk.
  b2BodyDef moon_def;
  moon_ = world_->CreateBody(&moon_def);
  b2EdgeShape edge;
  edge.SetTwoSided(v2(0, 0), v2(kW, 0));
  b2FixtureDef floor_fixture;  // pybox2d defaults: friction 0.2, density 0
  floor_fixture.shape = &edge;
  moon_->CreateFixture(&floor_fixture);
  for (int i = 0; i < kChunks - 1; ++i) {
    b2EdgeShape chunk;
    chunk.SetTwoSided(v2(chunk_x[i], smooth_y_[i]), v2(chunk_x[i + 1], smooth_y_[i + 1]));
    b2FixtureDef fd;
    fd.shape = &chunk;
    fd.density = 0;
    fd.friction = 0.1f;
    moon_->CreateFixture(&fd);
  }
}

void LunarLander::build_lander(const std::array<double, 2>& force) {
  b2BodyDef lander_def;
  lander_def.type = b2_dynamicBody;
  lander_def.position = v2(kLanderStartX, kLanderStartY);
  lander_def.angle = 0;
  lander_ = world_->CreateBody(&lander_def);
  std::array<b2Vec2, kLanderPoly.size()> hull;
  for (size_t k = 0; k < hull.size(); ++k)
    hull[k] = v2(kLanderPoly[k][0] / kScale, kLanderPoly[k][1] / kScale);
  b2PolygonShape hull_shape;
  hull_shape.Set(hull.data(), static_cast<int32>(hull.size()));
  b2FixtureDef hull_fixture;
  hull_fixture.shape = &hull_shape;
  hull_fixture.density = 5.0f;
  hull_fixture.friction = 0.1f;
  hull_fixture.filter.categoryBits = 0x0010;
  hull_fixture.filter.maskBits = 0x0001;
  hull_fixture.restitution = 0.0f;
  lander_->CreateFixture(&hull_fixture);
  // Acts during the first world step, the one inside reset (environments.md 3.5).
  lander_->ApplyForceToCenter(v2(force[0], force[1]), true);
}

// The two legs, each with its revolute joint to the hull (motor and limits as in Gymnasium).
void LunarLander::build_legs() {
  for (int k = 0; k < 2; ++k) {
    const double i = k == 0 ? -1.0 : 1.0;  // legs[0] is i = −1, on the +x side
    b2BodyDef leg_def;
    leg_def.type = b2_dynamicBody;
    leg_def.position = v2(kLanderStartX - i * kLegAway / kScale, kLanderStartY);
    leg_def.angle = static_cast<float>(i * 0.05);
    legs_[k] = world_->CreateBody(&leg_def);
    b2PolygonShape box;
    box.SetAsBox(static_cast<float>(kLegW / kScale), static_cast<float>(kLegH / kScale));
    b2FixtureDef leg_fixture;
    leg_fixture.shape = &box;
    leg_fixture.density = 1.0f;
    leg_fixture.restitution = 0.0f;
    leg_fixture.filter.categoryBits = 0x0020;
    leg_fixture.filter.maskBits = 0x0001;
    legs_[k]->CreateFixture(&leg_fixture);

    b2RevoluteJointDef joint;
    joint.bodyA = lander_;
    joint.bodyB = legs_[k];
    joint.localAnchorA = v2(0, 0);
    joint.localAnchorB = v2(i * kLegAway / kScale, kLegDown / kScale);
    // pybox2d sets this automatically (bodyB.angle − bodyA.angle); the C++ API does not.
    joint.referenceAngle = static_cast<float>(i * 0.05);
    joint.enableMotor = true;
    joint.enableLimit = true;
    joint.maxMotorTorque = static_cast<float>(kLegSpringTorque);
    joint.motorSpeed = static_cast<float>(0.3 * i);
    joint.lowerAngle = static_cast<float>(k == 0 ? 0.9 - 0.5 : -0.9);
    joint.upperAngle = static_cast<float>(k == 0 ? 0.9 : -0.9 + 0.5);
    joints_[k] = static_cast<b2RevoluteJoint*>(world_->CreateJoint(&joint));
  }
  contacts_.lander = lander_;
  contacts_.legs = {legs_[0], legs_[1]};
}

LunarLander::Throttle LunarLander::decode(const Action& action) const {
  Throttle t;
  if (!continuous_) {
    if (action.index == 2) t.main = 1.0;
    if (action.index == 1 || action.index == 3) {
      t.side = 1.0;
      t.direction = action.index - 2;
    }
    return t;
  }
  // v2 clips to [−1, 1] and casts to float32; the powers are then float64 arithmetic on it.
  const float a0 = std::clamp(action.values(0), -1.0f, 1.0f);
  const float a1 = std::clamp(action.values(1), -1.0f, 1.0f);
  if (a0 > 0.0f) t.main = (std::clamp(static_cast<double>(a0), 0.0, 1.0) + 1.0) * 0.5;
  if (std::abs(a1) > 0.5f) {
    t.direction = a1 > 0 ? 1.0 : -1.0;
    t.side = std::clamp(static_cast<double>(std::abs(a1)), 0.5, 1.0);
  }
  return t;
}

StepResult LunarLander::step_impl(const Action& action) { return advance(decode(action)); }

StepResult LunarLander::advance(const Throttle& throttle) {
  apply_wind();
  fire_engines(throttle);
  last_throttle_ = throttle;
  step_world();
  return observe_and_score(throttle);
}

void LunarLander::apply_wind() {
  if (options_.enable_wind && !contacts_.leg_contact[0] && !contacts_.leg_contact[1]) {
    const double wind_mag = wind_wave(wind_idx_++) * options_.wind_power;
    lander_->ApplyForceToCenter(v2(wind_mag, 0.0), true);
    const double torque_mag = wind_wave(torque_idx_++) * options_.turbulence_power;
    lander_->ApplyTorque(static_cast<float>(torque_mag), true);
  }
}

void LunarLander::fire_engines(const Throttle& throttle) {
  // Engine impulses (environments.md 3.10); the two dispersion draws happen every step.
  const double angle = lander_->GetAngle();
  const std::array<double, 2> tip = {std::sin(angle), std::cos(angle)};
  const std::array<double, 2> side = {-tip[1], tip[0]};
  const std::array<double, 2> raw = next_dispersion();
  const double d0 = raw[0] / kScale, d1 = raw[1] / kScale;
  if (throttle.main > 0) {
    const double s = kMainEngineYLocation / kScale + 2 * d0;
    const double ox = tip[0] * s + side[0] * d1;
    const double oy = -tip[1] * s - side[1] * d1;
    const b2Vec2 pos = lander_->GetPosition();
    const double p = kMainEnginePower * throttle.main;
    lander_->ApplyLinearImpulse(v2(-ox * p, -oy * p), v2(pos.x + ox, pos.y + oy), true);
  }
  if (throttle.side > 0) {
    const double u = 3 * d1 + throttle.direction * kSideEngineAway / kScale;
    const double ox = tip[0] * d0 + side[0] * u;
    const double oy = -tip[1] * d0 - side[1] * u;
    const b2Vec2 pos = lander_->GetPosition();
    // 17 px in x but 14 px in y: Gymnasium's quirk, kept because it shapes the torque.
    const double px = pos.x + ox - tip[0] * 17 / kScale;
    const double py = pos.y + oy + tip[1] * kSideEngineHeight / kScale;
    const double p = kSideEnginePower * throttle.side;
    lander_->ApplyLinearImpulse(v2(-ox * p, -oy * p), v2(px, py), true);
  }
}

void LunarLander::step_world() {
  // Box2D 2.3 (pybox2d) decides at the start of a step whether a joint sits at a limit and
  // solves that limit only then; 2.4's limits are always on and predictive, so a swinging leg
  // stops one step earlier than in Gymnasium. Switching the limit on exactly when 2.3 would
  // reproduces 2.3's timing in flight. On the ground the limit stays on: EnableLimit wakes both
  // bodies, and toggling there would keep a landed lander from ever falling asleep.
  const bool grounded = contacts_.leg_contact[0] || contacts_.leg_contact[1];
  for (b2RevoluteJoint* j : joints_) {
    const float angle = j->GetJointAngle();
    j->EnableLimit(grounded || angle <= j->GetLowerLimit() || angle >= j->GetUpperLimit());
  }
  // The reset's internal step (no prev_shaping yet) pulls both legs 0.6 units onto their anchors
  // and 0.4 rad into their limits. Box2D 2.3 solves point and limit as one 3×3 block and
  // converges within Gymnasium's 180 velocity iterations; 2.4 solves them one after the other
  // and needs about 400 for this one large correction (measured: with 180 the leg angles leave
  // this step different enough to shift the step at which a leg later stops at its limit).
  // Later steps start warm and converge with 180.
  const int velocity_iterations = prev_shaping_ ? 6 * 30 : kSettleVelocityIterations;
  world_->Step(static_cast<float>(1.0 / kFps), velocity_iterations, 2 * 30);
}

StepResult LunarLander::observe_and_score(const Throttle& throttle) {
  const b2Vec2 pos = lander_->GetPosition();  // the body origin, not the centre of mass
  const b2Vec2 vel = lander_->GetLinearVelocity();
  const std::array<double, 8> s = {
      (pos.x - kW / 2) / (kW / 2),
      (pos.y - (kHelipadY + kLegDown / kScale)) / (kH / 2),
      vel.x * (kW / 2) / kFps,
      vel.y * (kH / 2) / kFps,
      lander_->GetAngle(),
      20.0 * lander_->GetAngularVelocity() / kFps,
      contacts_.leg_contact[0] ? 1.0 : 0.0,
      contacts_.leg_contact[1] ? 1.0 : 0.0,
  };
  StepResult r;
  r.obs.resize(8);
  for (int i = 0; i < 8; ++i) r.obs(i) = static_cast<float>(s[i]);

  // Reward shaping on the float64 state (environments.md 3.12).
  const double shaping = -100 * std::sqrt(s[0] * s[0] + s[1] * s[1]) -
                         100 * std::sqrt(s[2] * s[2] + s[3] * s[3]) - 100 * std::abs(s[4]) +
                         10 * s[6] + 10 * s[7];
  double reward = prev_shaping_ ? shaping - *prev_shaping_ : 0.0;
  prev_shaping_ = shaping;
  reward -= throttle.main * 0.30;
  reward -= throttle.side * 0.03;
  if (contacts_.game_over || std::abs(s[0]) >= 1.0) {
    r.terminated = true;
    reward = -100;
  }
  // Checked last: a lander at rest wins over the crash case.
  if (!lander_->IsAwake()) {
    r.terminated = true;
    reward = +100;
  }
  r.reward = reward;
  return r;
}

std::unique_ptr<Env> make_lunar_lander(bool continuous, const nlohmann::json& options) {
  const std::string id = continuous ? "LunarLanderContinuous-v2" : "LunarLander-v2";
  return std::make_unique<LunarLander>(continuous, LunarLanderOptions::from_json(options, id));
}

}  // namespace gairl
