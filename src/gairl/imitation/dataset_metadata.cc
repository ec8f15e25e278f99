// metadata.json of a Minari dataset: writing Minari's keys (plus our `gairl` extras) and
// reading them back with messages that name the file and the key.
#include "gairl/imitation/dataset_metadata.h"

#include <fmt/format.h>

#include <cmath>

#include "gairl/core/error.h"
#include "gairl/core/json_file.h"
#include "gairl/core/paths.h"
#include "gairl/core/sha256.h"
#include "gairl/envs/task_profile.h"
#include "gairl/rl/tensor_file.h"

namespace gairl::detail {
namespace {

void replace_all(std::string& s, std::string_view from, std::string_view to) {
  for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
    s.replace(p, from.size(), to);
}

// Gymnasium's EnvSpec.to_json() fields (Gymnasium 1.0 names).
std::string env_spec_text(const DatasetInfo& info) {
  nlohmann::json spec = {
      {"id", info.env_id},
      {"entry_point", nullptr},
      {"reward_threshold", nullptr},
      {"nondeterministic", false},
      {"max_episode_steps", nullptr},
      {"order_enforce", true},
      {"disable_env_checker", false},
      {"kwargs", nlohmann::json::object()},
      {"additional_wrappers", nlohmann::json::array()},
      {"vector_entry_point", nullptr},
  };
  // Gymnasium's entry point and kwargs of the task, so that Minari's recover_environment() can
  // build the environment from env_spec (null for an id without a row in the task table).
  if (const TaskProfile* task = find_task_profile(info.env_id)) {
    spec["entry_point"] = task->entry_point;
    spec["kwargs"] = task->entry_kwargs;
  }
  if (info.reward_threshold != 0) spec["reward_threshold"] = info.reward_threshold;
  if (info.max_episode_steps > 0) spec["max_episode_steps"] = info.max_episode_steps;
  return spec.dump();
}

class MetaReader {
 public:
  MetaReader(const nlohmann::json& j, const std::string& file) : j_(j), file_(file) {}

  [[noreturn]] void fail(const std::string& key, const std::string& why) const {
    throw IoError(file_ + ": '" + key + "' " + why);
  }
  const nlohmann::json& need(const std::string& key) const {
    auto it = j_.find(key);
    if (it == j_.end()) throw IoError(file_ + ": missing '" + key + "'");
    return *it;
  }
  int64_t integer(const std::string& key) const {
    const nlohmann::json& v = need(key);
    if (!v.is_number_integer() || v.get<int64_t>() < 0)
      fail(key, "must be a non-negative integer (got " + json_excerpt(v) + ")");
    return v.get<int64_t>();
  }
  // Optional text; Minari writes some of these as lists of strings (several authors).
  std::string text(const std::string& key) const {
    auto it = j_.find(key);
    if (it == j_.end() || it->is_null()) return "";
    if (it->is_string()) return it->get<std::string>();
    if (it->is_array()) {
      std::string s;
      for (const auto& e : *it) {
        if (!e.is_string()) fail(key, "must be a string or a list of strings");
        s += (s.empty() ? "" : ", ") + e.get<std::string>();
      }
      return s;
    }
    fail(key, "must be a string (got " + json_excerpt(*it) + ")");
  }
  // A value Minari stores as a JSON string holding JSON; an object is accepted as well.
  nlohmann::json embedded(const std::string& key) const {
    const nlohmann::json& v = need(key);
    if (v.is_object()) return v;
    if (!v.is_string()) fail(key, "must be a JSON string or object (got " + json_excerpt(v) + ")");
    std::string t = v.get<std::string>();
    // Python's json writes infinite floats as bare Infinity / -Infinity.
    replace_all(t, "-Infinity", "\"-inf\"");
    replace_all(t, "Infinity", "\"inf\"");
    try {
      return parse_json_text(t);
    } catch (const nlohmann::json::exception& e) {
      fail(key, std::string("is not valid JSON text (") + e.what() + ")");
    }
  }
  Space space(const std::string& key) const {
    nlohmann::json s = embedded(key);
    if (!s.is_object())
      fail(key, "must describe a space as an object (got " + json_excerpt(s) + ")");
    const std::string type =
        s.contains("type") && s["type"].is_string() ? s["type"].get<std::string>() : "";
    if (s.contains("start") && !(s["start"].is_number_integer() && s["start"] == 0))
      fail(key, "has a Discrete start other than 0, which gairl does not support");
    if (s.contains("dtype") && type == "Box" && s["dtype"] != "float32" && s["dtype"] != "float64")
      fail(key, "has dtype " + json_excerpt(s["dtype"]) + " (expected float32 or float64)");
    if (s.contains("shape") && type == "Box" && !(s["shape"].is_array() && s["shape"].size() == 1))
      fail(key, "has shape " + json_excerpt(s["shape"]) +
                    " (gairl supports one-dimensional Box spaces)");
    try {
      return Space::from_json(s);
    } catch (const Error& e) {
      fail(key, std::string("is not a valid space: ") + e.what());
    }
  }

