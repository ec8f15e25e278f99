// The report's figures (SVG, optional PNG), index.html and report.json (report.h).
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <vector>

#include "gairl/core/error.h"
#include "gairl/core/settings.h"
#include "gairl/experiment/report.h"
#include "gairl/experiment/svg.h"

namespace gairl {

namespace fs = std::filesystem;

std::string ci_text(const MeanCi& m, int digits) {
  if (m.n == 0 || std::isnan(m.mean)) return "–";
  if (m.n < 2) return fmt::format("{:.{}f}", m.mean, digits);
  return fmt::format("{:.{}f} ± {:.{}f}", m.mean, digits, m.half, digits);
}

std::string seeds_text(const GroupAggregate& g) {
  return fmt::format("{} seed{}", g.seeds.size(), g.seeds.size() == 1 ? "" : "s");
}

namespace {

std::string quality_text(const GroupAggregate& g) {
  return g.quality.empty() ? "" : g.quality + " demonstrations";
}

// The groups Figs. 2–9 use: per task, the paper's α if it was run, else the smallest α.
std::vector<const GroupAggregate*> main_groups(const std::vector<GroupAggregate>& groups) {
  std::vector<const GroupAggregate*> out;
  for (const GroupAggregate& g : groups) {
    if (!out.empty() && out.back()->label == g.label) {
      if (g.paper_alpha && !out.back()->paper_alpha) out.back() = &g;
      continue;
    }
    out.push_back(&g);
  }
  return out;
}

bool interactive(const std::string& a) { return a != "bc"; }

// Figs. 2–8: learning curves of the four interactive agents with the demonstrations' and the
// optimal return as reference lines.
std::string curves_svg(const GroupAggregate& g) {
  SvgFigure f(820, 470);
  SvgPanel p{90, 50, 690, 320};
  double x_hi = 1, y_lo = std::min(g.reference.low, g.demos_pooled.lo()),
         y_hi = std::max(g.reference.optimal, g.demos_pooled.hi());
  if (std::isnan(y_lo)) y_lo = 0;
  if (std::isnan(y_hi)) y_hi = 1;
  // The y range holds the mean lines and the reference lines; a confidence band reaching
  // further (three seeds make t = 4.3 intervals wide) is cut at the frame rather than squeezing
  // the curves: CartPole's bands went past 800 for returns that stop at 500.
  for (const auto& [a, ag] : g.agents) {
    if (!interactive(a)) continue;
    for (size_t i = 0; i < ag.curve.x.size(); ++i) {
      x_hi = std::max(x_hi, ag.curve.x[i]);
      if (std::isnan(ag.curve.y[i].mean)) continue;
      y_lo = std::min(y_lo, ag.curve.y[i].mean);
      y_hi = std::max(y_hi, ag.curve.y[i].mean);
    }
  }
  // Headroom, so that a curve or the optimal line at the top of the range is not on the frame.
  p.x_lo = 0;
  p.x_hi = x_hi;
  p.y_lo = y_lo;
  p.y_hi = y_hi + 0.04 * (y_hi - y_lo);
  f.axes(p, "environment steps", "mean true return per episode",
         fmt::format("{} ({}): {}, α = {}, {}", g.label, g.env, quality_text(g), g.alpha,
                     seeds_text(g)));
  std::vector<SvgFigure::Entry> legend;
  const std::string dc = series_colour("demonstrations");
  if (g.demos_pooled.n > 0) {
    f.hband(p, g.demos_pooled.lo(), g.demos_pooled.hi(), dc, 0.15);
    f.hline(p, g.demos_pooled.mean, dc, "6 4", "ref-demos");
    legend.push_back({"demonstrations", dc, "6 4"});
  }
  f.hline(p, g.reference.optimal, series_colour("optimal"), "2 3", "ref-optimal");
  legend.push_back({"optimal", series_colour("optimal"), "2 3"});
  for (const std::string& a : agent_order()) {
    auto it = g.agents.find(a);
    if (it == g.agents.end() || !interactive(a) || it->second.curve.x.empty()) continue;
    const AlignedCurve& c = it->second.curve;
    std::vector<double> m, lo, hi;
    for (const MeanCi& y : c.y) {
      m.push_back(y.mean);
      lo.push_back(y.lo());
      hi.push_back(y.hi());
    }
    f.band(p, c.x, lo, hi, series_colour(a));
    f.line(p, c.x, m, series_colour(a), 2, "", "curve");
    legend.push_back({agent_title(a), series_colour(a), ""});
  }
  f.legend(p.left, p.top + p.height + 56, legend, p.width);
  f.text(p.left, p.top + p.height + 82,
         "Lines: mean over seeds; shaded: 95 % CI (Student t). Demonstrations: mean and 95 % CI "
         "of the demonstrated episodes.",
         11);
  f.text(p.left, p.top + p.height + 97, "Optimal: " + g.reference.source, 11);
  return f.str();
}

// Fig. 1: normalized final performance of the five agents against α, a panel per task.
std::string alpha_svg(const std::vector<GroupAggregate>& groups,
                      const std::vector<std::string>& labels, const std::string& note) {
  const int cols = std::min<int>(3, static_cast<int>(labels.size()));
  const int rows = (static_cast<int>(labels.size()) + cols - 1) / cols;
  const int pw = 300, ph = 210;
  // At least 760 px wide, so that with one or two panels the legend stays on one row and the
  // caption is not cut off at the right edge.
  const int width = std::max(cols * (pw + 90) + 20, 760);
  SvgFigure f(width, rows * (ph + 90) + 110);
  std::set<std::string> shown;
  for (size_t k = 0; k < labels.size(); ++k) {
    std::vector<const GroupAggregate*> gs;
    for (const GroupAggregate& g : groups)
      if (g.label == labels[k]) gs.push_back(&g);
    SvgPanel p{90.0 + static_cast<double>(k % cols) * (pw + 90),
               40.0 + static_cast<double>(k / cols) * (ph + 90), double(pw), double(ph)};
    std::vector<std::string> xl;
    // The range holds the means, down to kFloor; error bars reaching further are cut at the frame
    // (three seeds make t = 4.3 intervals: LunarLander's DQNH reached −13), and a mean below the
    // floor is marked on the bottom frame with its value, so one diverged agent does not flatten
    // the others.
    constexpr double kFloor = -1;  // as far below the low reference as the optimum is above it
    p.y_lo = 0;
    p.y_hi = 1.05;
    for (const GroupAggregate* g : gs) {
      xl.push_back(fmt::format("{}", g->alpha));
      for (const auto& [a, ag] : g->agents) {
        if (std::isnan(ag.normalized.mean)) continue;
        p.y_lo = std::min(p.y_lo, std::max(kFloor, ag.normalized.mean));
        p.y_hi = std::max(p.y_hi, ag.normalized.mean);
      }
    }
    f.axes(p, "α", "normalized final return", fmt::format("{} ({})", labels[k], gs[0]->env), xl);
    f.hline(p, 1, series_colour("optimal"), "2 3", "ref-optimal");
    const auto& order = agent_order();
    for (size_t ai = 0; ai < order.size(); ++ai) {
      const std::string& a = order[ai];
      std::vector<double> x, y;
      const double dx = (static_cast<double>(ai) - 3) * 0.04;  // agents side by side
      for (size_t i = 0; i < gs.size(); ++i) {
        auto it = gs[i]->agents.find(a);
        if (it == gs[i]->agents.end()) continue;
        const MeanCi& m = it->second.normalized;
        x.push_back(static_cast<double>(i) + dx);
        y.push_back(std::max(m.mean, p.y_lo));
        f.error_bar(p, x.back(), m.lo(), m.hi(), series_colour(a));
        if (m.mean < p.y_lo)
          f.off_scale_marker(p, x.back(), series_colour(a), fmt::format("{:.2f}", m.mean));
        else
          f.marker(p, x.back(), m.mean, series_colour(a));
      }
      if (x.empty()) continue;
      f.line(p, x, y, series_colour(a), 1.5, "", "alpha-line");
      shown.insert(a);
    }
  }
  std::vector<SvgFigure::Entry> legend;
  for (const std::string& a : agent_order())
    if (shown.count(a)) legend.push_back({agent_title(a), series_colour(a), ""});
  legend.push_back({"optimal = 1", series_colour("optimal"), "2 3"});
  const double y = 40.0 + rows * (ph + 90) - 20;
  f.legend(90, y, legend, width - 110);
  f.text(90, y + 40,
         "Final mean true return per 100 episodes, normalized (R − low)/(optimal − low); "
         "bars: 95 % CI over seeds, cut at the frame; ▼: a mean below −1, with its value.",
         11);
  if (!note.empty()) f.text(90, y + 58, note, 11);
  return f.str();
}

// Fig. 9: variance of the final policies over the test runs, with the demonstrator's.
std::string variance_svg(const std::vector<const GroupAggregate*>& gs) {
  const int cols = std::min<int>(4, static_cast<int>(gs.size()));
  const int rows = (static_cast<int>(gs.size()) + cols - 1) / cols;
  const int pw = 230, ph = 200;
  SvgFigure f(cols * (pw + 95) + 20, rows * (ph + 100) + 80);
  std::set<std::string> shown;
  for (size_t k = 0; k < gs.size(); ++k) {
    const GroupAggregate& g = *gs[k];
    std::vector<std::pair<std::string, MeanCi>> bars;
    bars.push_back({"demonstrations", g.demos_variance});
    for (const std::string& a : agent_order()) {
      auto it = g.agents.find(a);
      if (it != g.agents.end() && interactive(a) && it->second.variance.n > 0)
        bars.push_back({a, it->second.variance});
    }
    if (g.reference.optimal_variance >= 0) {
      MeanCi o;
      o.n = 1;
      o.mean = g.reference.optimal_variance;
      bars.push_back({"optimal", o});
    }
    SvgPanel p{95.0 + static_cast<double>(k % cols) * (pw + 95),
               40.0 + static_cast<double>(k / cols) * (ph + 100), double(pw), double(ph)};
    std::vector<std::string> xl;
    p.y_lo = 0;
    p.y_hi = 1;
    for (const auto& [name, m] : bars) {
      xl.push_back(name == "demonstrations" ? "demo"
                   : name == "optimal"      ? "opt"
                                            : agent_title(name));
      p.y_hi = std::max(p.y_hi, std::isnan(m.hi()) ? 0 : m.hi());
    }
    f.axes(p, "", "variance of return", fmt::format("{} (α = {})", g.label, g.alpha), xl);
    for (size_t i = 0; i < bars.size(); ++i) {
      const auto& [name, m] = bars[i];
      if (std::isnan(m.mean)) continue;
      f.bar(p, static_cast<double>(i), 0.35, m.mean, series_colour(name));
      if (m.n >= 2) f.error_bar(p, static_cast<double>(i), std::max(0.0, m.lo()), m.hi(), "#000");
      shown.insert(name);
    }
  }
  std::vector<SvgFigure::Entry> legend;
  for (const std::string& a : {std::string("demonstrations"), std::string("gairl"),
                               std::string("gail"), std::string("dqnd"), std::string("td3d"),
                               std::string("dqnh"), std::string("td3h"), std::string("optimal")})
    if (shown.count(a))
      legend.push_back({a == "demonstrations" || a == "optimal" ? a : agent_title(a),
                        series_colour(a), "", true});
  const double y = 40.0 + rows * (ph + 100) - 25;
  f.legend(95, y, legend, cols * (pw + 95) - 100);
  f.text(95, y + 22,
         "Variance of the final policy's return over its test runs (demonstrations: over the "
         "demonstrated episodes), mean over seeds; bars: 95 % CI.",
         11);
  return f.str();
}

nlohmann::json ci_json(const MeanCi& m) {
  return {{"n", m.n},
          {"mean", detail::number_json(m.mean)},
          {"std", detail::number_json(m.std)},
          {"ci95", detail::number_json(m.half)}};
}

std::string html_table(const GroupAggregate& g) {
  std::string t = fmt::format(
      "<h3>{} — {}, {}, α = {} ({}: {})</h3>\n<table>\n<tr><th>agent</th><th>final return "
      "(mean ± 95 % CI)</th><th>normalized</th><th>variance over test runs</th><th>env "
      "steps</th><th>wall s</th><th>feedback events</th></tr>\n",
      xml_escape(g.label), xml_escape(g.env), xml_escape(quality_text(g)), g.alpha, seeds_text(g),
      fmt::join(g.seeds, ", "));
  const double span = g.reference.optimal - g.reference.low;
  MeanCi dn = g.demos;
  dn.mean = (dn.mean - g.reference.low) / span;
  dn.half /= std::abs(span);
  t += fmt::format(
      "<tr><td>demonstrations</td><td>{}</td><td>{}</td><td>{}</td><td>–</td><td>–</td>"
      "<td>–</td></tr>\n",
      ci_text(g.demos), ci_text(dn, 3), ci_text(g.demos_variance));
  std::vector<double> borrowed_alphas;
  for (const std::string& a : agent_order()) {
    auto it = g.agents.find(a);
    if (it == g.agents.end()) continue;
    const AgentAggregate& ag = it->second;
    for (double x : ag.from_alpha)
      if (std::find(borrowed_alphas.begin(), borrowed_alphas.end(), x) == borrowed_alphas.end())
        borrowed_alphas.push_back(x);
    t += fmt::format(
        "<tr><td>{}{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.0f}</td><td>{:.1f}</td>"
        "<td>{:.0f}</td></tr>\n",
        agent_title(a), ag.from_alpha.empty() ? "" : " †", ci_text(ag.ret),
        ci_text(ag.normalized, 3), ci_text(ag.variance), ag.env_steps.mean, ag.wall_s.mean,
        ag.feedback.mean);
  }
  std::string borrowed_note;
  if (!borrowed_alphas.empty())
    borrowed_note = fmt::format(
        "<p class=\"note\">† from the runs of the same seeds at α = {}: these agents do not "
        "depend on α, and the runs at α = {} trained GAIRL only.</p>\n",
        fmt::join(borrowed_alphas, ", "), g.alpha);
  t += fmt::format(
      "</table>\n<p class=\"note\">Optimal = {} (normalized 1), low = {} "
      "(normalized 0): {}.</p>\n",
      g.reference.optimal, g.reference.low, xml_escape(g.reference.source));
  return t + borrowed_note;
}

bool have_program(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (!path) return false;
  std::string p = path;
  size_t start = 0;
  while (start <= p.size()) {
    const size_t end = p.find(':', start);
    const std::string dir =
        p.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (!dir.empty() && ::access((fs::path(dir) / name).c_str(), X_OK) == 0) return true;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return false;
}

}  // namespace

// Figures an earlier report left in `out` that this one did not write (a group renamed or gone):
// removed, so that the folder shows one report. Only the report's own names are touched
// (alpha-sweep, variance, curves-*; .svg and .png).
static void remove_stale_figures(const fs::path& out, const ReportFiles& files) {
  std::set<fs::path> written(files.svg.begin(), files.svg.end());
  written.insert(files.png.begin(), files.png.end());
  std::vector<fs::path> stale;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(out, ec)) {
    const std::string ext = e.path().extension().string(), stem = e.path().stem().string();
    const bool ours =
        (ext == ".svg" || ext == ".png") &&
        (stem == "alpha-sweep" || stem == "variance" || stem.rfind("curves-", 0) == 0);
    if (ours && !written.count(e.path())) stale.push_back(e.path());
  }
  for (const fs::path& p : stale) fs::remove(p, ec);
}

namespace {

// Writes `text` to `p` (IoError naming the file when it cannot).
void write_report_file(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
  if (!f) throw IoError(fmt::format("{}: cannot be written", p.string()));
}

// The report's figures as they are written: the SVG files and, for index.html, each file's
// name with its caption, in order.
struct ReportFigureWriter {
  const fs::path& out;
  ReportFiles& files;
  std::vector<std::pair<std::string, std::string>> figures;  // file, caption

