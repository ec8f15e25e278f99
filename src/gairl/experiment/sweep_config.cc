// Sweep configs: loading, checking and expanding the grid into named runs (sweep_config.h).
#include "gairl/experiment/sweep_config.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "gairl/core/error.h"
#include "gairl/pipeline/gairl_trainer.h"

namespace gairl {

namespace fs = std::filesystem;

namespace {

bool is_name(const std::string& s) {
  if (s.empty()) return false;
  for (char ch : s)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_')) return false;
  return true;
}

bool is_assignment(const std::string& s) {
  const size_t eq = s.find('=');
  return eq != std::string::npos && eq > 0;
}

void check_assignments(const SettingsContext& c, const char* key,
                       const std::vector<std::string>& set) {
  for (const std::string& s : set)
    if (!is_assignment(s))
      c.fail(key, fmt::format("entries must look like key=value (got \"{}\")", s));
}

void check_alphas(const SettingsContext& c, const char* key, const std::vector<double>& alphas) {
  for (double a : alphas) c.require(a >= 0 && std::isfinite(a), key, "values >= 0", a);
}

}  // namespace

void SweepTask::validate(const SettingsContext& c) const {
  if (!is_name(label))
    c.fail("label", fmt::format("must be letters, digits, '-' or '_' (got \"{}\")", label));
  if (label.find("__") != std::string::npos)
    c.fail("label",
           fmt::format("must not contain \"__\" (the run-name separator; got \"{}\")", label));
  c.require(!config.empty(), "config", "a base `gairl run` config path", config);
  for (const std::string& q : qualities)
    if (q != "optimal" && q != "suboptimal")
      c.fail("qualities",
             fmt::format("entries must be \"optimal\" or \"suboptimal\" (got \"{}\")", q));
  check_alphas(c, "alphas", alphas);
  check_assignments(c, "set", set);
  if (!std::isnan(optimal) && !std::isnan(low))
    c.require(optimal != low, "optimal", "different from low", optimal);
}

void SlurmSettings::validate(const SettingsContext& c) const {
  c.require(cpus_per_task >= 1, "cpus_per_task", ">= 1", cpus_per_task);
  c.require(max_parallel >= 0, "max_parallel", ">= 0 (0: no limit)", max_parallel);
  c.require(!mem.empty(), "mem", "a Slurm memory size such as \"4G\"", mem);
  c.require(!time.empty(), "time", "a Slurm time limit such as \"48:00:00\"", time);
}

void SweepSettings::validate(const SettingsContext& c) const {
  if (!is_name(name))
    c.fail("name", fmt::format("must be letters, digits, '-' or '_' (got \"{}\")", name));
  static const std::set<std::string> kAgents = {"gairl", "gail", "dqnd", "td3d",
                                                "dqnh",  "td3h", "bc"};
  for (const std::string& a : agents)
    if (!kAgents.count(a))
      c.fail(
          "agents",
          fmt::format("entries must be gairl, gail, dqnd, td3d, dqnh, td3h or bc (got \"{}\")", a));
  c.require(!seeds.empty(), "seeds", "a non-empty list", seeds);
  for (int s : seeds) c.require(s >= 0, "seeds", "values >= 0", s);
  if (std::set<int>(seeds.begin(), seeds.end()).size() != seeds.size())
    c.fail("seeds", "must not repeat a seed");
  check_alphas(c, "alphas", alphas);
  check_assignments(c, "set", set);
  const SettingsContext f = c.nested("fast");
  for (int s : fast.seeds) f.require(s >= 0, "seeds", "values >= 0", s);
  check_alphas(f, "alphas", fast.alphas);
  check_assignments(f, "set", fast.set);
}

SweepConfig parse_sweep_config(std::string_view text, const std::string& name,
                               const fs::path& dir) {
  toml::table root;
  try {
    root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    throw ConfigError(fmt::format("{}:{}:{}: {}", name, e.source().begin.line,
                                  e.source().begin.column, e.description()));
  }
  const SettingsContext top{name, ""};
  nlohmann::json j = detail::toml_to_json(root, top);
  nlohmann::json tasks = nlohmann::json::array();
  if (j.contains("tasks")) {
    tasks = j["tasks"];
    j.erase("tasks");
    if (!tasks.is_array()) top.fail("tasks", "must be an array of tables ([[tasks]])");
  }
  SweepConfig s;
  s.file = dir / name;
  {
    std::vector<std::string> known = settings_keys<SweepSettings>();
    known.push_back("tasks");
    detail::check_keys(j, known, top);
  }
  if (!j.contains("name")) top.fail("name", "is required (the sweep's name)");
  settings_from_json(j, s.settings, top);
  if (tasks.empty()) top.fail("tasks", "must list at least one task ([[tasks]])");
  std::set<std::string> labels;
  for (size_t i = 0; i < tasks.size(); ++i) {
    const SettingsContext c{name, fmt::format("tasks[{}]", i)};
    if (!tasks[i].is_object()) top.fail(fmt::format("tasks[{}]", i), "must be a table");
    if (!tasks[i].contains("label")) c.fail("label", "is required");
    if (!tasks[i].contains("config")) c.fail("config", "is required (a base run config)");
    SweepTask t;
    settings_from_json(tasks[i], t, c);
    if (!labels.insert(t.label).second)
      c.fail("label", fmt::format("\"{}\" is used by an earlier task", t.label));
    const fs::path base = (dir / t.config).lexically_normal();
    if (!fs::is_regular_file(base))
      c.fail("config", fmt::format("\"{}\": no such file ({})", t.config, base.string()));
    s.tasks.push_back(std::move(t));
  }
  return s;
}

SweepConfig load_sweep_config(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw IoError(fmt::format("{}: cannot be read", file.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  SweepConfig s =
      parse_sweep_config(ss.str(), file.filename().string(),
                         file.parent_path().empty() ? fs::path(".") : file.parent_path());
  s.file = file;
  return s;
}

std::string alpha_text(double alpha) {
  std::string s = fmt::format("{}", alpha);
  return s;
}

std::string run_name(const std::string& label, const std::string& env, const std::string& quality,
                     double alpha, int seed) {
  return fmt::format("{}__{}__{}__alpha{}__seed{}", label, env, quality, alpha_text(alpha), seed);
}

std::vector<std::string> RunSpec::args(int threads) const {
  std::vector<std::string> a = {"run", config.string()};
  for (const std::string& o : overrides) {
    a.push_back("--set");
    a.push_back(o);
  }
  // The run's share of the cores, not gairl run's default (every core): the sweep runs several
  // runs side by side, and each taking every core would oversubscribe them.
  a.push_back("--jobs");
  a.push_back(std::to_string(threads));
  a.push_back("--out");
  a.push_back(dir.string());
  if (gairl_only) a.push_back("--gairl-only");
  a.push_back("--resume");  // a killed run continues; a fresh folder starts
  return a;
}

nlohmann::json run_identity_args(const nlohmann::json& args) {
  if (!args.is_array()) return args;
  nlohmann::json kept = nlohmann::json::array();
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--jobs" && i + 1 < args.size()) {
      ++i;  // and its value
      continue;
    }
    kept.push_back(args[i]);
  }
  return kept;
}

nlohmann::json RunSpec::to_json(int threads) const {
  return {{"name", name},
          {"label", label},
          {"env", env},
          {"quality", quality},
          {"alpha", alpha},
          {"seed", seed},
          {"gairl_only", gairl_only},
          {"config", config.string()},
          {"overrides", overrides},
          {"args", args(threads)}};
}

namespace {

fs::path sweep_out_folder(const SweepSettings& s, bool fast) {
  if (fast)
    return s.fast.out.empty() ? fs::path("runs") / (s.name + "-fast") : fs::path(s.fast.out);
  return s.out.empty() ? fs::path("runs") / s.name : fs::path(s.out);
}

// The overrides every run of a task gets: the sweep's, the task's, then the fast profile's.
std::vector<std::string> task_overrides(const SweepSettings& s, const SweepTask& t, bool fast) {
  std::vector<std::string> common = s.set;
  common.insert(common.end(), t.set.begin(), t.set.end());
  if (fast) common.insert(common.end(), s.fast.set.begin(), s.fast.set.end());
  return common;
}

// The base config with the overrides, checked for structure (unknown keys, types, ranges);
// demonstrations and feedback sources are checked by `gairl run` itself.
GairlRunConfig load_task_config(const fs::path& base, const std::vector<std::string>& common,
                                const SweepTask& t, const SettingsContext& c) {
  GairlRunConfig rc = default_gairl_config();
  try {
    ConfigFile doc = ConfigFile::load(base);
    doc.set_all(common);
    doc.section("", rc);
  } catch (const ConfigError& e) {
    c.fail("config", fmt::format("\"{}\": {}", t.config, e.what()));
  }
  return rc;
}

// One run of a task's grid (its folder and gairl_only are the grid's to set).
RunSpec task_run(const SweepTask& t, const std::string& env, const fs::path& base,
                 const std::vector<std::string>& common, const std::string& q, double a, int seed) {
  RunSpec r;
  r.label = t.label;
  r.env = env;
  r.quality = q;
  r.alpha = a;
  r.seed = seed;
  r.name = run_name(t.label, env, q, a, seed);
  r.config = base;
  r.overrides = common;
  r.overrides.push_back(fmt::format("seed={}", seed));
  r.overrides.push_back(fmt::format("alpha={}", alpha_text(a)));
  r.overrides.push_back(fmt::format("demo_quality=\"{}\"", q));
  if (!t.demos.empty()) {
    std::string d = t.demos;
    const size_t at = d.find("{quality}");
    if (at != std::string::npos) d.replace(at, 9, q);
    r.overrides.push_back(fmt::format("demos=\"{}\"", d));
  }
  return r;
}

// sweep-NAME.json: the sweep's settings, each task's normalisation references and the runs.
nlohmann::json sweep_meta_json(const SweepConfig& sweep, const std::string& profile,
                               const nlohmann::json& task_refs, const std::vector<RunSpec>& runs) {
  const SweepSettings& s = sweep.settings;
  nlohmann::json run_names = nlohmann::json::array();
  for (const RunSpec& r : runs) run_names.push_back(r.name);
  return {{"name", s.name},     {"profile", profile.empty() ? "full" : profile},
          {"figure", s.figure}, {"baselines_once", s.baselines_once},
          {"agents", s.agents}, {"tasks", task_refs},
          {"runs", run_names},  {"config", sweep.file.string()}};
}

}  // namespace

SweepGrid expand_sweep(const SweepConfig& sweep, const std::string& profile) {
  const SweepSettings& s = sweep.settings;
  if (!profile.empty() && profile != "fast")
    throw ConfigError(fmt::format("--profile {}: unknown profile (known: fast)", profile));
  const bool fast = profile == "fast";
  const std::string file = sweep.file.filename().string();
  const fs::path dir = sweep.file.parent_path().empty() ? fs::path(".") : sweep.file.parent_path();
  SweepGrid g;
  g.name = s.name;
  g.out = sweep_out_folder(s, fast);
  const std::vector<int>& seeds = fast && !s.fast.seeds.empty() ? s.fast.seeds : s.seeds;
  nlohmann::json task_refs = nlohmann::json::array();
  std::map<std::string, std::string> names;
  for (size_t i = 0; i < sweep.tasks.size(); ++i) {
    const SweepTask& t = sweep.tasks[i];
    const SettingsContext c{file, fmt::format("tasks[{}]", i)};
    const fs::path base = (dir / t.config).lexically_normal();
    const std::vector<std::string> common = task_overrides(s, t, fast);
    const GairlRunConfig rc = load_task_config(base, common, t, c);
    std::vector<double> alphas = !t.alphas.empty() ? t.alphas : s.alphas;
    if (fast && !s.fast.alphas.empty()) alphas = s.fast.alphas;
    if (alphas.empty()) {
      try {
        alphas = {rc.alpha >= 0 ? rc.alpha : default_alpha(rc.env)};
      } catch (const ConfigError& e) {
        c.fail("alphas", e.what());
      }
    }
    const std::vector<std::string> qualities =
        t.qualities.empty() ? std::vector<std::string>{rc.demo_quality} : t.qualities;
    // baselines_once: the α whose runs train every agent.
    double full_alpha = alphas.front();
    try {
      const double paper = rc.alpha >= 0 ? rc.alpha : default_alpha(rc.env);
      for (double a : alphas)
        if (std::abs(a - paper) < 1e-12) full_alpha = a;
    } catch (const ConfigError&) {
    }
    for (const std::string& q : qualities) {
      for (double a : alphas) {
        for (int seed : seeds) {
          RunSpec r = task_run(t, rc.env, base, common, q, a, seed);
          r.gairl_only = s.baselines_once && a != full_alpha;
          r.dir = g.out / r.name;
          if (const auto [it, fresh] = names.emplace(r.name, t.label); !fresh)
            c.fail("label", fmt::format("run {} appears twice in the grid", r.name));
          g.runs.push_back(std::move(r));
        }
      }
    }
    task_refs.push_back({{"label", t.label},
                         {"env", rc.env},
                         {"optimal", detail::number_json(t.optimal)},
                         {"low", detail::number_json(t.low)},
                         {"optimal_source", t.optimal_source}});
  }
  g.meta = sweep_meta_json(sweep, profile, task_refs, g.runs);
  return g;
}

void select_tasks(SweepGrid& grid, const std::vector<std::string>& labels) {
  std::vector<std::string> known;
  for (const RunSpec& r : grid.runs)
    if (std::find(known.begin(), known.end(), r.label) == known.end()) known.push_back(r.label);
  for (const std::string& l : labels)
    if (std::find(known.begin(), known.end(), l) == known.end())
      throw ConfigError(fmt::format("--tasks: sweep {} has no task labelled \"{}\" (its tasks: {})",
                                    grid.name, l, fmt::join(known, ", ")));
  std::erase_if(grid.runs, [&](const RunSpec& r) {
    return std::find(labels.begin(), labels.end(), r.label) == labels.end();
  });
}

}  // namespace gairl
