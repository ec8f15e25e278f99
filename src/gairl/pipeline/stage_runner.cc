// The stage runner: a run folder's checks, feedback log, stage records, agent checkpoints and
// curves (see stage_runner.h).
#include "gairl/pipeline/stage_runner.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <utility>

#include "gairl/core/error.h"
#include "gairl/core/settings.h"

namespace gairl {

namespace fs = std::filesystem;

StageRunner::StageRunner(const GairlRunConfig& c, const GairlRunOptions& o)
    : c_(c), o_(o), stages_(o.out_dir / "stages"), log_(o.log), config_json_(settings_to_json(c)) {
  if (!log_ && o.progress)
    log_ = [](const std::string& s) {
      const std::string line = s + "\n";  // one write: whole beside other agents' lines
      std::fwrite(line.data(), 1, line.size(), stderr);
    };
  // The agents of run_all may report at once from their threads: one line at a time.
  if (log_)
    log_ = [sink = std::move(log_), mu = std::make_shared<std::mutex>()](const std::string& s) {
      std::lock_guard<std::mutex> lock(*mu);
      sink(s);
    };
  // Resuming: Part 1 is computed again (every stream is seeded, so it comes out the same, which
  // is checked) and the agents whose stage record exists are taken from it. A run killed before
  // Part 1 finished starts afresh.
  if (o.resume && (o.source != nullptr || fs::exists(o.out_dir / "feedback-web.jsonl")))
    throw ConfigError(
        fmt::format("--resume {}: a live session's run (a person's feedback cannot be given again)",
                    o.out_dir.string()));
  if (o.continue_live && o.source == nullptr)
    throw InvalidState("run_gairl: continue_live needs the live page's feedback source");
  resuming_ = o.resume && stages_.done("part1");
  if (o.continue_live || resuming_)
    check_resumed_settings(o.out_dir, c, "--resume " + o.out_dir.string());
  else if (!o.resume && fs::exists(log_path()))
    throw ConfigError(fmt::format("{}: already holds a run (feedback.jsonl); --resume continues it",
                                  o.out_dir.string()));
}

void StageRunner::say(const std::string& line) const {
  if (log_) log_(line);
}

void StageRunner::say_return(const std::string& agent, const nlohmann::json& a) const {
  say(fmt::format("{}: return {:.1f} ± {:.1f}", agent, a["eval"]["mean"].get<double>(),
                  a["eval"]["std"].get<double>()));
}

std::unique_ptr<FeedbackLog> StageRunner::open_feedback_log(const FeedbackLogHeader& header) {
  const fs::path log = log_path();
  if (o_.continue_live && fs::exists(log)) {
    stages_.save("config", config_json_);
    fs::create_directories(dir() / "curves");
    LoadedFeedbackLog was;
    std::unique_ptr<FeedbackLog> flog = FeedbackLog::reopen(log, &was);
    if (was.header.env != c_.env)
      throw IoError(fmt::format("{}: a log of {}, not of this run's {}", log.string(),
                                was.header.env, c_.env));
    flog->expect_again(std::move(was.events));
    return flog;
  }
  if (!resuming_) {
    // A fresh run whose files cannot all be made leaves none of them behind.
    try {
      if (o_.resume) {  // killed before Part 1 finished: start afresh
        fs::remove(log);
        fs::remove_all(stages_.dir());
      }
      stages_.save("config", config_json_);
      fs::create_directories(dir() / "curves");
      return FeedbackLog::create(log, header);
    } catch (...) {  // (FeedbackLog::create makes its file whole or not at all)
      std::error_code ec;
      fs::remove_all(stages_.dir(), ec);
      if (fs::is_directory(dir() / "curves", ec))
        fs::remove(dir() / "curves", ec);  // only when empty
      throw;
    }
  }
  say(fmt::format("gairl run: resuming {} (Part 1 is computed again; finished agents are kept)",
                  dir().string()));
  part1_record_ = stages_.load("part1");
  if (done("gairl")) return nullptr;
  // The GAIRL agent's Part 2 runs again, from its checkpoint if it has one: the log goes back to
  // its length then, or after Part 1 (the deterministic source gives the same events again).
  uint64_t log_bytes = part1_record_.at("log_bytes").get<uint64_t>();
  if (const LoadedAgentCheckpoint* from = resume_point("gairl"))
    log_bytes = gairl_checkpoint_log_bytes(*from, checkpoint_file("gairl"));
  truncate_log(log, log_bytes, stages_.dir());
  return FeedbackLog::reopen(log);
}

void StageRunner::part1_done(int64_t env_steps, int64_t feedback_events) {
  if (!resuming_) {
    stages_.save("part1", {{"env_steps", env_steps},
                           {"feedback_events", feedback_events},
                           {"log_bytes", static_cast<uint64_t>(fs::file_size(log_path()))}});
    return;
  }
  if (part1_record_.at("env_steps").get<int64_t>() != env_steps ||
      part1_record_.at("feedback_events").get<int64_t>() != feedback_events)
    throw InvalidState(fmt::format(
        "--resume {}: Part 1 computed again differs from the first attempt ({} env steps and {} "
        "feedback events, then {} and {}): the program or its data changed; start the run "
        "afresh in another folder",
        dir().string(), env_steps, feedback_events, part1_record_["env_steps"].get<int64_t>(),
        part1_record_["feedback_events"].get<int64_t>()));
  resumed_.push_back("part1 (computed again)");
}

const LoadedAgentCheckpoint* StageRunner::resume_point(const std::string& name) {
  std::lock_guard<std::mutex> lock(mu_);
  return resume_point_locked(name);
}

const LoadedAgentCheckpoint* StageRunner::resume_point_locked(const std::string& name) {
  if (auto it = checkpoints_.find(name); it != checkpoints_.end()) return &it->second;
  const fs::path file = checkpoint_file(name);
  if (!resuming_ || stages_.done(name) || !fs::exists(file)) return nullptr;
  return &checkpoints_.emplace(name, load_agent_checkpoint(file)).first->second;
}

Curve& StageRunner::curve(const std::string& name) {
  std::lock_guard<std::mutex> lock(mu_);
  if (auto it = curves_.find(name); it != curves_.end()) return it->second;
  const bool write = !done(name) && resume_point_locked(name) == nullptr;
  return curves_.emplace(name, Curve(dir() / "curves" / (name + ".csv"), write)).first->second;
}

StageRunner::Stage StageRunner::begin(StageAgent& agent) {
  Stage s;
  s.agent = &agent;
  s.name = agent.name();
  s.ck = agent_checkpoints(stages_.dir(), s.name, agent.checkpoint_every(), o_.stop_after);
  s.done = done(s.name);
  if (s.done) {
    s.record = stages_.load(s.name);
    say(fmt::format("{}: finished in the earlier attempt: return {:.1f} ± {:.1f}", s.name,
                    s.record.at("agent").at("eval").at("mean").get<double>(),
                    s.record["agent"]["eval"].at("std").get<double>()));
    std::lock_guard<std::mutex> lock(mu_);
    resumed_.push_back(s.name);
    return s;
  }
  s.from = resume_point(s.name);
  if (s.from) {
    const int64_t at = s.from->state.at("loop").at("env_steps").get<int64_t>();
    {
      std::lock_guard<std::mutex> lock(mu_);
      curves_.insert_or_assign(
          s.name, Curve::reopen(dir() / "curves" / (s.name + ".csv"), s.from->curve_bytes));
      resumed_.push_back(fmt::format("{} (from its checkpoint at step {})", s.name, at));
    }
    say(fmt::format("{}: continuing from its checkpoint at step {}", s.name, at));
  }
  curve(s.name);  // made before the agents' threads use it
  return s;
}

void StageRunner::train(Stage& s) {
  s.record = s.agent->train(*this, s.ck, s.from);
  stages_.save(s.name, s.record);
}

void StageRunner::finish(const Stage& s) {
  std::lock_guard<std::mutex> lock(mu_);
  agents_[s.name] = s.record.at("agent");
  if (o_.stop_after == s.name)
    throw InvalidState(fmt::format("run stopped after the {} stage (stop_after)", s.name));
  fs::remove(s.ck.file);  // the stage's record replaces it
  checkpoints_.erase(s.name);
}

nlohmann::json StageRunner::run(StageAgent& agent) {
  Stage s = begin(agent);
  if (!s.done) train(s);
  finish(s);
  return s.record;
}

std::vector<nlohmann::json> StageRunner::run_all(const std::vector<StageAgent*>& agents, int jobs) {
  std::vector<nlohmann::json> records;
  if (jobs <= 1) {
    for (StageAgent* a : agents) records.push_back(run(*a));
    return records;
  }
  std::vector<Stage> stages;
  for (StageAgent* a : agents) stages.push_back(begin(*a));
  std::vector<Stage*> order;  // the long ones first: the quick ones fill the gaps at the end
  for (Stage& s : stages) order.push_back(&s);
  std::stable_partition(order.begin(), order.end(),
                        [](const Stage* s) { return !s->done && !s->agent->quick(); });
  std::vector<std::function<void()>> work;
  for (Stage* s : order)
    work.emplace_back([this, s] {
      if (!s->done) train(*s);
      finish(*s);
    });
  run_jobs(jobs, work, stop_);
  for (const Stage& s : stages) records.push_back(s.record);
  return records;
}

}  // namespace gairl
