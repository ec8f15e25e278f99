// `gairl study report` (study_report.h): the sessions' runs aggregated per condition with
// gairl report's statistics and figures, presses per minute and the questionnaires' summaries.
#include "gairl/server/study_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <set>

#include "gairl/core/error.h"
#include "gairl/core/json_file.h"
#include "gairl/core/settings.h"
#include "gairl/experiment/report.h"
#include "gairl/experiment/svg.h"
#include "gairl/feedback/feedback_log.h"
#include "gairl/server/shown_log.h"
#include "gairl/server/study_output.h"

namespace gairl {

namespace fs = std::filesystem;

namespace {

// One finished session of one participant.
struct StudyReportRun {
  std::string condition, step, env;
  int arrival = 0;
  double alpha = 0, final_return = 0, demos = 0, env_steps = 0, wall_s = 0, events = 0;
  CurveXY curve;
  int64_t presses = 0;
  double minutes = 0;                // shown: first to last display frame, over its runs
  nlohmann::json h_agree = nullptr;  // the session's record of it, when it has one
};

// The session's presses and how long it showed, over all its runs.
void study_report_presses(const StudySessionFound& s, StudyReportRun& r) {
  for (const fs::path& run : s.runs) {
    if (!fs::exists(run / "feedback-web.jsonl")) continue;
    std::set<int64_t> presses;
    for (const FeedbackEvent& e : load_feedback_log(run / "feedback-web.jsonl").events)
      presses.insert(e.press);
    r.presses += static_cast<int64_t>(presses.size());
    if (!fs::exists(run / kShownLogFile)) continue;
    const LoadedShownLog shown = load_shown_log(run / kShownLogFile);
    if (shown.episodes.empty()) continue;
    r.minutes +=
        (shown.episodes.back().steps.back().t - shown.episodes.front().steps.front().t) / 60;
  }
}

std::optional<StudyReportRun> study_report_run(const StudySessionFound& s) {
  fs::path run;
  for (const fs::path& p : s.runs)
    if (fs::exists(p / "summary.json")) run = p;
  if (run.empty()) return std::nullopt;
  const nlohmann::json sum = read_json_file(run / "summary.json");
  StudyReportRun r;
  r.condition = s.participant.condition;
  r.step = s.step_id;
  r.arrival = s.participant.arrival;
  try {
    const nlohmann::json& g = sum.at("agents").at("gairl");
    r.env = sum.at("env").get<std::string>();
    r.alpha = sum.at("alpha").get<double>();
    r.final_return = g.at("eval").at("mean").get<double>();
    r.demos = sum.at("demonstrations").at("mean").get<double>();
    r.env_steps = g.value("env_steps", 0.0);
    r.wall_s = g.value("wall_s", 0.0);
    r.events = sum.at("feedback").value("events", 0.0);
    if (sum.contains("h_agree")) r.h_agree = sum.at("h_agree");
    // The live session's end records it in the step's detail (share of the person's recent
    // presses whose sign H agreed with; null when there were too few).
    const auto d = s.participant.details.find(s.step_id);
    if (r.h_agree.is_null() && d != s.participant.details.end() && d->second.is_object())
      r.h_agree = d->second.value("/h_agree/share"_json_pointer, nlohmann::json());
  } catch (const nlohmann::json::exception& e) {
    throw IoError(fmt::format("{}: not a GAIRL run's summary ({})", (run / "summary.json").string(),
                              e.what()));
  }
  if (fs::exists(run / "curves" / "gairl.csv")) r.curve = read_curve(run / "curves" / "gairl.csv");
  study_report_presses(s, r);
  return r;
}

nlohmann::json study_ci_json(const MeanCi& m) {
  return {{"n", m.n},
          {"mean", detail::number_json(m.mean)},
          {"std", detail::number_json(m.std)},
          {"ci95", detail::number_json(m.half)}};
}

// gairl report's group of one session step under one condition: participants as its seeds.
GroupAggregate study_group(const std::string& label, const std::vector<StudyReportRun>& runs) {
  GroupAggregate g;
  g.label = label;
  g.env = runs.front().env;
  g.alpha = runs.front().alpha;
  g.reference = builtin_reference(g.env);
  std::vector<double> ret, norm, demos, steps, wall, events;
  std::vector<CurveXY> curves;
  const double span = g.reference.optimal - g.reference.low;
  for (const StudyReportRun& r : runs) {
    g.seeds.push_back(r.arrival);
    ret.push_back(r.final_return);
    norm.push_back((r.final_return - g.reference.low) / span);
    demos.push_back(r.demos);
    steps.push_back(r.env_steps);
    wall.push_back(r.wall_s);
    events.push_back(r.events);
    if (!r.curve.x.empty()) curves.push_back(r.curve);
  }
  g.demos = mean_ci(demos);
  AgentAggregate& a = g.agents["gairl"];
  a.ret = mean_ci(ret);
  a.normalized = mean_ci(norm);
  a.env_steps = mean_ci(steps);
  a.wall_s = mean_ci(wall);
  a.feedback = mean_ci(events);
  if (!curves.empty()) a.curve = align_curves(curves);
  return g;
}

// Per questionnaire item: Likert mean and CI per condition and overall; choice counts; text: how
// many answered (the texts themselves stay in the store).
nlohmann::json study_questionnaires(const StudyStore& store) {
  nlohmann::json out = nlohmann::json::object();
  const std::vector<StudyParticipant> ps = store.participants();
  for (const StudyStep& st : store.study().steps) {
    if (st.type != "questionnaire") continue;
    nlohmann::json items = nlohmann::json::object();
    for (const StudyItem& it : st.items) {
      std::map<std::string, std::vector<double>> likert;
      std::map<std::string, std::map<std::string, int>> counts;
      for (const StudyParticipant& p : ps) {
        auto a = p.answers.find(st.id);
        if (a == p.answers.end() || !a->second.contains(it.id)) continue;
        const nlohmann::json& v = a->second.at(it.id);
        for (const std::string& c : {p.condition, std::string("all")}) {
          if (it.kind == "likert")
            likert[c].push_back(v.get<double>());
          else if (it.kind == "choice")
            ++counts[c][v.get<std::string>()];
          else
            ++counts[c]["answered"];
        }
      }
      nlohmann::json item = {{"kind", it.kind}, {"label", it.label}};
      if (it.kind == "likert") {
        item["points"] = it.points;
        for (const auto& [c, v] : likert) item["by_condition"][c] = study_ci_json(mean_ci(v));
      } else {
        for (const auto& [c, m] : counts) item["by_condition"][c] = m;
      }
      items[it.id] = item;
    }
    out[st.id] = items;
  }
  return out;
}

std::string study_report_html(const nlohmann::json& rep, const ReportFiles& figures) {
  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>gairl study "
      "report</title>\n<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;"
      "padding:0 1em}table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid #bbb;"
      "padding:3px 8px;text-align:right}td:first-child,th:first-child{text-align:left}"
      "img{max-width:100%}</style></head><body>\n";
  h += fmt::format(
      "<h1>Study {}: report</h1>\n<p>Mean ± Student-t 95 % CI half-width over "
      "participants. Learning curves, the full tables and report.json: "
      "<a href=\"figures/index.html\">figures/</a> (participants are the "
      "\"seeds\" there).</p>\n<h2>Sessions</h2>\n<table><tr><th>session</th>"
      "<th>condition</th><th>task</th><th>participants</th><th>final return</th>"
      "<th>presses per minute</th><th>H agrees with the presses</th></tr>\n",
      xml_escape(rep.at("study").get<std::string>()));
  auto ci = [](const nlohmann::json& m) {
    if (m.at("n").get<int>() == 0 || !m.at("mean").is_number()) return std::string("–");
    return m.at("n").get<int>() < 2 ? fmt::format("{:.2f}", m.at("mean").get<double>())
                                    : fmt::format("{:.2f} ± {:.2f}", m.at("mean").get<double>(),
                                                  m.at("ci95").get<double>());
  };
  for (const nlohmann::json& g : rep.at("sessions"))
    h += fmt::format(
        "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
        "<td>{}</td></tr>\n",
        xml_escape(g.at("step").get<std::string>()),
        xml_escape(g.at("condition").get<std::string>()),
        xml_escape(g.at("env").get<std::string>()), g.at("participants").size(),
        ci(g.at("final_return")), ci(g.at("presses_per_minute")), ci(g.at("h_agree")));
  h += "</table>\n";
  for (const fs::path& svg : figures.svg)
    if (svg.filename().string().rfind("curves-", 0) == 0)
      h += fmt::format("<figure><img src=\"figures/{0}\" alt=\"{0}\"></figure>\n",
                       xml_escape(svg.filename().string()));
  h += "<h2>Questionnaires</h2>\n";
  for (const auto& [step, items] : rep.at("questionnaires").items()) {
    h += fmt::format(
        "<h3>{}</h3>\n<table><tr><th>item</th><th>condition</th><th>summary</th>"
        "</tr>\n",
        xml_escape(step));
    for (const auto& [id, it] : items.items()) {
      const nlohmann::json by = it.value("by_condition", nlohmann::json::object());
      for (const auto& [c, v] : by.items())
        h += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td></tr>\n", xml_escape(id),
                         xml_escape(c), it.at("kind") == "likert" ? ci(v) : xml_escape(v.dump()));
    }
    h += "</table>\n";
  }
  return h + "</body></html>\n";
}

}  // namespace

