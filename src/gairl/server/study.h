// `gairl study STUDY.toml`: the study file loaded and checked, its store under --out opened
// (continuing every participant of an earlier run on the same --out), and the study's HTTP
// server (study_api.h) until SIGINT/SIGTERM. docs/study.md.
#pragma once

#include <functional>
#include <string>

namespace gairl {

struct StudyOptions {
  std::string study;               // STUDY.toml
  std::string bind = "127.0.0.1";  // listen address; another than loopback only when asked
  int port = 8766;                 // 0 = any free port
  std::string out;                 // the study's folder; default runs/study__{name}
  bool handle_signals = true;      // wait for SIGINT/SIGTERM (false: return once ready; tests)
  // Called once the server listens with the participants' link and the dashboard's address
  // (admin token included); default: printed.
  std::function<void(const std::string& link, const std::string& dashboard, int port)> on_ready;
};

// Throws gairl::Error for a bad study file, a store of another study, or an address in use.
void run_study(const StudyOptions& options);

}  // namespace gairl
