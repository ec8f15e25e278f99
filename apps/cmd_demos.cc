// gairl demos info: reads and validates a Minari-layout demonstration dataset and prints one
// screen about it (or one JSON line with --json). gairl demos digest: (re)writes the SHA-256 of
// the files of policy folders and datasets into their metadata (scripts/write-digests.sh).
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/command.h"
#include "gairl/core/error.h"
#include "gairl/envs/registry.h"
#include "gairl/imitation/dataset.h"
#include "gairl/rl/policy.h"

namespace gairl::app {
namespace {

struct InfoArgs {
  std::string dataset;
  bool json = false;
};

void run_info(const InfoArgs& a) {
  DatasetInfo meta = read_dataset_info(a.dataset);
  // Validate against our own environment when we have it, so "info" also says the dataset can be
  // used for training here; a dataset of a task we lack is still shown.
  std::unique_ptr<Env> env;
  try {
    env = make_env(meta.env_id);
  } catch (const ConfigError&) {
  }
  Dataset d = env ? read_dataset(a.dataset, *env) : read_dataset(a.dataset);
  if (a.json) {
    ReturnStats r = episode_returns(d);
    nlohmann::json j = {
        {"dataset", a.dataset},
        {"dataset_id", d.info.dataset_id},
        {"env", d.info.env_id},
        {"episodes", d.episodes.size()},
        {"steps", d.total_steps()},
        {"return", {{"mean", r.mean}, {"std", r.std}, {"min", r.min}, {"max", r.max}}},
        {"validated_against", env ? "environment" : "metadata"},
        {"gairl", d.info.gairl}};
    std::printf("%s\n", j.dump().c_str());
    return;
  }
  std::fputs(describe(d, a.dataset).c_str(), stdout);
  if (!env)
    std::printf("(%s is not one of gairl's environments: checked against metadata.json only)\n",
                d.info.env_id.c_str());
}

const CommandRegistrar kDemosInfo(42, [](CLI::App& root) {
  CLI::App& demos = command_group(root, "demos", "Demonstration datasets: record, inspect");
  auto args = std::make_shared<InfoArgs>();
  CLI::App* info = demos.add_subcommand(
      "info", "Validate a demonstration dataset (Minari layout) and summarise it");
  info->add_option("DATASET", args->dataset, "dataset folder (holding data/main_data.hdf5)")
      ->required();
  info->add_flag("--json", args->json, "print one JSON line instead of the summary");
  info->callback([args] { run_info(*args); });
});

// A policy folder (policy.json) or a dataset folder (data/metadata.json): its digests rewritten.
void run_digest(const std::vector<std::string>& folders) {
  for (const std::string& f : folders) {
    const std::filesystem::path dir(f);
    if (std::filesystem::exists(dir / "policy.json")) {
      write_policy_digests(dir);
      std::printf("%s/policy.json: sha256 written\n", f.c_str());
    } else if (std::filesystem::exists(dir / "data" / "metadata.json")) {
      write_dataset_digest(dir);
      std::printf("%s/data/metadata.json: sha256 written\n", f.c_str());
    } else {
      throw ConfigError(f +
                        ": neither a policy folder (policy.json) nor a dataset folder "
                        "(data/metadata.json)");
    }
  }
}

const CommandRegistrar kDemosDigest(43, [](CLI::App& root) {
  CLI::App& demos = command_group(root, "demos", "Demonstration datasets: record, inspect");
  auto folders = std::make_shared<std::vector<std::string>>();
  CLI::App* digest = demos.add_subcommand(
      "digest",
      "(Re)write the SHA-256 of each file of policy folders and datasets into their metadata "
      "(policy.json's sha256, metadata.json's gairl.sha256), which loading checks");
  digest->add_option("FOLDER", *folders, "policy or dataset folders")->required();
  digest->callback([folders] { run_digest(*folders); });
});

}  // namespace
}  // namespace gairl::app
