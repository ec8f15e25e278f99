// gairl study: run a human-feedback study with many participants (server/study.h; docs/study.md).
#include <memory>
#include <string>

#include "apps/command.h"
#include "gairl/server/study.h"

namespace gairl::app {
namespace {

const CommandRegistrar kStudy(26, [](CLI::App& root) {
  auto o = std::make_shared<StudyOptions>();
  CLI::App* cmd = root.add_subcommand(
      "study",
      "run a study: participants arrive at one link, consent, follow the steps of STUDY.toml "
      "under a balanced condition and leave with a completion code; prints the link and the "
      "experimenter's dashboard (docs/study.md)");
  cmd->add_option("study", o->study, "the study file (e.g. configs/study/example.toml)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--bind", o->bind,
                  "listen address (default 127.0.0.1; put another behind a TLS reverse proxy)");
  cmd->add_option("--port", o->port, "TCP port (default 8766; 0 = any free port)");
  cmd->add_option("--out", o->out,
                  "the study's folder (default runs/study__NAME); an existing one is continued: "
                  "every participant goes on where they were");
  cmd->callback([o] { run_study(*o); });
});

}  // namespace
}  // namespace gairl::app