  void save(const std::string& name, const std::string& svg, const std::string& caption) {
    const fs::path p = out / name;
    write_report_file(p, svg);
    files.svg.push_back(p);
    figures.push_back({name, caption});
  }
};

// Fig. 1 when some task was run at several α. An α with fewer seeds than the task's
// best-covered α is left out (its agents' means would differ by the seeds, not by α) and named
// under the figure.
void save_alpha_figure(const std::vector<GroupAggregate>& groups, ReportFigureWriter& w) {
  std::map<std::string, size_t> most_seeds;
  for (const GroupAggregate& g : groups)
    most_seeds[g.label] = std::max(most_seeds[g.label], g.seeds.size());
  std::vector<GroupAggregate> alpha_groups;
  std::vector<std::string> left_out;
  for (const GroupAggregate& g : groups) {
    if (g.seeds.size() == most_seeds[g.label])
      alpha_groups.push_back(g);
    else
      left_out.push_back(fmt::format("{} α = {} ({} of {} seeds)", g.label, g.alpha, g.seeds.size(),
                                     most_seeds[g.label]));
  }
  std::vector<std::string> alpha_labels;
  for (const GroupAggregate& g : alpha_groups) {
    int n = 0;
    for (const GroupAggregate& h : alpha_groups) n += h.label == g.label;
    if (n >= 2 && (alpha_labels.empty() || alpha_labels.back() != g.label))
      alpha_labels.push_back(g.label);
  }
  const std::string note =
      left_out.empty() ? ""
                       : fmt::format("Left out, with fewer seeds than the task's other α: {}.",
                                     fmt::join(left_out, "; "));
  if (!alpha_labels.empty())
    w.save("alpha-sweep.svg", alpha_svg(alpha_groups, alpha_labels, note),
           "Fig. 1: effect of α on the five agents' normalized final performance." +
               (note.empty() ? std::string() : " " + note));
}

// Fig. 1, the learning curves of each main group with an interactive agent's curve, Fig. 9;
// PNG copies when rsvg-convert is on the PATH.
void save_figures(const std::vector<GroupAggregate>& groups, ReportFigureWriter& w) {
  save_alpha_figure(groups, w);
  const std::vector<const GroupAggregate*> main = main_groups(groups);
  for (const GroupAggregate* g : main) {
    bool any = false;
    for (const auto& [a, ag] : g->agents) any = any || (interactive(a) && !ag.curve.x.empty());
    if (any)
      w.save(
          fmt::format("curves-{}-alpha{}.svg", g->label, g->alpha), curves_svg(*g),
          fmt::format("Learning curves, {} ({}), α = {}.", g->label, quality_text(*g), g->alpha));
  }
  w.save("variance.svg", variance_svg(main),
         "Fig. 9: variance of the final policies over the test runs.");
  if (have_program("rsvg-convert")) {
    for (const fs::path& s : w.files.svg) {
      fs::path png = s;
      png.replace_extension(".png");
      const std::string cmd = "rsvg-convert -f png -o '" + png.string() + "' '" + s.string() + "'";
      if (std::system(cmd.c_str()) == 0) w.files.png.push_back(png);
    }
  }
}

// report.json: every number of the tables.
nlohmann::json report_json(const std::vector<GroupAggregate>& groups) {
  nlohmann::json j = nlohmann::json::array();
  for (const GroupAggregate& g : groups) {
    nlohmann::json agents = nlohmann::json::object();
    for (const auto& [a, ag] : g.agents)
      agents[a] = {{"return", ci_json(ag.ret)},        {"normalized", ci_json(ag.normalized)},
                   {"variance", ci_json(ag.variance)}, {"env_steps", ci_json(ag.env_steps)},
                   {"wall_s", ci_json(ag.wall_s)},     {"feedback", ci_json(ag.feedback)},
                   {"curve_points", ag.curve.x.size()}};
    j.push_back({{"label", g.label},
                 {"env", g.env},
                 {"quality", g.quality},
                 {"alpha", g.alpha},
                 {"paper_alpha", g.paper_alpha},
                 {"seeds", g.seeds},
                 {"reference",
                  {{"optimal", g.reference.optimal},
                   {"low", g.reference.low},
                   {"source", g.reference.source}}},
                 {"demonstrations",
                  {{"over_seeds", ci_json(g.demos)},
                   {"pooled", ci_json(g.demos_pooled)},
                   {"variance", ci_json(g.demos_variance)}}},
                 {"agents", agents}});
  }
  return nlohmann::json{{"groups", j}};
}

// index.html: how to read the numbers, the figures with their captions, the tables.
std::string report_html(const std::vector<GroupAggregate>& groups,
                        const std::vector<std::pair<std::string, std::string>>& figures) {
  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>gairl "
      "report</title>\n<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;"
      "padding:0 1em}table{border-collapse:collapse;margin:.5em 0}td,th{border:1px solid "
      "#bbb;padding:3px 8px;text-align:right}td:first-child,th:first-child{text-align:left}"
      "img{max-width:100%;border:1px solid #eee}.note{color:#555;font-size:90%}</style>"
      "</head><body>\n<h1>GAIRL experiments: report</h1>\n<p>Final return: the mean true "
      "return over the final evaluation episodes (the paper's mean per 100 episodes), averaged "
      "over seeds with a Student-t 95 % confidence interval (± half-width; none with one "
      "seed). Normalized: (R − low) / (optimal − low). Variance: of the final policy's return "
      "over its test runs (the paper's stability analysis). Env steps and wall time include "
      "Part 1's; feedback events: those each agent's training used (GAIRL all, the others "
      "Part 1's, BC none).</p>\n";
  h += "<h2>Figures</h2>\n";
  for (const auto& [name, caption] : figures)
    h += fmt::format(
        "<figure><img src=\"{0}\" alt=\"{1}\"><figcaption>{1}</figcaption>"
        "</figure>\n",
        name, xml_escape(caption));
  h += "<h2>Tables</h2>\n";
  for (const GroupAggregate& g : groups) h += html_table(g);
  h += "</body></html>\n";
  return h;
}

}  // namespace

ReportFiles write_report(const std::vector<GroupAggregate>& groups, const fs::path& out) {
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec)
    throw IoError(
        fmt::format("{}: cannot create the report folder ({})", out.string(), ec.message()));
  ReportFiles files;
  ReportFigureWriter figures{out, files, {}};
  save_figures(groups, figures);
  files.json = out / "report.json";
  write_report_file(files.json, report_json(groups).dump(2) + "\n");
  files.html = out / "index.html";
  write_report_file(files.html, report_html(groups, figures.figures));
  remove_stale_figures(out, files);
  return files;
}

}  // namespace gairl
