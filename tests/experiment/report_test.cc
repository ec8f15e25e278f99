// `gairl report` on synthetic runs with known means and CIs: values of the aggregates, the
// figures drawn, the HTML tables and report.json (experiment/report.h).
#include "gairl/experiment/report.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <regex>

#include "gairl/core/error.h"
#include "gairl/pipeline/gairl_trainer.h"
#include "test_dir.h"

namespace gairl {
namespace {

namespace fs = std::filesystem;
using testing::fresh_dir;
using testing::read_file;
using testing::write_file;

constexpr double kT2 = 4.302652729911275;  // t(0.975, 2): three seeds

// A run folder as `gairl run` leaves it, with the numbers given.
void fake_run(const fs::path& dir, const std::string& quality, double alpha, int seed,
              double gairl_mean, double variance, double demo_mean,
              const std::vector<std::pair<double, double>>& gairl_curve) {
  nlohmann::json agents;
  for (const char* a : {"gairl", "gail", "dqnd", "dqnh", "bc"}) {
    const double m = std::string(a) == "gairl" ? gairl_mean : 100 + seed;
    agents[a] = {{"eval", {{"mean", m}, {"std", 1.0}, {"episodes", 100}}},
                 {"test_runs", {{"runs", 10}, {"variance", variance}}},
                 {"env_steps", 1000 * (seed + 1)},
                 {"wall_s", 2.0}};
  }
  const nlohmann::json s = {
      {"env", "CartPole-v1"},
      {"seed", seed},
      {"alpha", alpha},
      {"demonstrations", {{"mean", demo_mean}, {"std", 10.0}, {"episodes", 10}}},
      {"agents", agents},
      {"feedback", {{"events", 300 + seed}, {"part1_events", 100}}},
      {"config", {{"demo_quality", quality}}}};
  write_file(dir / "summary.json", s.dump());
  std::string csv = "env_steps,mean,std,episodes\n";
  for (const auto& [x, y] : gairl_curve)
    csv += std::to_string(x) + "," + std::to_string(y) + ",0,10\n";
  write_file(dir / "curves" / "gairl.csv", csv);
  // GAIL's points fall at different steps per seed (Part 1 ends at different steps).
  write_file(
      dir / "curves" / "gail.csv",
      "env_steps,mean,std,episodes\n" + std::to_string(seed * 10) + ",0,0,10\n2000,200,0,10\n");
}

class ReportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fresh_dir("rep");
    const double means[] = {400, 450, 500}, vars[] = {10, 20, 30}, demos[] = {100, 110, 120};
    for (int s = 0; s < 3; ++s) {
      fake_run(dir_ / "runs" / ("CS__a1__s" + std::to_string(s)), "suboptimal", 1.0, s, means[s],
               vars[s], demos[s], {{1000, 100.0 * (s + 1)}, {2000, 100.0 * (s + 2)}});
      fake_run(dir_ / "runs" / ("CS__a05__s" + std::to_string(s)), "suboptimal", 0.5, s, 250, 0,
               demos[s], {{1000, 1}});
    }
    fake_run(dir_ / "runs" / "CO__a1__s0", "optimal", 1.0, 0, 500, 0, 500, {{1000, 500}});
    fs::create_directories(dir_ / "runs" / "unfinished");
    write_file(dir_ / "runs" / "unfinished" / "run.json", "{}");
  }
  void TearDown() override { fs::remove_all(dir_); }
  const GroupAggregate& group(const std::vector<GroupAggregate>& gs, const std::string& label,
                              double alpha) {
    for (const GroupAggregate& g : gs)
      if (g.label == label && g.alpha == alpha) return g;
    throw std::runtime_error("no group");
  }
  fs::path dir_;
};

