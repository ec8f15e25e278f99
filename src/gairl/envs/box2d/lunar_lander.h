// LunarLander-v2 and LunarLanderContinuous-v2 (Gymnasium 0.29.1) on Box2D 2.4.1: world, terrain,
// lander with sprung legs, engine impulses, shaped reward, replay of recorded random draws.
#pragma once

#include <box2d/box2d.h>

#include <array>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "gairl/envs/env.h"

namespace gairl {

// Geometry and engine constants of Gymnasium's lunar_lander.py (environments.md 3.2). Lengths
// given in pixels there are divided by kScale where they are used.
namespace lunar {
inline constexpr double kFps = 50;              // world step dt = 1/50 s
inline constexpr double kScale = 30;            // pixels per world unit
inline constexpr double kMainEnginePower = 13;  // impulse per unit of nozzle offset
inline constexpr double kSideEnginePower = 0.6;
inline constexpr double kInitialRandom = 1000;     // |initial force| bound per component
inline constexpr double kLegAway = 20;             // px, leg x offset from the hull origin
inline constexpr double kLegDown = 18;             // px, leg anchor height in the leg frame
inline constexpr double kLegW = 2, kLegH = 8;      // px, Box2D half-extents of a leg
inline constexpr double kLegSpringTorque = 40;     // maxMotorTorque of the leg joints
inline constexpr double kSideEngineHeight = 14;    // px
inline constexpr double kSideEngineAway = 12;      // px
inline constexpr double kMainEngineYLocation = 4;  // px
inline constexpr double kW = 600 / kScale;         // world width, 20 units
inline constexpr double kH = 400 / kScale;         // world height, 13.333 units
inline constexpr int kChunks = 11;                 // terrain vertices; kChunks + 1 heights drawn
inline constexpr double kHelipadY = kH / 4;        // 3.3333 (the flat pad ends up at 0.99 of it)
inline constexpr std::array<std::array<double, 2>, 6> kLanderPoly = {
    {{-14, 17}, {-17, 0}, {-17, -10}, {17, -10}, {17, 0}, {14, 17}}};  // px
}  // namespace lunar

// Task options (the keyword arguments of gymnasium.make("LunarLander-v2", …)).
struct LunarLanderOptions {
  double gravity = -10.0;         // world gravity along y, m/s²; Gymnasium requires −12 < g < 0
  bool enable_wind = false;       // wind force and turbulence torque while no leg touches ground
  double wind_power = 15.0;       // peak wind force (Gymnasium only warns outside [0, 20])
  double turbulence_power = 1.5;  // peak turbulence torque (Gymnasium only warns outside [0, 2])

  // Reads {"gravity", "enable_wind", "wind_power", "turbulence_power"}; an unknown key, a wrong
  // type, a non-finite number or a gravity outside (−12, 0) throws ConfigError naming the key.
  static LunarLanderOptions from_json(const nlohmann::json& j, const std::string& id);
};

class LunarLander : public Env {
 public:
  LunarLander(bool continuous, LunarLanderOptions options);
  ~LunarLander() override;

  bool continuous() const { return continuous_; }
  const LunarLanderOptions& options() const { return options_; }
  // Terrain vertex heights after the helipad flattening and the 0.33 smoothing (x = 2i).
  const std::array<double, lunar::kChunks>& terrain() const { return smooth_y_; }
  // Scene: moon, sky, helipad flags, hull, legs and the flames of the engines fired last step.
  Scene scene() const override;
  // The Box2D world of the current episode, for benchmarks that time World::Step alone
  // (bench/box2d_bench.cc); stepping it directly bypasses the environment's bookkeeping.
  b2World* world() { return world_.get(); }

 protected:
  Vec reset_impl() override;
  StepResult step_impl(const Action& action) override;
  // Uses the episode's `terrain_heights` (12 raw draws), `initial_force` (2) and `dispersions`
  // (2 raw draws in [−1, 1] per step, consumed from the first step on; once used up, the draws
  // come from rng() again). The reset's internal no-op step fires no engine, so it takes no
  // recorded dispersion. An integer `seed`, when present, reseeds rng() first, so that a replay
  // depends on the episode alone.
  Vec reset_replay_impl(const nlohmann::json& episode) override;

 private:
  // Engine settings decoded from one action.
  struct Throttle {
    double main = 0;       // m_power: 0 (off) or 0.5 … 1
    double side = 0;       // s_power: 0 (off) or 0.5 … 1
    double direction = 0;  // side engine: −1 (action 1) or +1 (action 3)
  };
  // Game-over and leg-contact flags, set by Box2D during World::Step.
  class ContactFlags : public b2ContactListener {
   public:
    void BeginContact(b2Contact* contact) override;
    void EndContact(b2Contact* contact) override;
    const b2Body* lander = nullptr;
    std::array<const b2Body*, 2> legs{};
    bool game_over = false;
    std::array<bool, 2> leg_contact{};
  };

  // Builds a fresh world from raw terrain heights and the initial force, then runs the internal
  // no-op step that reset() returns the observation of.
  Vec start_episode(const std::array<double, lunar::kChunks + 1>& heights,
                    const std::array<double, 2>& force);
  // start_episode's bodies, created in Gymnasium's order: the terrain (smoothed into smooth_y_),
  // the hull with the initial force applied, the legs with their joints.
  void build_terrain(const std::array<double, lunar::kChunks + 1>& raw_heights);
  void build_lander(const std::array<double, 2>& force);
  void build_legs();
  Throttle decode(const Action& action) const;
  // One step: wind in flight, the engines' impulses, the Box2D step, then the observation and
  // the shaped reward with the episode's end (advance() runs the four in this order).
  StepResult advance(const Throttle& throttle);
  void apply_wind();
  void fire_engines(const Throttle& throttle);
  void step_world();
  StepResult observe_and_score(const Throttle& throttle);
  std::array<double, 2> next_dispersion();

  bool continuous_;
  LunarLanderOptions options_;
  // Declared before world_ so that the world, which points to it, is destroyed first.
  ContactFlags contacts_;
  std::unique_ptr<b2World> world_;
  b2Body* moon_ = nullptr;
  b2Body* lander_ = nullptr;
  std::array<b2Body*, 2> legs_{};
  std::array<b2RevoluteJoint*, 2> joints_{};
  std::array<double, lunar::kChunks> smooth_y_{};
  std::optional<double> prev_shaping_;
  Throttle last_throttle_;  // what fired in the last step (drawn as flames)
  // v2 draws the wind phase once per environment, never per episode (environments.md 3.8).
  bool wind_drawn_ = false;
  int wind_idx_ = 0, torque_idx_ = 0;
  // Replay: recorded dispersions and the next one to use.
  std::vector<std::array<double, 2>> recorded_dispersions_;
  size_t next_recorded_ = 0;
};

}  // namespace gairl
