// gairl report: the paper's figures (SVG), an HTML page and report.json from finished runs
// (experiment/report.h).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "apps/command.h"
#include "gairl/core/error.h"
#include "gairl/experiment/report.h"

namespace gairl::app {
namespace {

namespace fs = std::filesystem;

struct ReportArgs {
  std::vector<std::string> dirs;
  std::string out;
};

void report_command(const ReportArgs& a) {
  std::vector<fs::path> dirs(a.dirs.begin(), a.dirs.end());
  const LoadedResults results = load_results(dirs);
  for (const std::string& s : results.skipped)
    std::fprintf(stderr, "report: %s: unfinished (no complete summary.json), left out\n",
                 s.c_str());
  int borrowing = 0;
  for (const RunResult& r : results.runs) borrowing += r.borrowed.empty() ? 0 : 1;
  if (borrowing > 0)
    std::fprintf(stderr,
                 "report: %d GAIRL-only runs show the other agents of the run of the same task, "
                 "quality and seed at another α (those agents do not depend on α)\n",
                 borrowing);
  for (const std::string& s : results.incomplete)
    std::fprintf(stderr,
                 "report: %s: trained GAIRL only (--gairl-only) and no run of the same task, "
                 "quality and seed has the other agents; it shows GAIRL only\n",
                 s.c_str());
  const std::vector<GroupAggregate> groups = aggregate(results);
  const fs::path out = a.out.empty() ? dirs.front() / "report" : fs::path(a.out);
  const ReportFiles files = write_report(groups, out);
  for (const GroupAggregate& g : groups) {
    std::printf("%s %s alpha=%g (%s): demonstrations %.1f", g.label.c_str(), g.env.c_str(), g.alpha,
                seeds_text(g).c_str(), g.demos.mean);
    for (const std::string& ag : agent_order()) {
      auto it = g.agents.find(ag);
      if (it == g.agents.end()) continue;
      std::printf(", %s %s", agent_title(ag).c_str(), ci_text(it->second.ret).c_str());
    }
    std::printf("\n");
  }
  std::printf("report: %zu run%s, %zu figures%s; open %s\n", results.runs.size(),
              results.runs.size() == 1 ? "" : "s", files.svg.size(),
              files.png.empty() ? " (SVG only: rsvg-convert not found)" : " (SVG and PNG)",
              files.html.string().c_str());
}

const CommandRegistrar kReport(23, [](CLI::App& root) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* cmd = root.add_subcommand(
      "report",
      "aggregate finished runs over seeds (mean, 95 % CI) into the paper's figures (SVG), an "
      "HTML page with a table per task, and report.json");
  cmd->add_option("run_dirs", args->dirs, "sweep or run folders (searched for summary.json)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", args->out, "report folder (default: FIRST_DIR/report)");
  cmd->callback([args] { report_command(*args); });
});

}  // namespace
}  // namespace gairl::app