TEST_F(ReportTest, AggregatesSeedsWithStudentT) {
  const LoadedResults r = load_results({dir_ / "runs"});
  EXPECT_EQ(r.runs.size(), 7u);
  ASSERT_EQ(r.skipped.size(), 1u);
  const std::vector<GroupAggregate> gs = aggregate(r);
  ASSERT_EQ(gs.size(), 3u);
  EXPECT_EQ(gs[0].label, "CO");  // the paper's order
  const GroupAggregate& g = group(gs, "CS", 1.0);
  EXPECT_TRUE(g.paper_alpha);
  EXPECT_EQ(g.seeds, (std::vector<int>{0, 1, 2}));
  const AgentAggregate& a = g.agents.at("gairl");
  EXPECT_DOUBLE_EQ(a.ret.mean, 450);
  EXPECT_NEAR(a.ret.std, 50, 1e-9);
  EXPECT_NEAR(a.ret.half, kT2 * 50 / std::sqrt(3.0), 1e-6);
  EXPECT_NEAR(a.normalized.mean, 0.9, 1e-12);  // CartPole: optimal 500, low 0
  EXPECT_NEAR(a.normalized.half, kT2 * 0.1 / std::sqrt(3.0), 1e-8);
  EXPECT_NEAR(a.variance.mean, 20, 1e-12);
  EXPECT_NEAR(a.variance.half, kT2 * 10 / std::sqrt(3.0), 1e-6);
  EXPECT_NEAR(a.env_steps.mean, 2000, 1e-9);
  EXPECT_NEAR(a.feedback.mean, 301, 1e-9);
  EXPECT_NEAR(g.agents.at("gail").feedback.mean, 100, 1e-9);
  EXPECT_NEAR(g.agents.at("bc").feedback.mean, 0, 1e-9);
  // Demonstrations: over seeds 110 ± t·10/√3; pooled over 30 episodes: population variance
  // 100 (within) + 200/3 (between).
  EXPECT_NEAR(g.demos.mean, 110, 1e-12);
  EXPECT_NEAR(g.demos.half, kT2 * 10 / std::sqrt(3.0), 1e-6);
  EXPECT_EQ(g.demos_pooled.n, 30);
  EXPECT_NEAR(g.demos_pooled.std, std::sqrt((100 + 200.0 / 3) * 30 / 29), 1e-9);
  EXPECT_NEAR(g.demos_variance.mean, 100, 1e-12);
  // Curves: same steps in every seed → kept; different → interpolated on the common range.
  ASSERT_EQ(a.curve.x.size(), 2u);
  EXPECT_DOUBLE_EQ(a.curve.y[0].mean, 200);
  EXPECT_DOUBLE_EQ(a.curve.y[1].mean, 300);
  EXPECT_NEAR(a.curve.y[1].half, kT2 * 100 / std::sqrt(3.0), 1e-6);
  const AlignedCurve& gail = g.agents.at("gail").curve;
  EXPECT_EQ(gail.x.size(), 100u);
  EXPECT_DOUBLE_EQ(gail.x.front(), 20);
  EXPECT_DOUBLE_EQ(gail.x.back(), 2000);
  EXPECT_NEAR(gail.y.back().mean, 200, 1e-9);
  EXPECT_FALSE(group(gs, "CS", 0.5).paper_alpha);
}

// A GAIRL-only run (an α sweep's baselines_once) shows the other agents of the run of the same
// label, quality and seed; with no such run it shows GAIRL only and is listed as incomplete.
TEST_F(ReportTest, GairlOnlyRunsTakeTheOtherAgentsOfTheirSeedsFullRun) {
  for (int s = 0; s < 3; ++s) {
    const fs::path d = dir_ / "runs" / ("CS__a2__s" + std::to_string(s));
    fake_run(d, "suboptimal", 2.0, s, 300 + s, 0, 100, {{1000, 5}});
    nlohmann::json j = nlohmann::json::parse(read_file(d / "summary.json"));
    j["agents"] = {{"gairl", j["agents"]["gairl"]}};
    write_file(d / "summary.json", j.dump());
    fs::remove(d / "curves" / "gail.csv");
  }
  const fs::path lone = dir_ / "runs" / "MC__a2__s0";
  fake_run(lone, "suboptimal", 2.0, 0, -150, 0, -170, {{1000, -200}});
  nlohmann::json j = nlohmann::json::parse(read_file(lone / "summary.json"));
  j["env"] = "MountainCar-v0";
  j["agents"] = {{"gairl", j["agents"]["gairl"]}};
  write_file(lone / "summary.json", j.dump());

  const LoadedResults r = load_results({dir_ / "runs"});
  ASSERT_EQ(r.incomplete.size(), 1u);
  EXPECT_EQ(fs::path(r.incomplete[0]).filename(), "MC__a2__s0");
  const std::vector<GroupAggregate> gs = aggregate(r);
  const GroupAggregate& g = group(gs, "CS", 2.0);
  EXPECT_DOUBLE_EQ(g.agents.at("gairl").ret.mean, 301);  // its own
  for (const char* a : {"gail", "dqnd", "dqnh", "bc"}) {
    ASSERT_TRUE(g.agents.count(a)) << a;
    EXPECT_DOUBLE_EQ(g.agents.at(a).ret.mean, 101) << a;  // the full runs' 100 + seed
  }
  EXPECT_EQ(g.agents.at("gail").curve.x.back(), 2000);  // the full run's curve too
  for (const RunResult& run : r.runs) {
    const std::string n = run.dir.filename().string();
    if (n.rfind("CS__a2__", 0) == 0) {
      ASSERT_EQ(run.borrowed.size(), 4u) << n;
      // From a full run of its seed (α 1 or 0.5), not from another GAIRL-only run.
      const std::string from = run.borrowed.at("dqnd").filename().string();
      EXPECT_TRUE(from == "CS__a1__s" + n.substr(n.size() - 1) ||
                  from == "CS__a05__s" + n.substr(n.size() - 1))
          << from;
    } else {
      EXPECT_TRUE(run.borrowed.empty()) << n;
    }
  }
  EXPECT_EQ(g.agents.at("dqnd").from_alpha.size(), 1u);  // every seed from a full run at one α
  EXPECT_TRUE(g.agents.at("gairl").from_alpha.empty());
  EXPECT_TRUE(group(gs, "CS", 1.0).agents.at("dqnd").from_alpha.empty());
  const GroupAggregate& mc = group(gs, "MC", 2.0);
  EXPECT_EQ(mc.agents.size(), 1u);
  // The HTML table marks the borrowed agents and says where they come from.
  write_report(gs, dir_ / "out");
  const std::string html = read_file(dir_ / "out" / "index.html");
  EXPECT_NE(html.find("DQND †"), std::string::npos);
  EXPECT_NE(html.find("trained GAIRL only"), std::string::npos);
}

