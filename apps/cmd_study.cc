// gairl study: run a human-feedback study with many participants (server/study.h; docs/study.md),
// and what it produced: `study export` (Minari datasets), `study report` (per-condition figures)
// and `study replay` (a recorded person's presses into a new run).
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/command.h"
#include "gairl/core/error.h"
#include "gairl/server/study.h"
#include "gairl/server/study_output.h"
#include "gairl/server/study_replay.h"
#include "gairl/server/study_report.h"

namespace gairl::app {
namespace {

struct StudyFolderArgs {
  std::string dir, study, out, participant, session;
  std::vector<std::string> set;
};

// A subcommand of `study` that reads a study folder: DIR, --study and --out (`out_help`), run
// by `run`.
CLI::App* add_study_folder_command(CLI::App& study, const char* name, const char* description,
                                   const char* out_help, void (*run)(const StudyFolderArgs&),
                                   std::shared_ptr<StudyFolderArgs> a) {
  CLI::App* cmd = study.add_subcommand(name, description);
  cmd->add_option("dir", a->dir, "the study's folder (gairl study --out)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--study", a->study,
                  "the study file the folder was run with (default DIR/study.toml)");
  cmd->add_option("--out", a->out, out_help);
  cmd->callback([a, run] { run(*a); });
  return cmd;
}

void run_study_export(const StudyFolderArgs& a) {
  const StudyConfig study = load_study_of(a.dir, a.study);
  const StudyStore store(study, a.dir);
  const StudyExportResult r = export_study(store, a.dir, a.out);
  std::printf("gairl study export: %zu datasets (%lld episodes, %lld steps, %lld presses) in %s\n",
              r.datasets.size(), static_cast<long long>(r.episodes),
              static_cast<long long>(r.steps), static_cast<long long>(r.presses), a.out.c_str());
}

void run_study_report(const StudyFolderArgs& a) {
  const StudyConfig study = load_study_of(a.dir, a.study);
  const StudyStore store(study, a.dir);
  const std::filesystem::path out =
      a.out.empty() ? std::filesystem::path(a.dir) / "report" : std::filesystem::path(a.out);
  const StudyReportFiles f = write_study_report(store, a.dir, out);
  for (const nlohmann::json& g : f.report.at("sessions"))
    std::printf("%s, condition %s (%s): %zu participants, final return %s\n",
                g.at("step").get<std::string>().c_str(),
                g.at("condition").get<std::string>().c_str(),
                g.at("env").get<std::string>().c_str(), g.at("participants").size(),
                g.at("final_return").at("mean").dump().c_str());
  std::printf("gairl study report: %s (figures in %s)\n", f.html.string().c_str(),
              f.figures.string().c_str());
}

void run_study_replay(const StudyFolderArgs& a) {
  const StudyConfig study = load_study_of(a.dir, a.study);
  const StudyStore store(study, a.dir);
  const StudyReplayResult r =
      replay_study_session(store, a.dir, {a.participant, a.session, a.set, a.out, true});
  const nlohmann::json& g = r.run.summary.at("agents").at("gairl");
  std::printf("gairl study replay: %s\n  %s\n  GAIRL return %.1f ± %.1f; run in %s\n",
              r.session_run.string().c_str(), r.coverage.c_str(),
              g.at("eval").at("mean").get<double>(), g.at("eval").at("std").get<double>(),
              r.run.run_dir.string().c_str());
}

const CommandRegistrar kStudy(26, [](CLI::App& root) {
  auto o = std::make_shared<StudyOptions>();
  CLI::App* cmd = root.add_subcommand(
      "study",
      "run a study: participants arrive at one link, consent, follow the steps of STUDY.toml "
      "under a balanced condition and leave with a completion code; prints the link and the "
      "experimenter's dashboard (docs/study.md). `study export|report|replay DIR …`: what it "
      "produced");
  cmd->add_option("study", o->study, "the study file (e.g. configs/study/example.toml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--bind", o->bind,
                  "listen address (default 127.0.0.1; put another behind a TLS reverse proxy)");
  cmd->add_option("--port", o->port, "TCP port (default 8766; 0 = any free port)");
  cmd->add_option("--out", o->out,
                  "the study's folder (default runs/study__NAME); an existing one is continued: "
                  "every participant goes on where they were");
  cmd->callback([o, cmd] {
    if (!cmd->get_subcommands().empty()) return;  // export / report / replay ran
    if (o->study.empty())
      throw ConfigError("gairl study: give STUDY.toml (or one of export, report, replay DIR …)");
    run_study(*o);
  });

  add_study_folder_command(
      *cmd, "export",
      "one Minari-layout dataset per participant's session (what they were shown, their presses "
      "and credit, the session's metadata) under --out, which must not exist",
      "the export's folder (new)", run_study_export, std::make_shared<StudyFolderArgs>())
      ->get_option("--out")
      ->required();
  add_study_folder_command(
      *cmd, "report",
      "per condition and session: learning curves and final returns with 95 % CIs (SVG + HTML), "
      "presses per minute, H's agreement with the person, questionnaire summaries",
      "the report's folder (default DIR/report)", run_study_report,
      std::make_shared<StudyFolderArgs>());
  auto rp = std::make_shared<StudyFolderArgs>();
  CLI::App* r = add_study_folder_command(
      *cmd, "replay",
      "a new GAIRL run fed the recorded person's presses of one session (feedback.source = "
      "replay) under the session's settings, with --set on top (another alpha or learner)",
      "the new run's folder (default runs/{env}__study-replay__…)", run_study_replay, rp);
  r->add_option("participant", rp->participant, "the participant's id (as the dashboard shows)")
      ->required();
  r->add_option("session", rp->session, "the session step's id")->required();
  r->add_option("--set", rp->set, "key=value over the session's settings (repeatable)");
});

}  // namespace
}  // namespace gairl::app