 private:
  const nlohmann::json& j_;
  const std::string& file_;
};

}  // namespace

std::string space_text(const Space& s) {
  std::string t = s.to_json().dump();
  replace_all(t, "\"-inf\"", "-Infinity");
  replace_all(t, "\"inf\"", "Infinity");
  return t;
}

nlohmann::json metadata_json(const Dataset& d, double size_mb) {
  const DatasetInfo& info = d.info;
  ReturnStats r = episode_returns(d);
  nlohmann::json extras = info.gairl.is_object() ? info.gairl : nlohmann::json::object();
  extras["return_mean"] = r.mean;
  extras["return_std"] = r.std;
  nlohmann::json returns = nlohmann::json::array();
  for (const auto& e : d.episodes) returns.push_back(e.total_return());
  extras["episode_returns"] = returns;
  return {
      {"dataset_id", info.dataset_id},
      {"total_episodes", d.episodes.size()},
      {"total_steps", d.total_steps()},
      {"data_format", "hdf5"},
      {"observation_space", space_text(info.observation_space)},
      {"action_space", space_text(info.action_space)},
      {"env_spec", env_spec_text(info)},
      {"algorithm_name", info.algorithm_name},
      {"author", info.author},
      {"author_email", info.author_email},
      {"code_permalink", info.code_permalink},
      {"description", info.description},
      {"minari_version", kMinariVersion},
      {"dataset_size", std::round(size_mb * 10) / 10},
      {"requirements", nlohmann::json::array()},
      {"gairl", extras},
  };
}

DatasetInfo parse_metadata(const std::string& text, const std::string& file) {
  nlohmann::json j;
  try {
    j = parse_json_text(text);
  } catch (const nlohmann::json::exception& e) {
    throw IoError(file + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object()) throw IoError(file + ": must hold a JSON object (got " + j.type_name() + ")");
  MetaReader m(j, file);
  DatasetInfo info;
  const nlohmann::json& id = m.need("dataset_id");
  if (!id.is_string()) m.fail("dataset_id", "must be a string (got " + json_excerpt(id) + ")");
  info.dataset_id = id.get<std::string>();
  int64_t episodes = m.integer("total_episodes");
  if (episodes > 10'000'000)
    m.fail("total_episodes", fmt::format("is implausibly large ({})", episodes));
  info.total_episodes = static_cast<int>(episodes);
  info.total_steps = m.integer("total_steps");
  if (j.contains("data_format") && j["data_format"] != "hdf5")
    m.fail("data_format", "is " + json_excerpt(j["data_format"]) + "; gairl reads only \"hdf5\"");
  info.observation_space = m.space("observation_space");
  info.action_space = m.space("action_space");

  nlohmann::json spec = m.embedded("env_spec");
  if (!spec.is_object() || !spec.contains("id") || !spec["id"].is_string())
    m.fail("env_spec", "must hold an object with a string 'id'");
  info.env_id = spec["id"].get<std::string>();
  if (spec.contains("max_episode_steps") && !spec["max_episode_steps"].is_null()) {
    if (!spec["max_episode_steps"].is_number_integer())
      m.fail("env_spec", "has a max_episode_steps that is not an integer");
    info.max_episode_steps = spec["max_episode_steps"].get<int>();
  }
  if (spec.contains("reward_threshold") && spec["reward_threshold"].is_number())
    info.reward_threshold = spec["reward_threshold"].get<double>();

  info.algorithm_name = m.text("algorithm_name");
  info.author = m.text("author");
  info.author_email = m.text("author_email");
  info.code_permalink = m.text("code_permalink");
  info.description = m.text("description");
  info.minari_version = m.text("minari_version");
  if (j.contains("gairl")) {
    if (!j["gairl"].is_object()) m.fail("gairl", "must be an object");
    info.gairl = j["gairl"];
  }
  return info;
}

void check_data_digest(const std::filesystem::path& dir, const DatasetInfo& info,
                       const std::string& name) {
  const std::string meta = name + "/data/metadata.json";
  const nlohmann::json* d = nullptr;
  if (auto s = info.gairl.find("sha256"); s != info.gairl.end()) {
    if (!s->is_object() || !s->contains("main_data.hdf5") || !(*s)["main_data.hdf5"].is_string())
      throw IoError(
          fmt::format("{}: gairl.sha256 must be {{\"main_data.hdf5\": 64 hex digits}} "
                      "(got {})",
                      meta, s->dump()));
    d = &(*s)["main_data.hdf5"];
  } else if (is_shipped_data(dir)) {
    throw IoError(
        fmt::format("{}: no gairl.sha256: a shipped dataset records the SHA-256 of main_data.hdf5 "
                    "(scripts/write-digests.sh writes it)",
                    meta));
  }
  if (d) check_sha256(dir / "data" / "main_data.hdf5", d->get<std::string>(), meta);
}

}  // namespace gairl::detail

namespace gairl {

void write_dataset_digest(const std::filesystem::path& dir) {
  const std::filesystem::path meta = dir / "data" / "metadata.json";
  nlohmann::json j = read_json_file(meta, "is " + dir.string() + " a Minari dataset folder?");
  if (!j.is_object() || (j.contains("gairl") && !j["gairl"].is_object()))
    throw IoError(meta.string() + ": not a dataset's metadata (an object with a `gairl` object)");
  j["gairl"]["sha256"] = {{"main_data.hdf5", sha256_file(dir / "data" / "main_data.hdf5")}};
  write_file_atomic(meta, j.dump(2) + "\n");
}

}  // namespace gairl
