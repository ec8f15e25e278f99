// Replay buffer: ring order, sampling range, the terminated/truncated flags and checkpoint tensors.
#include "gairl/rl/replay_buffer.h"

#include <gtest/gtest.h>

#include <set>

#include "gairl/core/error.h"

namespace gairl {
namespace {

void add_step(ReplayBuffer& b, float i, bool term = false, bool trunc = false) {
  const Vec o = Vec::Constant(2, i), n = Vec::Constant(2, i + 0.5f);
  const float a[1] = {i * 10};
  b.add(o, a, i * 100, n, term, trunc);
}

TEST(ReplayBuffer, StoresFieldsAndOverwritesOldestWhenFull) {
  ReplayBuffer b(3, 2, 1);
  for (int i = 0; i < 5; ++i) add_step(b, static_cast<float>(i), i == 3, i == 4);
  EXPECT_EQ(b.size(), 3);
  EXPECT_EQ(b.total_added(), 5);
  EXPECT_EQ(b.next_slot(), 2);
  TransitionBatch t;
  b.gather({0, 1, 2}, t);
  // Slots 0 and 1 now hold transitions 3 and 4; slot 2 still holds transition 2.
  EXPECT_FLOAT_EQ(t.obs(0, 0), 3);
  EXPECT_FLOAT_EQ(t.obs(0, 1), 4);
  EXPECT_FLOAT_EQ(t.obs(0, 2), 2);
  EXPECT_FLOAT_EQ(t.next_obs(1, 0), 3.5f);
  EXPECT_FLOAT_EQ(t.actions(0, 1), 40);
  EXPECT_FLOAT_EQ(t.env_reward[2], 200);
  EXPECT_EQ(t.terminated[0], 1);
  EXPECT_EQ(t.truncated[0], 0);
  EXPECT_EQ(t.terminated[1], 0);
  EXPECT_EQ(t.truncated[1], 1);
}

// append() adds the other buffer's transitions oldest first, also after its ring wrapped, with
// every field and flag; another shape or the buffer itself is refused.
TEST(ReplayBuffer, AppendAddsTheOthersTransitionsOldestFirst) {
  ReplayBuffer wrapped(3, 2, 1), partial(4, 2, 1);
  for (int i = 0; i < 5; ++i) add_step(wrapped, static_cast<float>(i), i == 3, i == 4);  // 2, 3, 4
  add_step(partial, 7);
  ReplayBuffer b(10, 2, 1);
  b.append(wrapped);
  b.append(partial);
  ASSERT_EQ(b.size(), 4);
  EXPECT_EQ(b.total_added(), 4);
  TransitionBatch t;
  b.gather({0, 1, 2, 3}, t);
  const float want[4] = {2, 3, 4, 7};
  for (int j = 0; j < 4; ++j) {
    EXPECT_FLOAT_EQ(t.obs(1, j), want[j]) << j;
    EXPECT_FLOAT_EQ(t.next_obs(0, j), want[j] + 0.5f) << j;
    EXPECT_FLOAT_EQ(t.actions(0, j), want[j] * 10) << j;
    EXPECT_FLOAT_EQ(t.env_reward[j], want[j] * 100) << j;
    EXPECT_EQ(t.terminated[j], want[j] == 3 ? 1 : 0) << j;
    EXPECT_EQ(t.truncated[j], want[j] == 4 ? 1 : 0) << j;
  }
  ReplayBuffer other_shape(3, 3, 1);
  add_step(b, 8);
  EXPECT_THROW(other_shape.append(b), ShapeError);
  EXPECT_THROW(b.append(b), InvalidState);
  EXPECT_EQ(b.size(), 5);
}

TEST(ReplayBuffer, SamplesOnlyFilledSlotsUniformly) {
  ReplayBuffer b(100, 2, 1);
  for (int i = 0; i < 10; ++i) add_step(b, static_cast<float>(i));
  Rng rng(3);
  TransitionBatch t;
  std::vector<int> counts(10, 0);
  for (int k = 0; k < 200; ++k) {
    b.sample(50, rng, t);
    ASSERT_EQ(t.size(), 50);
    for (int j = 0; j < 50; ++j) {
      ASSERT_GE(t.indices[j], 0);
      ASSERT_LT(t.indices[j], 10);
      ASSERT_FLOAT_EQ(t.obs(0, j), static_cast<float>(t.indices[j]));
      ++counts[t.indices[j]];
    }
  }
  for (int c : counts) EXPECT_NEAR(c, 1000, 150);  // 10,000 draws over 10 slots
}

TEST(ReplayBuffer, SameSeedSameSamples) {
  ReplayBuffer b(10, 2, 1);
  for (int i = 0; i < 10; ++i) add_step(b, static_cast<float>(i));
  Rng r1(7), r2(7);
  TransitionBatch t1, t2;
  b.sample(16, r1, t1);
  b.sample(16, r2, t2);
  EXPECT_EQ(t1.indices, t2.indices);
}

TEST(ReplayBuffer, EmptySampleAndBadShapesAreErrors) {
  ReplayBuffer b(4, 2, 1);
  Rng rng(0);
  TransitionBatch t;
  EXPECT_THROW(b.sample(1, rng, t), InvalidState);
  const float a[1] = {0};
  EXPECT_THROW(b.add(Vec::Zero(3), a, 0, Vec::Zero(2), false, false), ShapeError);
  EXPECT_THROW(ReplayBuffer(0, 2, 1), ConfigError);
}

TEST(ReplayBuffer, SaveLoadRoundTripRestoresContentsAndCursor) {
  ReplayBuffer b(4, 2, 1);
  for (int i = 0; i < 6; ++i) add_step(b, static_cast<float>(i), i == 1, i == 2);
  TensorMap t;
  b.save(t, "buf/");
  ReplayBuffer c(4, 2, 1);
  c.load(t, "buf/", "test");
  EXPECT_EQ(c.size(), 4);
  EXPECT_EQ(c.next_slot(), b.next_slot());
  EXPECT_EQ(c.total_added(), 6);
  TransitionBatch x, y;
  b.gather({0, 1, 2, 3}, x);
  c.gather({0, 1, 2, 3}, y);
  EXPECT_EQ(x.obs, y.obs);
  EXPECT_EQ(x.next_obs, y.next_obs);
  EXPECT_EQ(x.actions, y.actions);
  EXPECT_EQ(x.env_reward, y.env_reward);
  EXPECT_EQ(x.terminated, y.terminated);
  EXPECT_EQ(x.truncated, y.truncated);
  // The next add goes to the same slot in both.
  add_step(b, 9);
  add_step(c, 9);
  b.gather({b.next_slot() == 0 ? 3 : b.next_slot() - 1}, x);
  c.gather({c.next_slot() == 0 ? 3 : c.next_slot() - 1}, y);
  EXPECT_EQ(x.obs, y.obs);
}

TEST(ReplayBuffer, LoadRejectsMissingOrMisshapenTensors) {
  ReplayBuffer b(4, 2, 1);
  for (int i = 0; i < 3; ++i) add_step(b, static_cast<float>(i));
  TensorMap t;
  b.save(t, "buf/");
  {
    TensorMap m = t;
    m.erase("buf/obs");
    ReplayBuffer c(4, 2, 1);
    try {
      c.load(m, "buf/", "ckpt.safetensors");
      FAIL();
    } catch (const IoError& e) {
      EXPECT_NE(std::string(e.what()).find("buf/obs"), std::string::npos) << e.what();
    }
  }
  {
    ReplayBuffer c(4, 3, 1);  // other observation size
    EXPECT_THROW(c.load(t, "buf/", "ckpt"), IoError);
  }
  {
    ReplayBuffer c(2, 2, 1);  // smaller capacity than the saved size
    EXPECT_THROW(c.load(t, "buf/", "ckpt"), IoError);
  }
}

}  // namespace
}  // namespace gairl