// Fig. 1 leaves out an α that has fewer seeds than the task's other α values (its agents'
// means would differ by the seeds drawn, not by α) and says so under the figure.
TEST_F(ReportTest, AlphaFigureLeavesOutAnAlphaWithFewerSeeds) {
  fake_run(dir_ / "runs" / "CS__a2__s0", "suboptimal", 2.0, 0, 480, 0, 100, {{1000, 5}});
  const std::vector<GroupAggregate> gs = aggregate(load_results({dir_ / "runs"}));
  write_report(gs, dir_ / "report");
  const std::string alpha = read_file(dir_ / "report" / "alpha-sweep.svg");
  size_t lines = 0;
  for (size_t at = alpha.find("class=\"alpha-line\""); at != std::string::npos;
       at = alpha.find("class=\"alpha-line\"", at + 1))
    ++lines;
  EXPECT_EQ(lines, 5u);                             // still the CS panel, α 0.5 and 1
  EXPECT_EQ(alpha.find(">2<"), std::string::npos);  // no α = 2 tick
  EXPECT_NE(alpha.find("CS α = 2 (1 of 3 seeds)"), std::string::npos);
  const std::string html = read_file(dir_ / "report" / "index.html");
  EXPECT_NE(html.find("CS α = 2 (1 of 3 seeds)"), std::string::npos);
}

// Fig. 1's y range follows the means, not the intervals: a wide interval is cut at the frame, and
// a mean below −1 is marked on the bottom frame with its value.
TEST_F(ReportTest, AlphaFigureKeepsItsRangeForTheMeans) {
  const double gairl[] = {-2000, -1000, 0};  // normalized −4, −2, 0: mean −2, CI ±4.97
  for (int s = 0; s < 3; ++s)
    fake_run(dir_ / "runs" / ("CS__a05__s" + std::to_string(s)), "suboptimal", 0.5, s, gairl[s], 0,
             100, {{1000, 1}});
  const std::vector<GroupAggregate> gs = aggregate(load_results({dir_ / "runs"}));
  EXPECT_NEAR(group(gs, "CS", 0.5).agents.at("gairl").normalized.mean, -2, 1e-12);
  write_report(gs, dir_ / "report");
  const std::string alpha = read_file(dir_ / "report" / "alpha-sweep.svg");
  EXPECT_NE(alpha.find("class=\"off-scale\""), std::string::npos);
  EXPECT_NE(alpha.find(">-2.00<"), std::string::npos);
  // The axis goes down to −1 (its tick), not to the mean or the interval.
  EXPECT_NE(alpha.find(">-1<"), std::string::npos);
  EXPECT_EQ(alpha.find(">-2<"), std::string::npos);
  EXPECT_EQ(alpha.find(">-6<"), std::string::npos);
  // Every error bar is clipped to its panel.
  const std::regex bar("<path class=\"errorbar\"[^>]*>");
  size_t bars = 0;
  for (auto it = std::sregex_iterator(alpha.begin(), alpha.end(), bar);
       it != std::sregex_iterator(); ++it, ++bars)
    EXPECT_NE(it->str().find("clip-path="), std::string::npos) << it->str();
  EXPECT_EQ(bars, 10u);  // five agents at two α values
}

