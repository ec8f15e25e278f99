// Resume bookkeeping of a `gairl run` folder (see run_stages.h).
#include "gairl/pipeline/run_stages.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <utility>
#include <vector>

#include "gairl/core/error.h"
#include "gairl/core/json_file.h"
#include "gairl/rl/tensor_file.h"

namespace gairl {

namespace fs = std::filesystem;

namespace {
constexpr const char* kAgentCheckpointFormat = "gairl-agent-checkpoint";
constexpr const char* kStartAfresh = "remove the run folder to start the run afresh";
const std::string kCheckpointSuffix = ".checkpoint.safetensors";  // STAGES/<agent><suffix>
}  // namespace

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Curve::Curve(fs::path path, bool write) {
  if (!write) return;
  out_.open(path);
  if (!out_) throw IoError(fmt::format("{}: cannot be written", path.string()));
  out_ << "env_steps,mean,std,episodes\n";
  bytes_ = out_.tellp();
}

Curve Curve::reopen(const fs::path& path, uint64_t bytes) {
  truncate_file(path, bytes, kStartAfresh);
  Curve c(path, false);
  c.out_.open(path, std::ios::app);
  if (!c.out_) throw IoError(fmt::format("{}: cannot be written", path.string()));
  c.bytes_ = static_cast<std::streamoff>(bytes);
  return c;
}

void Curve::add(int64_t steps, const EvalResult& r) {
  if (!out_.is_open()) return;
  out_ << steps << ',' << fmt::format("{:.6g},{:.6g}", r.mean, r.std) << ',' << r.episodes << '\n';
  out_.flush();
  bytes_ = out_.tellp();
}

nlohmann::json Stages::load(const std::string& name) const {
  nlohmann::json j = read_json_file_or_null(file(name));
  if (!j.is_object())
    throw IoError(
        fmt::format("{}: not a stage record (JSON object); {}", file(name).string(), kStartAfresh));
  return j;
}

void Stages::save(const std::string& name, const nlohmann::json& j) const {
  fs::create_directories(dir_);
  write_file_atomic(file(name), j.dump(1) + "\n");
}

std::string first_difference(const nlohmann::json& a, const nlohmann::json& b) {
  for (const auto& [k, v] : a.items()) {
    if (!b.contains(k)) return k;
    if (b[k] == v) continue;
    if (v.is_object() && b[k].is_object()) {
      const std::string inner = first_difference(v, b[k]);
      if (inner != "?") return k + "." + inner;
    }
    return k;
  }
  for (const auto& [k, v] : b.items())
    if (!a.contains(k)) return k;
  return "?";
}

nlohmann::json with_defaults(nlohmann::json record, const nlohmann::json& defaults) {
  if (!record.is_object() || !defaults.is_object()) return record;
  for (const auto& [k, v] : defaults.items()) {
    if (!record.contains(k))
      record[k] = v;
    else
      record[k] = with_defaults(std::move(record[k]), v);
  }
  return record;
}

void truncate_log(const fs::path& log, uint64_t bytes, const fs::path& stages) {
  std::error_code ec;
  const uint64_t size = fs::file_size(log, ec);
  if (!ec && size > bytes) {
    int k = 1;
    while (fs::exists(stages / fmt::format("feedback-attempt-{}.jsonl", k))) ++k;
    fs::copy_file(log, stages / fmt::format("feedback-attempt-{}.jsonl", k), ec);
    if (ec)
      throw IoError(fmt::format("{}: cannot be copied before it is cut back: {}", log.string(),
                                ec.message()));
  }
  truncate_file(log, bytes, std::string("--resume needs it as Part 1 left it; ") + kStartAfresh);
}

void write_agent_checkpoint(const AgentCheckpoints& ck, const TensorMap& tensors,
                            nlohmann::json state, uint64_t curve_bytes, double wall_s,
                            int64_t next_checkpoint, int64_t env_steps) {
  state["format"] = kAgentCheckpointFormat;
  state["stage"] = {
      {"curve_bytes", curve_bytes}, {"wall_s", wall_s}, {"next_checkpoint", next_checkpoint}};
  save_state_file(ck.file, tensors, state);
  if (ck.stop_at >= 0 && env_steps >= ck.stop_at)
    throw InvalidState(fmt::format(
        "run stopped at step {} of an agent, after its checkpoint (stop_after)", env_steps));
}

void CheckpointObserver::after_phase(OffPolicyLoop& loop, const PhaseEvent& e) {
  if (ck_.every <= 0 || e.env_steps < next_ || loop.finished()) return;
  while (next_ <= e.env_steps) next_ += ck_.every;
  TensorMap tensors;
  nlohmann::json state = nlohmann::json::object();
  loop.save_state(tensors, state);
  if (ck_.extra) ck_.extra(tensors, state);
  write_agent_checkpoint(ck_, tensors, std::move(state), curve_.bytes(),
                         wall_before_ + seconds_since(t0_), next_, e.env_steps);
}

AgentCheckpoints agent_checkpoints(const fs::path& stages, const std::string& name, int64_t every,
                                   const std::string& stop_after) {
  AgentCheckpoints ck;
  ck.file = stages / (name + kCheckpointSuffix);
  ck.every = every;
  const std::string prefix = name + "@";
  if (stop_after.rfind(prefix, 0) == 0) ck.stop_at = std::stoll(stop_after.substr(prefix.size()));
  return ck;
}

LoadedAgentCheckpoint load_agent_checkpoint(const fs::path& file) {
  LoadedAgentCheckpoint c;
  std::tie(c.tensors, c.state) = load_state_file(file);
  const std::string where = file.string();
  if (c.state.value("format", "") != kAgentCheckpointFormat || !c.state.contains("stage"))
    throw IoError(
        fmt::format("{}: gairl_state is not an agent checkpoint's; remove it to train "
                    "the agent afresh",
                    where));
  try {
    const nlohmann::json& a = c.state.at("stage");
    c.curve_bytes = a.at("curve_bytes").get<uint64_t>();
    c.wall_s = a.at("wall_s").get<double>();
    c.next_checkpoint = a.at("next_checkpoint").get<int64_t>();
  } catch (const nlohmann::json::exception& e) {
    throw IoError(fmt::format("{}: agent fields: {}", where, e.what()));
  }
  return c;
}

std::string run_progress(const fs::path& run_dir) {
  // Part 1 first, then the agents in the order run_gairl trains them.
  static const std::vector<std::string> kOrder = {"part1", "bc",   "gairl", "dqnd",
                                                  "td3d",  "dqnh", "td3h",  "gail"};
  auto rank = [](const std::string& stage) {
    return std::find(kOrder.begin(), kOrder.end(), stage) - kOrder.begin();
  };
  const nlohmann::json config = read_json_file_or_null(run_dir / "stages" / "config.json");
  std::string of;  // " of <Part 2's steps>", the agents' budget
  if (config.is_object() && config.contains("part2") && config["part2"].contains("total_steps"))
    of = " of " + config["part2"]["total_steps"].dump();
  std::vector<std::pair<std::string, std::string>> done, going;  // (stage, text)
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(run_dir / "stages", ec)) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() == ".json" && name != "config.json") {
      const std::string stage = e.path().stem().string();
      done.emplace_back(stage, stage == "part1" ? "part 1" : stage);
    } else if (name.size() > kCheckpointSuffix.size() && name.ends_with(kCheckpointSuffix)) {
      const std::string agent = name.substr(0, name.size() - kCheckpointSuffix.size());
      std::string text = agent + " (unreadable checkpoint)";
      try {
        text = fmt::format("{} at step {}{}", agent,
                           load_state_only(e.path()).at("loop").at("env_steps").get<int64_t>(), of);
      } catch (const std::exception&) {
      }
      going.emplace_back(agent, text);
    }
  }
  if (done.empty() && going.empty()) return "not started";
  auto texts = [&](std::vector<std::pair<std::string, std::string>>& v) {
    std::sort(v.begin(), v.end(), [&](const auto& x, const auto& y) {
      return rank(x.first) != rank(y.first) ? rank(x.first) < rank(y.first) : x.first < y.first;
    });
    std::vector<std::string> t;
    for (const auto& [stage, text] : v) t.push_back(text);
    return fmt::format("{}", fmt::join(t, ", "));
  };
  std::string out = done.empty() ? "" : texts(done) + " done";
  if (!going.empty()) out += (out.empty() ? "" : "; ") + texts(going);
  return out;
}