StudyReportFiles write_study_report(const StudyStore& store, const fs::path& study_out,
                                    const fs::path& out) {
  std::map<std::pair<std::string, std::string>, std::vector<StudyReportRun>> by_group;
  for (const StudySessionFound& s : study_sessions_found(store, study_out))
    if (std::optional<StudyReportRun> r = study_report_run(s))
      by_group[{s.step_id, r->condition}].push_back(std::move(*r));
  if (by_group.empty())
    throw IoError(study_out.string() +
                  ": no participant's session has finished (run-N/"
                  "summary.json under sessions/); nothing to report");
  std::vector<GroupAggregate> groups;
  nlohmann::json sessions = nlohmann::json::array();
  for (const auto& [key, runs] : by_group) {
    groups.push_back(study_group(key.first + "-" + key.second, runs));
    std::vector<double> ppm, agree;
    nlohmann::json who = nlohmann::json::array();
    for (const StudyReportRun& r : runs) {
      if (r.minutes > 0) ppm.push_back(static_cast<double>(r.presses) / r.minutes);
      if (r.h_agree.is_number()) agree.push_back(r.h_agree.get<double>());
      who.push_back({{"arrival", r.arrival},
                     {"final_return", r.final_return},
                     {"presses", r.presses},
                     {"minutes_shown", r.minutes},
                     {"h_agree", r.h_agree}});
    }
    const AgentAggregate& a = groups.back().agents.at("gairl");
    sessions.push_back({{"step", key.first},
                        {"condition", key.second},
                        {"env", runs.front().env},
                        {"alpha", runs.front().alpha},
                        {"participants", who},
                        {"final_return", study_ci_json(a.ret)},
                        {"normalized_return", study_ci_json(a.normalized)},
                        {"presses_per_minute", study_ci_json(mean_ci(ppm))},
                        {"h_agree", study_ci_json(mean_ci(agree))},
                        {"curve_points", a.curve.x.size()}});
  }
  StudyReportFiles f;
  f.figures = out / "figures";
  const ReportFiles figures = write_report(groups, f.figures);
  f.report = {{"study", store.study().name},
              {"sessions", sessions},
              {"questionnaires", study_questionnaires(store)}};
  f.json = out / "study-report.json";
  write_file_atomic(f.json, f.report.dump(2) + "\n");
  f.html = out / "index.html";
  write_file_atomic(f.html, study_report_html(f.report, figures));
  return f;
}

}  // namespace gairl
