// `gairl study report DIR [--out]` (docs/study.md): per condition and session step, the
// participants' GAIRL learning curves and final returns with Student-t 95 % CIs (the figures,
// tables and report.json of `gairl report`, participants in place of seeds, under
// OUT/figures/), presses per minute, H's agreement with the person where a session recorded it,
// and each questionnaire item's summary (Likert: mean and CI per condition; choice: counts),
// into OUT/study-report.json and OUT/index.html.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

#include "gairl/server/study_store.h"

namespace gairl {

struct StudyReportFiles {
  std::filesystem::path html, json, figures;  // OUT/index.html, OUT/study-report.json, OUT/figures
  nlohmann::json report;                      // what study-report.json holds
};

// IoError when no participant's session finished (nothing to report) or a run's files are bad.
StudyReportFiles write_study_report(const StudyStore& store, const std::filesystem::path& study_out,
                                    const std::filesystem::path& out);

}  // namespace gairl