TEST_F(ReportTest, WritesFiguresHtmlAndJson) {
  const std::vector<GroupAggregate> gs = aggregate(load_results({dir_ / "runs"}));
  // An earlier report's figure of a group that is gone is removed; other files stay.
  write_file(dir_ / "report" / "curves-HP-alpha0.5.svg", "<svg/>");
  write_file(dir_ / "report" / "notes.svg", "<svg/>");
  const ReportFiles f = write_report(gs, dir_ / "report");
  EXPECT_FALSE(fs::exists(dir_ / "report" / "curves-HP-alpha0.5.svg"));
  EXPECT_TRUE(fs::exists(dir_ / "report" / "notes.svg"));
  for (const char* name : {"alpha-sweep.svg", "curves-CS-alpha1.svg", "curves-CO-alpha1.svg",
                           "variance.svg", "index.html", "report.json"})
    EXPECT_TRUE(fs::exists(dir_ / "report" / name)) << name;
  EXPECT_FALSE(fs::exists(dir_ / "report" / "curves-CS-alpha0.5.svg"));  // not the paper's α
  auto count = [](const std::string& text, const std::string& what) {
    size_t n = 0;
    for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
  };
  const std::string curves = read_file(dir_ / "report" / "curves-CS-alpha1.svg");
  EXPECT_EQ(count(curves, "class=\"curve\""), 2u);  // GAIRL and GAIL have curves; BC never
  EXPECT_EQ(count(curves, "class=\"band\""), 3u);   // their CIs and the demonstrations'
  EXPECT_EQ(count(curves, "class=\"ref-optimal\""), 1u);
  EXPECT_NE(curves.find("environment steps"), std::string::npos);
  EXPECT_NE(curves.find("95 % CI"), std::string::npos);
  const std::string alpha = read_file(dir_ / "report" / "alpha-sweep.svg");
  EXPECT_EQ(count(alpha, "class=\"alpha-line\""), 5u);  // five agents in the CS panel
  const std::string var = read_file(dir_ / "report" / "variance.svg");
  EXPECT_EQ(count(var, "class=\"bar\""), 2u * 6u);  // demo, 4 agents, optimal (CartPole: 0)
  const std::string html = read_file(dir_ / "report" / "index.html");
  EXPECT_NE(html.find("450.0 ± 124.2"), std::string::npos);  // t·50/√3 = 124.20
  EXPECT_NE(html.find("0.900 ± 0.248"), std::string::npos);
  EXPECT_NE(html.find("<img src=\"curves-CS-alpha1.svg\""), std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(read_file(dir_ / "report" / "report.json"));
  bool seen = false;
  for (const auto& g : j["groups"])
    if (g["label"] == "CS" && g["alpha"] == 1.0) {
      EXPECT_NEAR(g["agents"]["gairl"]["return"]["ci95"].get<double>(), kT2 * 50 / std::sqrt(3.0),
                  1e-6);
      seen = true;
    }
  EXPECT_TRUE(seen);
}

TEST_F(ReportTest, SweepReferencesOverrideTheBuiltIn) {
  write_file(dir_ / "runs" / "sweep-x.json",
             R"({"tasks": [{"label": "CS", "env": "CartPole-v1", "optimal": 250, "low": 50,
                 "optimal_source": "measured"}]})");
  const std::vector<GroupAggregate> gs = aggregate(load_results({dir_ / "runs"}));
  const GroupAggregate& g = group(gs, "CS", 1.0);
  EXPECT_EQ(g.reference.source, "measured");
  EXPECT_NEAR(g.agents.at("gairl").normalized.mean, (450.0 - 50) / 200, 1e-12);
  EXPECT_NEAR(group(gs, "CO", 1.0).reference.optimal, 500, 0);  // other labels keep theirs
}

