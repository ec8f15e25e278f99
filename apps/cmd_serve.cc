// gairl serve: train an agent live from the browser (server/serve.h; the page is in web/).
#include <memory>
#include <string>
#include <vector>

#include "apps/command.h"
#include "gairl/server/serve.h"

namespace gairl::app {
namespace {

const CommandRegistrar kServe(25, [](CLI::App& root) {
  auto o = std::make_shared<ServeOptions>();
  CLI::App* cmd = root.add_subcommand(
      "serve",
      "train GAIRL live from the browser: prints an address to open; the page shows the agent "
      "acting and takes your feedback keys (↑/W good, ↓/S bad, G goal, F fail, space pause)");
  cmd->add_option("config", o->config,
                  "TOML settings of the run (default: built-in CartPole-v1; see "
                  "configs/gairl/cartpole.toml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", o->overrides, "override a setting, e.g. --set gail.total_steps=2000");
  cmd->add_option("--bind", o->bind,
                  "listen address (default 127.0.0.1; anything else is reachable from other "
                  "machines and is warned about)");
  cmd->add_option("--port", o->port, "TCP port (default 8765; 0 = any free port)");
  cmd->add_option("--fps", o->fps,
                  "frames per second of the shown steps (default 15, HIPPO Gym's; the page's "
                  "slider goes 1–60; up to 1000 for tests)");
  cmd->add_option("--pace", o->pace,
                  "session (default): the learner trains at compute speed, its budget spread "
                  "over --minutes, and the page shows its current policy acting in a copy of the "
                  "task; display: the page shows the learner's own steps and training goes at "
                  "the frame rate (lockstep, HIPPO Gym's way; what --resume continues)");
  cmd->add_option("--minutes", o->minutes,
                  "--pace session: the session's length in minutes (default 10; 0.01–600); "
                  "longer only where compute cannot keep up");
  cmd->add_option("--part1-share", o->part1_share,
                  "--pace session: Part 1's share of the session (default 0.4, 4 of 10 minutes: "
                  "room for ~480 presses at 2/s on the imitating policy before Part 2's new "
                  "agent; 0.05–0.95)");
  cmd->add_flag("--wait-start", o->wait_start,
                "do not start training until the page's Start (where the person may choose "
                "the session's minutes); default: training starts at once");
  cmd->add_option("--out", o->out,
                  "serve folder; runs go to OUT/run-0, OUT/run-1 after a reset (default "
                  "runs/{env}__serve__{seed}__{time})");
  cmd->add_option("--resume", o->resume,
                  "continue the killed session in this serve folder (an earlier --out): its "
                  "last run is computed again with the feedback it was given, then goes on "
                  "live; both feedback logs are appended to; give the same config and --set");
  cmd->add_option("--replay", o->replay,
                  "show a saved policy acting, without training: a policy folder or a run "
                  "folder holding one");
  cmd->add_option("--watch", o->watch,
                  "show a task with random actions, without training (e.g. LunarLander-v2)");
  cmd->add_flag("--simulated", o->simulated,
                "also take the simulated trainer's feedback (demos; CartPole-v1)");
  cmd->add_option("--credit", o->credit,
                  "credit assignment of key presses: deep_tamer (default; spread over the "
                  "steps 0.2–4 s before the press) or shown (the step on screen)");
  cmd->add_option("--max-watchers", o->max_watchers, "event streams at once (default 32)");
  cmd->add_option("--episodes", o->episodes,
                  "--replay/--watch: stop after this many episodes (default: never)");
  cmd->add_option("--seed", o->seed, "--replay/--watch: seed of the first episode");
  cmd->add_flag("--exit-when-done", o->exit_when_done,
                "stop serving when the run ends (default: the page stays up until Ctrl-C)");
  cmd->callback([o] { serve(*o); });
});

}  // namespace
}  // namespace gairl::app
