// The Python module _gairl: `gairl sweep` and `gairl report` as calls (gairl.sweep, gairl.report
// in python/gairl/experiment.py), through the library functions apps/cmd_sweep.cc and
// cmd_report.cc call. The sweep runs with the GIL released; its worker processes are
// `python3 -m gairl._sweep_worker run …` (the arguments a `gairl run` worker gets), so no gairl
// executable is needed. Progress lines and counts go to Python callbacks; Ctrl-C or an exception
// of a callback stops the sweep (its running runs get SIGTERM and stay resumable) and is raised
// with `sweep_dir` set: the same call again skips the finished runs and continues the others.
#include <filesystem>
#include <string>
#include <vector>

#include "gairl/core/error.h"
#include "gairl/core/json_file.h"
#include "gairl/experiment/report.h"
#include "gairl/experiment/sweep_config.h"
#include "gairl/experiment/sweep_runner.h"
#include "gairl/pipeline/agent_jobs.h"
#include "python/bindings.h"

namespace gairl::py_bind {
namespace {

namespace fs = std::filesystem;

const char* sweep_outcome_name(RunOutcome o) {
  switch (o) {
    case RunOutcome::kSkipped: return "skipped";
    case RunOutcome::kDone: return "done";
    case RunOutcome::kConflict: return "conflict";
    case RunOutcome::kNotStarted: return "not started";
    case RunOutcome::kFailed: break;
  }
  return "failed";
}

py::dict sweep_call(py::dict request, py::object progress, py::object log) {
  const auto config = request["config"].cast<std::string>();
  SweepGrid grid = expand_sweep(load_sweep_config(config), request["profile"].cast<std::string>());
  const auto tasks = request["tasks"].cast<std::vector<std::string>>();
  if (!tasks.empty()) select_tasks(grid, tasks);
  const auto out = request["out"].cast<std::string>();
  if (!out.empty()) {
    grid.out = out;
    for (RunSpec& r : grid.runs) r.dir = grid.out / r.name;
  }
  SweepRunOptions opt;
  opt.program = request["program"].cast<std::vector<std::string>>();
  opt.plan = plan_sweep_cores(available_cores(), request["cores"].cast<int>(),
                              request["jobs"].cast<int>(), request["threads_per_run"].cast<int>(),
                              request["oversubscribe"].cast<bool>());
  PyCallbackGuard guard;
  opt.log = [&](const std::string& line) { guard.call([&] { log(line); }); };
  opt.progress = [&](int ended, int total) {
    guard.call([&] {
      if (!progress.is_none()) progress(ended, total);
    });
  };
  // Every poll (0.1 s): a Ctrl-C since the last one stops the sweep.
  opt.stop_requested = [&] {
    guard.call([] {});
    return guard.failed();
  };
  SweepRunResult r;
  {
    py::gil_scoped_release nogil;
    r = run_sweep(grid, opt);
  }
  guard.raise_pending("sweep_dir", grid.out.string());
  py::list runs;
  for (size_t i = 0; i < grid.runs.size(); ++i) {
    const RunReport& rep = r.runs[i];
    py::dict d;
    d["name"] = grid.runs[i].name;
    d["dir"] = grid.runs[i].dir.string();
    d["outcome"] = sweep_outcome_name(rep.outcome);
    d["detail"] = rep.detail;
    d["wall_s"] = rep.wall_s;
    d["resumed"] = rep.resumed;
    runs.append(d);
  }
  py::dict res;
  res["name"] = grid.name;
  res["sweep_dir"] = grid.out.string();
  res["plan"] = describe_core_plan(opt.plan);
  res["done"] = r.done;
  res["skipped"] = r.skipped;
  res["failed"] = r.failed;
  res["runs"] = runs;
  return res;
}

py::dict report_call(const std::vector<std::string>& dir_names, const std::string& out) {
  if (dir_names.empty()) throw ConfigError("gairl.report: give at least one sweep or run folder");
  const std::vector<fs::path> dirs(dir_names.begin(), dir_names.end());
  LoadedResults results;
  ReportFiles files;
  const fs::path out_dir = out.empty() ? dirs.front() / "report" : fs::path(out);
  {
    py::gil_scoped_release nogil;
    results = load_results(dirs);
    files = write_report(aggregate(results), out_dir);
  }
  std::vector<std::string> svg, png;
  for (const fs::path& p : files.svg) svg.push_back(p.string());
  for (const fs::path& p : files.png) png.push_back(p.string());
  py::dict res;
  res["report"] = from_json(read_json_file(files.json));  // report.json: every number shown
  res["report_dir"] = out_dir.string();
  res["html"] = files.html.string();
  res["json"] = files.json.string();
  res["svg"] = svg;
  res["png"] = png;
  res["runs_read"] = results.runs.size();
  res["unfinished"] = results.skipped;
  res["incomplete"] = results.incomplete;
  return res;
}

}  // namespace

void bind_experiment(py::module_& m) {
  m.def("sweep", &sweep_call, py::arg("request"), py::arg("progress"), py::arg("log"));
  m.def("report", &report_call, py::arg("dirs"), py::arg("out"));
}

}  // namespace gairl::py_bind