// One label is one experiment: runs of other settings (a reduced budget beside the full one) or
// the same run twice are refused, naming both folders; a setting added after a run was made
// counts as its default.
TEST_F(ReportTest, RefusesToAverageRunsOfOtherSettingsOrTheSameRunTwice) {
  auto message = [&](const std::vector<fs::path>& dirs) -> std::string {
    try {
      load_results(dirs);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "(accepted)";
  };
  // Explicitly at the default: the same experiment as the fixture's runs, which leave it out.
  const fs::path same = dir_ / "more" / "CS__a1__s3";
  fake_run(same, "suboptimal", 1.0, 3, 450, 0, 100, {{1000, 1}});
  nlohmann::json s = nlohmann::json::parse(read_file(same / "summary.json"));
  s["config"]["gail"]["total_steps"] = GairlRunConfig{}.gail.total_steps;
  write_file(same / "summary.json", s.dump());
  EXPECT_EQ(message({dir_ / "runs", dir_ / "more"}), "(accepted)");
  // Another budget.
  s["config"]["gail"]["total_steps"] = 1234;
  write_file(same / "summary.json", s.dump());
  std::string e = message({dir_ / "runs", dir_ / "more"});
  EXPECT_NE(e.find("'gail.total_steps': "), std::string::npos) << e;
  EXPECT_NE(e.find(" and 1234)"), std::string::npos) << e;
  EXPECT_NE(e.find(same.string()), std::string::npos) << e;
  EXPECT_NE(e.find("are both CS"), std::string::npos) << e;
  // The same label, α and seed twice.
  fs::remove_all(dir_ / "more");
  fake_run(dir_ / "copy" / "CS__a1__s0", "suboptimal", 1.0, 0, 400, 10, 100, {{1000, 1}});
  e = message({dir_ / "runs", dir_ / "copy"});
  EXPECT_NE(e.find("are both CS α = 1 seed 0"), std::string::npos) << e;
  EXPECT_NE(e.find((dir_ / "copy" / "CS__a1__s0").string()), std::string::npos) << e;
}

// A sweep task with two demonstration qualities is reported as two labels, not averaged and not
// refused.
TEST_F(ReportTest, ATaskWithTwoQualitiesIsReportedPerQuality) {
  const fs::path d = dir_ / "two";
  for (const char* q : {"optimal", "suboptimal"})
    for (int s = 0; s < 2; ++s) {
      const fs::path run = d / fmt::format("HP__{}__s{}", q, s);
      fake_run(run, q, 1.0, s, std::string(q) == "optimal" ? 500 : 300, 0, 100, {{1000, 1}});
      write_file(run / "run.json", nlohmann::json{{"label", "HP"}, {"quality", q}}.dump());
    }
  fake_run(d / "HC", "optimal", 1.0, 0, 400, 0, 100, {{1000, 1}});
  write_file(d / "HC" / "run.json", nlohmann::json{{"label", "HC"}}.dump());
  const std::vector<GroupAggregate> gs = aggregate(load_results({d}));
  ASSERT_EQ(gs.size(), 3u);
  EXPECT_EQ(group(gs, "HP-optimal", 1.0).agents.at("gairl").ret.mean, 500);
  EXPECT_EQ(group(gs, "HP-suboptimal", 1.0).agents.at("gairl").ret.mean, 300);
  EXPECT_EQ(group(gs, "HP-suboptimal", 1.0).seeds, (std::vector<int>{0, 1}));
  // In the paper's order, a derived label with its task's: HP before HC.
  EXPECT_EQ(gs[0].label, "HP-optimal");
  EXPECT_EQ(gs[2].label, "HC");
}

TEST_F(ReportTest, BadInput) {
  EXPECT_THROW(load_results({dir_ / "missing"}), IoError);
  fs::create_directories(dir_ / "empty");
  EXPECT_THROW(load_results({dir_ / "empty"}), ConfigError);
  EXPECT_THROW(builtin_reference("Pong-v5"), ConfigError);
  EXPECT_EQ(paper_label("Hopper-v4", "suboptimal"), "HP");
  EXPECT_EQ(builtin_reference("MountainCar-v0").low, -200);
  // A report folder that cannot be made: IoError naming it (was std::filesystem_error, which
  // the command line called an internal error).
  write_file(dir_ / "a-file", "x");
  try {
    write_report({}, dir_ / "a-file" / "report");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(
                  (dir_ / "a-file" / "report").string() + ": cannot create the report folder (", 0),
              0u)
        << e.what();
  }
}

}  // namespace
}  // namespace gairl
