// The allowed range of a number setting (settings.h binds settings structs; this header is
// light so that every settings struct's header can name its limits).
#pragma once

#include <limits>
#include <string>

namespace gairl {

// The allowed range of a number setting (each element's, for an array).
struct Limit {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;     // (min, max] instead of [min, max]
  bool non_finite = false;   // floats: nan and ±inf accepted (outside the range check)
  std::string text() const;  // "in [1, 4096]", "in (0, 1]", ">= 0", "a number"
};

// The program's limits, generous: far above what the paper and the presets use, low enough that
// no single setting makes a run endless or exhausts memory.
namespace limits {
inline constexpr Limit kWidth{1, 4096};                    // units of a hidden layer
inline constexpr Limit kBatch{1, 16'384};                  // samples per gradient step
inline constexpr Limit kBuffer{1, 10'000'000};             // capacity of a replay/pair buffer
inline constexpr Limit kSteps{1, 100'000'000};             // environment steps (budgets, intervals)
inline constexpr Limit kStepsOrZero{0, 100'000'000};       // … where 0 means "none"
inline constexpr Limit kEpisodes{1, 100'000};              // episodes of an evaluation or window
inline constexpr Limit kEpisodesOrZero{0, 100'000};        // … where 0 means "all"
inline constexpr Limit kUpdates{1, 10'000};                // gradient steps per phase/feedback
inline constexpr Limit kUpdatesOrZero{0, 10'000};          // … where 0 means "none"
inline constexpr Limit kIterations{1, 1'000};              // inner iterations, rounds, epochs of V
inline constexpr Limit kIterationsOrZero{0, 1'000};        // … where 0 is allowed
inline constexpr Limit kBudget{-1, 100'000'000};           // key presses; -1 means "no limit"
inline constexpr Limit kEpochs{1, 100'000};                // passes over a dataset
inline constexpr Limit kSeed{0, 9'007'199'254'740'992.0};  // seeds (2^53)
inline constexpr Limit kRolloutSteps{2, 100'000};          // env steps per on-policy batch
inline constexpr Limit kRate{0, 1, true};                  // learning rates, (0, 1]
inline constexpr Limit kAnyNumber{-std::numeric_limits<double>::infinity(),
                                  std::numeric_limits<double>::infinity(), false, true};
inline constexpr Limit kOptional = kAnyNumber;  // nan = not given
}  // namespace limits

}  // namespace gairl
