// Reading finished runs and aggregating their seeds for `gairl report` (report.h).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <tuple>

#include "gairl/core/error.h"
#include "gairl/core/json_file.h"
#include "gairl/core/paths.h"
#include "gairl/envs/task_profile.h"
#include "gairl/experiment/report.h"
#include "gairl/pipeline/gairl_trainer.h"
#include "gairl/pipeline/run_stages.h"

namespace gairl {

namespace fs = std::filesystem;

const std::vector<std::string>& agent_order() {
  static const std::vector<std::string> kOrder = {"gairl", "gail", "dqnd", "td3d",
                                                  "dqnh",  "td3h", "bc"};
  return kOrder;
}

std::string agent_title(const std::string& a) {
  std::string t = a;
  for (char& ch : t) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  return t;
}

DemonstratorReturn demonstrator_return(const std::string& env) {
  const fs::path file = find_data(fmt::format("data/demonstrators/{}/optimal", env)) / "policy.json";
  const nlohmann::json j = read_json_file(file);
  const nlohmann::json* rec = nullptr;
  if (j.is_object() && j.contains("extra") && j["extra"].is_object())
    if (auto it = j["extra"].find("reference_eval"); it != j["extra"].end()) rec = &*it;
  if (!rec || !rec->is_object())
    throw IoError(fmt::format(
        "{}: no extra.reference_eval (the demonstrator's measured return, written by `gairl demos "
        "select`): the report normalises {} by it",
        file.string(), env));
  auto number = [&](const char* key) {
    auto it = rec->find(key);
    if (it == rec->end() || !it->is_number() || !std::isfinite(it->get<double>()))
      throw IoError(fmt::format("{}: extra.reference_eval.{} must be a finite number (got {})",
                                file.string(), key,
                                it == rec->end() ? std::string("nothing") : json_excerpt(*it)));
    return it->get<double>();
  };
  DemonstratorReturn d;
  d.mean = number("mean");
  d.std = number("std");
  const nlohmann::json episodes = rec->value("episodes", nlohmann::json()),
                       seed = rec->value("seed", nlohmann::json());
  if (!episodes.is_number_unsigned() || episodes.get<uint64_t>() < 1 ||
      episodes.get<uint64_t>() > INT32_MAX || !seed.is_number_unsigned() || d.std < 0)
    throw IoError(fmt::format(
        "{}: extra.reference_eval needs integers episodes >= 1 and seed >= 0, and std >= 0",
        file.string()));
  d.episodes = episodes.get<int>();
  d.seed = seed.get<uint64_t>();
  return d;
}

TaskReference builtin_reference(const std::string& env) {
  // The paper normalizes with "optimal performance as 1": the return of the optimal
  // demonstrator (DQN/TD3 trained on the true reward), read from the shipped demonstrator's own
  // record, or a fixed value where the task's row says so (envs/task_profile.cc).
  const NormalisationReference& r =
      task_profile(env,
                   "report: no reference (optimal return); give the task's `optimal` in the sweep "
                   "config")
          .reference;
  TaskReference out{r.optimal, r.low, r.note, r.optimal_variance};
  const size_t slot = r.note.find("{}");
  if (r.kind == ReferenceKind::kDemonstrator || slot != std::string::npos) {
    const DemonstratorReturn d = demonstrator_return(env);
    if (r.kind == ReferenceKind::kDemonstrator) out.optimal = d.mean;
    if (slot != std::string::npos)
      out.source.replace(slot, 2,
                         fmt::format("{:.1f} ± {:.1f} over {} episodes", d.mean, d.std, d.episodes));
  }
  return out;
}

std::string paper_label(const std::string& env, const std::string& quality) {
  if (const TaskProfile* task = find_task_profile(env))
    return quality == "optimal" ? task->label_optimal : task->label_suboptimal;
  return env + "-" + quality;
}

CurveXY read_curve(const fs::path& p) {
  CurveXY c;
  std::ifstream f(p);
  std::string line;
  std::getline(f, line);  // header: env_steps,mean,std,episodes
  while (std::getline(f, line)) {
    std::stringstream ss(line);
    std::string a, b;
    if (!std::getline(ss, a, ',') || !std::getline(ss, b, ',')) continue;
    try {
      c.x.push_back(std::stod(a));
      c.y.push_back(std::stod(b));
    } catch (const std::exception&) {
      throw IoError(fmt::format("{}: malformed line \"{}\"", p.string(), line));
    }
  }
  return c;
}

namespace {

double json_number(const nlohmann::json& j, double fallback = std::nan("")) {
  if (j.is_number()) return j.get<double>();
  if (j.is_string()) {
    const std::string s = j.get<std::string>();
    if (s == "nan") return std::nan("");
    if (s == "inf") return INFINITY;
    if (s == "-inf") return -INFINITY;
  }
  return fallback;
}

void add_run(const fs::path& dir, LoadedResults& out) {
  nlohmann::json s = read_json_file_or_null(dir / "summary.json");
  if (!s.is_object() || !s.contains("agents") || !s["agents"].is_object()) {
    out.skipped.push_back(dir.string());
    return;
  }
  RunResult r;
  r.dir = dir;
  r.env = s.value("env", "");
  r.seed = s.value("seed", 0);
  r.alpha = json_number(s.value("alpha", nlohmann::json()), 0);
  r.quality = s.contains("config") ? s["config"].value("demo_quality", "") : "";
  const nlohmann::json meta = read_json_file_or_null(dir / "run.json");
  r.label = meta.is_object() ? meta.value("label", "") : "";
  if (r.label.empty()) r.label = paper_label(r.env, r.quality);
  if (meta.is_object() && meta.contains("quality")) r.quality = meta["quality"].get<std::string>();
  static const nlohmann::json kDefaults = settings_to_json(GairlRunConfig{});
  r.settings = with_defaults(
      s.contains("config") && s["config"].is_object() ? s["config"] : nlohmann::json::object(),
      kDefaults);
  r.settings.erase("seed");
  r.settings.erase("alpha");
  r.summary = std::move(s);
  if (fs::is_directory(dir / "curves"))
    for (const auto& e : fs::directory_iterator(dir / "curves"))
      if (e.path().extension() == ".csv") r.curves[e.path().stem().string()] = read_curve(e.path());
  out.runs.push_back(std::move(r));
}

void read_sweep_meta(const fs::path& p, LoadedResults& out) {
  const nlohmann::json j = read_json_file_or_null(p);
  if (!j.is_object() || !j.contains("tasks")) return;
  for (const auto& t : j["tasks"]) {
    const std::string label = t.value("label", "");
    const std::string env = t.value("env", "");
    const double opt = json_number(t.value("optimal", nlohmann::json()));
    const double low = json_number(t.value("low", nlohmann::json()));
    // The built-in reference only where the sweep gives no `optimal` (a demonstrator's record is
    // not read for a task that overrides it).
    TaskReference ref{NAN, 0, "", -1};
    if (std::isnan(opt)) {
      try {
        ref = builtin_reference(env);
      } catch (const ConfigError&) {
      }
    } else {
      if (const TaskProfile* task = find_task_profile(env)) ref.low = task->reference.low;
      ref.optimal = opt;
      ref.source = t.value("optimal_source", "");
      if (ref.source.empty()) ref.source = "the sweep config's `optimal`";
      ref.optimal_variance = -1;
    }
    if (!std::isnan(low)) ref.low = low;
    if (!label.empty() && !std::isnan(ref.optimal)) out.references[label] = ref;
  }
}

// The value at a dotted path ("gail.total_steps") as text, for messages.
std::string value_at(const nlohmann::json& j, const std::string& path) {
  const nlohmann::json* v = &j;
  for (size_t at = 0; at <= path.size();) {
    const size_t dot = std::min(path.find('.', at), path.size());
    const std::string key = path.substr(at, dot - at);
    if (!v->is_object() || !v->contains(key)) return "(none)";
    v = &(*v)[key];
    at = dot + 1;
  }
  return v->dump();
}

// A task run with several demonstration qualities (qualities = ["optimal", "suboptimal"]) is
// reported as one label per quality, "<task>-<quality>": their numbers must not be averaged.
void split_labels_by_quality(LoadedResults& out) {
  std::map<std::string, std::set<std::string>> qualities;
  for (const RunResult& r : out.runs) qualities[r.label].insert(r.quality);
  for (RunResult& r : out.runs) {
    r.task = r.label;
    if (qualities[r.label].size() > 1) r.label += "-" + r.quality;
  }
}

// One label is one experiment: its runs share their settings but seed and α, and each α and
// seed is there once. Otherwise averaging over "seeds" would mix budgets or count a run twice.
void check_one_experiment_per_label(const LoadedResults& out) {
  std::map<std::string, const RunResult*> first;
  std::map<std::tuple<std::string, double, int>, const RunResult*> seen;
  for (const RunResult& r : out.runs) {
    auto [it, fresh] = first.emplace(r.label, &r);
    if (!fresh && it->second->settings != r.settings) {
      const std::string key = first_difference(it->second->settings, r.settings);
      throw ConfigError(fmt::format(
          "report: {} and {} are both {} but were run with other settings ('{}': {} and {}); "
          "report them separately, or give their sweeps' tasks different labels",
          it->second->dir.string(), r.dir.string(), r.label, key,
          value_at(it->second->settings, key), value_at(r.settings, key)));
    }
    auto [jt, once] = seen.emplace(std::make_tuple(r.label, r.alpha, r.seed), &r);
    if (!once)
      throw ConfigError(fmt::format(
          "report: {} and {} are both {} α = {} seed {} (the same run twice?); give only one "
          "of them",
          jt->second->dir.string(), r.dir.string(), r.label, r.alpha, r.seed));
  }
}

// The agents other than GAIRL do not depend on α (Part 1 uses alpha1; their streams are the
// seed's): a GAIRL-only run of an α sweep takes them from the run of the same label, quality and
// seed that trained them (the one with the most agents, then the first found).
void borrow_alpha_free_agents(LoadedResults& out) {
  for (RunResult& r : out.runs) {
    const nlohmann::json& mine = r.summary["agents"];
    if (mine.size() != 1 || !mine.contains("gairl")) continue;
    const RunResult* from = nullptr;
    for (const RunResult& o : out.runs)
      if (&o != &r && o.label == r.label && o.quality == r.quality && o.seed == r.seed &&
          o.env == r.env && o.borrowed.empty() && o.summary["agents"].size() > 1 &&
          (!from || o.summary["agents"].size() > from->summary["agents"].size()))
        from = &o;
    if (!from) {
      out.incomplete.push_back(r.dir.string());
      continue;
    }
    for (const auto& [agent, entry] : from->summary["agents"].items()) {
      if (agent == "gairl") continue;
      r.summary["agents"][agent] = entry;
      r.borrowed[agent] = from->dir;
      auto c = from->curves.find(agent);
      if (c != from->curves.end()) r.curves[agent] = c->second;
    }
  }
}

}  // namespace

LoadedResults load_results(const std::vector<fs::path>& dirs) {
  LoadedResults out;
  for (const fs::path& d : dirs) {
    if (!fs::exists(d)) throw IoError(fmt::format("{}: no such folder", d.string()));
    std::vector<fs::path> found;
    if (fs::exists(d / "summary.json") || fs::exists(d / "run.json")) found.push_back(d);
    for (const auto& e : fs::recursive_directory_iterator(d)) {
      const fs::path& p = e.path();
      if (p.filename() == "run.json" || p.filename() == "summary.json") {
        if (p.parent_path() != d) found.push_back(p.parent_path());
      } else if (p.extension() == ".json" && p.filename().string().rfind("sweep-", 0) == 0) {
        read_sweep_meta(p, out);
      }
    }
    std::sort(found.begin(), found.end());
    found.erase(std::unique(found.begin(), found.end()), found.end());
    for (const fs::path& run : found) add_run(run, out);
  }
  split_labels_by_quality(out);
  check_one_experiment_per_label(out);
  borrow_alpha_free_agents(out);
  if (out.runs.empty())
    throw ConfigError(
        "report: no finished run (a folder with summary.json) under the given "
        "folders");
  return out;
}

namespace {

MeanCi pooled_ci(const Pooled& p, double level = 0.95) {
  MeanCi m;
  m.n = static_cast<int>(p.n);
  m.mean = p.mean;
  if (p.n >= 2) {
    m.std = p.std * std::sqrt(double(p.n) / double(p.n - 1));
    m.half = student_t_quantile(0.5 + level / 2, double(p.n - 1)) * m.std / std::sqrt(double(p.n));
  }
  return m;
}

int label_rank(const std::string& label) {
  static const std::vector<std::string> kPaper = {"CO", "CS", "MC", "LL", "IDP", "HP", "HC"};
  // "HP-reduced", "CS-optimal": ranked with the paper's label before the '-'.
  auto it = std::find(kPaper.begin(), kPaper.end(), label);
  if (it == kPaper.end())
    it = std::find(kPaper.begin(), kPaper.end(), label.substr(0, label.find('-')));
  return it == kPaper.end() ? static_cast<int>(kPaper.size())
                            : static_cast<int>(it - kPaper.begin());
}

}  // namespace

std::vector<GroupAggregate> aggregate(const LoadedResults& results) {
  std::map<std::pair<std::string, double>, std::vector<const RunResult*>> by_group;
  for (const RunResult& r : results.runs) by_group[{r.label, r.alpha}].push_back(&r);
  std::vector<GroupAggregate> groups;
  for (const auto& [key, runs] : by_group) {
    GroupAggregate g;
    g.label = key.first;
    g.alpha = key.second;
    g.env = runs[0]->env;
    g.quality = runs[0]->quality;
    auto ref = results.references.find(runs[0]->task);
    g.reference = ref != results.references.end() ? ref->second : builtin_reference(g.env);
    try {
      g.paper_alpha = std::abs(default_alpha(g.env) - g.alpha) < 1e-12;
    } catch (const ConfigError&) {
    }
    std::vector<double> dm, ds, dv;
    std::vector<int64_t> dn;
    for (const RunResult* r : runs) {
      g.seeds.push_back(r->seed);
      const auto& d = r->summary["demonstrations"];
      dm.push_back(json_number(d["mean"]));
      ds.push_back(json_number(d["std"]));
      dn.push_back(d.value("episodes", 0));
      dv.push_back(ds.back() * ds.back());
    }
    g.demos = mean_ci(dm);
    g.demos_pooled = pooled_ci(pool_groups(dm, ds, dn));
    g.demos_variance = mean_ci(dv);
    const double span = g.reference.optimal - g.reference.low;
    for (const std::string& a : agent_order()) {
      std::vector<double> ret, norm, var, steps, wall, fb, from_alpha;
      std::vector<CurveXY> curves;
      for (const RunResult* r : runs) {
        const auto& agents = r->summary["agents"];
        if (!agents.contains(a)) continue;
        const auto& s = agents[a];
        ret.push_back(json_number(s["eval"]["mean"]));
        norm.push_back((ret.back() - g.reference.low) / span);
        if (s.contains("test_runs")) var.push_back(json_number(s["test_runs"]["variance"]));
        steps.push_back(json_number(s.value("env_steps", nlohmann::json()), 0));
        wall.push_back(json_number(s.value("wall_s", nlohmann::json()), 0));
        const auto& f = r->summary.value("feedback", nlohmann::json::object());
        fb.push_back(a == "bc"      ? 0
                     : a == "gairl" ? json_number(f.value("events", nlohmann::json()), 0)
                                    : json_number(f.value("part1_events", nlohmann::json()), 0));
        auto c = r->curves.find(a);
        if (c != r->curves.end()) curves.push_back(c->second);
        auto b = r->borrowed.find(a);
        if (b != r->borrowed.end())
          for (const RunResult& o : results.runs)
            if (o.dir == b->second &&
                std::find(from_alpha.begin(), from_alpha.end(), o.alpha) == from_alpha.end())
              from_alpha.push_back(o.alpha);
      }
      if (ret.empty()) continue;
      AgentAggregate& ag = g.agents[a];
      ag.ret = mean_ci(ret);
      ag.normalized = mean_ci(norm);
      ag.variance = mean_ci(var);
      ag.env_steps = mean_ci(steps);
      ag.wall_s = mean_ci(wall);
      ag.feedback = mean_ci(fb);
      ag.curve = align_curves(curves);
      ag.from_alpha = from_alpha;
    }
    std::sort(g.seeds.begin(), g.seeds.end());
    groups.push_back(std::move(g));
  }
  std::stable_sort(groups.begin(), groups.end(),
                   [](const GroupAggregate& a, const GroupAggregate& b) {
                     const int ra = label_rank(a.label), rb = label_rank(b.label);
                     if (ra != rb) return ra < rb;
                     if (a.label != b.label) return a.label < b.label;
                     return a.alpha < b.alpha;
                   });
  return groups;
}

}  // namespace gairl
