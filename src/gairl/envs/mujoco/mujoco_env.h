// MujocoEnv: the part of Gymnasium's MujocoEnv that InvertedDoublePendulum, Hopper and
// HalfCheetah share — the compiled model (loaded once per process), this environment's mjData,
// frame skipping in Gymnasium's exact call order, replay from a recorded qpos/qvel, and a planar
// x–z scene drawn from the geoms.
#pragma once

#include <mujoco/mujoco.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "gairl/core/types.h"
#include "gairl/envs/env.h"

namespace gairl {

// The compiled model of a data file such as "mujoco/hopper.xml" (found with find_data). Parsing
// and compiling take a few milliseconds, so each file is compiled once per process and shared
// read-only by every environment (MuJoCo never writes to mjModel while stepping). Thread-safe.
// Throws IoError with MuJoCo's message when the file is missing or does not compile.
std::shared_ptr<const mjModel> load_mujoco_model(const std::string& data_file);

// Owns an mjData (mj_makeData / mj_deleteData).
struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using MjDataPtr = std::unique_ptr<mjData, MjDataDeleter>;

// What scene() shows: the view follows one body along x, with a fixed vertical extent.
struct SceneView {
  int track_body = 1;    // body whose world x centres the view (1 = the first body: cart, torso)
  float half_width = 2;  // metres either side of the tracked body
  float zmin = -1;       // bottom of the view, metres (world z)
  float zmax = 1;        // top of the view, metres
};

// A (low, high) pair option such as Hopper's healthy_z_range: a JSON array of two numbers with
// low <= high; "inf"/"-inf" strings (or infinite numbers, as TOML's inf becomes) are accepted.
// Returns `fallback` when the key is absent; throws ConfigError naming the option otherwise.
std::pair<double, double> range_option(const std::string& id, const nlohmann::json& options,
                                       const std::string& key, std::pair<double, double> fallback);

class MujocoEnv : public Env {
 public:
  const mjModel* model() const { return model_.get(); }
  const mjData* data() const { return data_.get(); }
  int frame_skip() const { return frame_skip_; }
  // Seconds of simulated time per step (opt.timestep × frame_skip).
  double dt() const { return model_->opt.timestep * frame_skip_; }
  // The latest observation at full precision: Gymnasium's MuJoCo observations are float64, and
  // reset()/step() return this rounded to float32 (Vec).
  const VecD& observation_f64() const { return obs_f64_; }

  Scene scene() const override;

 protected:
  // `obs_dim` is the observation length; the action space is the actuators' ctrlrange, as in
  // Gymnasium (Box(ctrlrange[:, 0], ctrlrange[:, 1], float32)).
  MujocoEnv(EnvSpec spec, std::shared_ptr<const mjModel> model, int frame_skip, int obs_dim,
            SceneView view);

  // Gymnasium's reset path after the noise is drawn: mj_resetData, write qpos and qvel, mj_forward.
  void set_state(const VecD& qpos, const VecD& qvel);
  // Gymnasium's do_simulation: ctrl = action (float32 widened, not clipped: MuJoCo clamps to
  // ctrlrange internally), frame_skip × mj_step, one mj_rnePostConstraint. No mj_forward after:
  // position-dependent fields stay those of the last sub-step, as in Gymnasium.
  void do_simulation(const Vec& action);

  // The task's observation from the current mjData, at float64.
  virtual VecD observe() const = 0;
  // Stores `obs` as observation_f64() and returns it as float32.
  Vec emit(VecD obs);
  // Calls observe() and emit().
  Vec observation() { return emit(observe()); }

  // Starts from the episode's `initial_qpos` (nq numbers) and `initial_qvel` (nv numbers), the
  // state after the reset noise and before mj_forward (tests/data/reference/README.md).
  Vec reset_replay_impl(const nlohmann::json& episode) override;

  const mjtNum* qpos() const { return data_->qpos; }
  const mjtNum* qvel() const { return data_->qvel; }
  // model->qpos0: Gymnasium's init_qpos (joint refs; Hopper's rootz is 1.25).
  VecD init_qpos() const;

 private:
  std::shared_ptr<const mjModel> model_;
  MjDataPtr data_;
  int frame_skip_;
  SceneView view_;
  VecD obs_f64_;
};

}  // namespace gairl
