// ShownLog: what a session-paced live run showed the person, RUN_DIR/shown.jsonl (docs/study.md
// "The data stored"). The display of `gairl serve --pace session` plays the learner's current
// policy in an environment of its own, so its steps — the (s, a) the person's presses are
// credited to — are in no other log; this one records them: a header line, then one line per
// shown display episode, appended durably (core/durable_lines) when the episode ends (or when it
// reaches kShownLineMaxSteps steps, the next line continuing it), each step with its frame id
// (the `frame` of feedback-web.jsonl's presses), observation, flat-encoded action, true reward,
// flags and the policy version acting. `gairl study export` turns it into a Minari dataset and
// `gairl study replay` resolves the recorded presses to these pairs.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gairl/core/durable_lines.h"
#include "gairl/core/types.h"
#include "gairl/feedback/feedback_source.h"

namespace gairl {

struct LiveStep;
struct DisplayFrame;

inline constexpr const char* kShownLogFormat = "gairl-shown";
inline constexpr int kShownLogVersion = 1;
inline constexpr const char* kShownLogFile = "shown.jsonl";
// Steps per line at most: a line is bounded (about 22 bytes per observation or action value plus
// 110 per step; a CartPole step is ~250 bytes) and so is what is held before it is written.
inline constexpr int kShownLineMaxSteps = 1000;

// One shown step as recorded.
struct ShownLogStep {
  int64_t frame = 0;  // the frame id the page saw (feedback-web.jsonl's `frame`)
  int step = 0;       // 0-based step of the display episode
  double t = 0;       // s on the session's clock when it was shown
  Vec obs;            // observation the action was chosen in
  Vec action;         // flat-encoded (Space::encode)
  double reward = 0;  // the task's true reward
  bool terminated = false, truncated = false;
  int64_t policy = 0;  // the version of the policy acting
};

// One line: a shown display episode, or a piece of one (first_step > 0 continues the last).
struct ShownLogEpisode {
  int display_episode = 0;  // the display's own episode number, from 0
  int episode = 0;          // its episode id in the feedback logs (kDisplayEpisodeBase + …)
  int part = 1;             // whose policy acted: Part 1's generator or Part 2's agent
  std::vector<ShownLogStep> steps;
  Vec final_obs;    // the observation after the last step (empty when not known)
  std::string end;  // "terminated", "truncated", "continued" (more lines follow), "part" (Part 2
                    // began), "closed" (the display ended mid-episode)
};

class ShownLog {
 public:
  // Creates `file` (IoError when it exists or cannot be written) with a header naming the env and
  // run.
  ShownLog(const std::filesystem::path& file, const std::string& env, const std::string& run);
  ShownLog(const ShownLog&) = delete;
  ShownLog& operator=(const ShownLog&) = delete;
  // The display thread: a step as shown (frame `id` at `t`). A step of another display episode
  // first writes the pending one ("part" when the part changed, else "closed"); a last step
  // writes its episode. IoError when writing fails.
  void add(int64_t id, double t, const LiveStep& s, const DisplayFrame& f);
  // The run ended: the pending episode is written ("closed"). IoError when writing fails.
  void close();

 private:
  void flush_locked(const std::string& end);  // mu_ held
  std::unique_ptr<DurableLines> lines_;
  std::mutex mu_;
  ShownLogEpisode pending_;
  bool open_ = false;  // pending_ holds an episode
};

struct LoadedShownLog {
  nlohmann::json header;
  std::vector<ShownLogEpisode> episodes;  // whole episodes: continued lines joined
  std::string warning;                    // a torn last line, left out ("" when clean)
};
// Reads a shown log. IoError naming the file and line for anything that is not one.
LoadedShownLog load_shown_log(const std::filesystem::path& file);

// The pairs of a loaded log by their step ids in the feedback logs (episode, step).
std::map<StepId, ShownPair> shown_pairs(const LoadedShownLog& log);

}  // namespace gairl
