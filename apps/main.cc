// gairl: the command line. Parses arguments, runs the chosen subcommand and turns errors into
// one readable line and a non-zero exit status.
#include <fmt/format.h>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "apps/command.h"
#include "gairl/core/error.h"

namespace gairl::app {
namespace {
std::multimap<int, AddCommand>& registry() {
  static std::multimap<int, AddCommand> r;
  return r;
}
}  // namespace

CommandRegistrar::CommandRegistrar(int order, AddCommand add) {
  registry().emplace(order, std::move(add));
}

void add_registered_commands(CLI::App& root) {
  for (auto& [order, add] : registry()) add(root);
}

CLI::App& command_group(CLI::App& root, const std::string& name, const std::string& description) {
  for (CLI::App* sub : root.get_subcommands([](CLI::App*) { return true; }))
    if (sub->get_name() == name) return *sub;
  CLI::App* g = root.add_subcommand(name, description);
  g->require_subcommand(1);
  return *g;
}

}  // namespace gairl::app

namespace {

// CLI11 takes an unknown word where a subcommand is due for an extra argument, and with --help
// anywhere prints the help and exits 0: `gairl nosuch --help` looked like success. So the words
// that choose subcommands are checked first: the root and every command group (a command that
// has subcommands) take only flags before their subcommand.
void check_subcommand_words(const CLI::App& root, int argc, char** argv) {
  const CLI::App* at = &root;
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word.empty() || word[0] == '-') continue;
    const std::vector<const CLI::App*> subs =
        at->get_subcommands([](const CLI::App*) { return true; });
    if (subs.empty()) return;  // a command: the rest are its own arguments
    std::string known;
    for (const CLI::App* s : subs) {
      if (s->get_name() == word) {
        at = s;
        break;
      }
      known += (known.empty() ? "" : ", ") + s->get_name();
    }
    // A command with subcommands and positionals of its own (`gairl study STUDY.toml` beside
    // `gairl study export DIR`): another word is its positional.
    if (at->get_name() != word && at != &root &&
        !at->get_options([](const CLI::Option* o) { return o->get_positional(); }).empty())
      return;
    if (at->get_name() != word)
      throw gairl::ConfigError(
          fmt::format("unknown command '{}{}' (known: {}; see {}--help)",
                      at == &root ? "" : at->get_name() + " ", word, known,
                      at == &root ? "gairl " : "gairl " + at->get_name() + " "));
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "gairl: GAN-Based Interactive Reinforcement Learning — learn from demonstrations and "
      "human evaluative feedback"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "gairl 0.1.0");
  gairl::app::add_registered_commands(app);
  try {
    check_subcommand_words(app, argc, argv);
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every usage error (a value out of range, a missing or unknown
    // option, …) exits 2 like gairl's own errors, not with CLI11's per-kind codes (105, 109, …).
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const gairl::Error& e) {
    std::fprintf(stderr, "gairl: error: %s\n", e.what());
    return 2;
  } catch (const std::filesystem::filesystem_error& e) {
    // A folder or file the user named cannot be made or read (permissions, a full disk …): the
    // message names the path(s).
    std::fprintf(stderr, "gairl: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gairl: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}