void GairlCheckpointParts::save(TensorMap& tensors, nlohmann::json& state,
                                uint64_t log_bytes) const {
  nlohmann::json hs, bs, cs;
  h.save_state(tensors, hs, "gairl/h/");
  b2.save_state(tensors, bs, "gairl/b2/");
  channel.save_state(tensors, cs, "gairl/channel/");
  state["gairl"] = {{"h", hs}, {"b2", bs}, {"channel", cs}, {"log_bytes", log_bytes}};
}

void GairlCheckpointParts::load(const LoadedAgentCheckpoint& ck,
                                const std::filesystem::path& ck_file) const {
  const std::string where = ck_file.string();
  try {
    const nlohmann::json& g = ck.state.at("gairl");
    h.load_state(ck.tensors, g.at("h"), "gairl/h/", where);
    b2.load_state(ck.tensors, g.at("b2"), "gairl/b2/", where);
    channel.load_state(ck.tensors, g.at("channel"), "gairl/channel/", where);
  } catch (const nlohmann::json::exception& e) {
    throw IoError(fmt::format("{}: GAIRL fields: {}", where, e.what()));
  }
}

uint64_t gairl_checkpoint_log_bytes(const LoadedAgentCheckpoint& ck,
                                    const std::filesystem::path& ck_file) {
  try {
    return ck.state.at("gairl").at("log_bytes").get<uint64_t>();
  } catch (const nlohmann::json::exception& e) {
    throw IoError(fmt::format("{}: GAIRL fields: {}", ck_file.string(), e.what()));
  }
}

}  // namespace gairl
