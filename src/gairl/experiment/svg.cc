// SVG figures written by hand (svg.h).
#include "gairl/experiment/svg.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>

#include "gairl/core/error.h"

namespace gairl {

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (!(hi > lo)) {
    const double pad = std::abs(lo) > 0 ? std::abs(lo) * 0.1 : 1;
    lo -= pad;
    hi += pad;
  }
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  std::vector<double> t;
  const double first = std::floor(lo / step + 1e-9) * step;
  for (double v = first; v <= hi + step * (1 - 1e-9); v += step)
    t.push_back(std::abs(v) < step * 1e-9 ? 0 : v);
  return t;
}

std::string tick_label(double v) {
  const double a = std::abs(v);
  if (a >= 1e6) return fmt::format("{}M", v / 1e6);
  if (a >= 1e4) return fmt::format("{}k", v / 1e3);
  return fmt::format("{}", std::round(v * 1e6) / 1e6);
}

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char ch : s) {
    switch (ch) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += ch;
    }
  }
  return o;
}

std::string series_colour(const std::string& name) {
  static const std::map<std::string, std::string> kColours = {
      {"gairl", "#d62728"}, {"gail", "#1f77b4"},           {"dqnd", "#2ca02c"},
      {"td3d", "#2ca02c"},  {"dqnh", "#9467bd"},           {"td3h", "#9467bd"},
      {"bc", "#8c564b"},    {"demonstrations", "#ff7f0e"}, {"optimal", "#222222"}};
  auto it = kColours.find(name);
  return it == kColours.end() ? "#7f7f7f" : it->second;
}

SvgFigure::SvgFigure(int width, int height) : width_(width), height_(height) {}

std::string SvgFigure::clip_attr(const SvgPanel& p) {
  return p.clip.empty() ? "" : " clip-path=\"url(#" + p.clip + ")\"";
}

void SvgFigure::axes(SvgPanel& p, const std::string& x_label, const std::string& y_label,
                     const std::string& title, const std::vector<std::string>& x_labels) {
  std::vector<double> xt;
  if (x_labels.empty()) {
    // The x axis ends where the data ends (a tick past it would leave an empty stretch: runs
    // of 1.0045M steps drew to 1.5M); it starts at the first tick at or below the data.
    xt = nice_ticks(p.x_lo, p.x_hi, 5);
    const double slack = (p.x_hi - p.x_lo) * 1e-6;
    while (xt.size() > 2 && xt.back() > p.x_hi + slack) xt.pop_back();
    p.x_lo = std::min(p.x_lo, xt.front());
    p.x_hi = std::max(p.x_hi, xt.back());
  } else {
    p.x_lo = -0.5;
    p.x_hi = static_cast<double>(x_labels.size()) - 0.5;
    for (size_t i = 0; i < x_labels.size(); ++i) xt.push_back(static_cast<double>(i));
  }
  const std::vector<double> yt = nice_ticks(p.y_lo, p.y_hi, 5);
  p.y_lo = yt.front();
  p.y_hi = yt.back();
  body_ += fmt::format(
      "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"white\" "
      "stroke=\"#444\"/>\n",
      p.left, p.top, p.width, p.height);
  p.clip = fmt::format("panel{}", panels_++);
  body_ += fmt::format(
      "<clipPath id=\"{}\"><rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" "
      "height=\"{:.1f}\"/></clipPath>\n",
      p.clip, p.left, p.top, p.width, p.height);
  for (double y : yt) {
    const double yy = p.py(y);
    body_ += fmt::format(
        "<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"#ddd\"/>\n", p.left,
        yy, p.left + p.width, yy);
    text(p.left - 5, yy + 4, tick_label(y), 11, "end");
  }
  for (size_t i = 0; i < xt.size(); ++i) {
    const double xx = p.px(xt[i]);
    if (xx < p.left - 0.5 || xx > p.left + p.width + 0.5) continue;
    body_ += fmt::format(
        "<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"#444\"/>\n", xx,
        p.top + p.height, xx, p.top + p.height + 4);
    text(xx, p.top + p.height + 16, x_labels.empty() ? tick_label(xt[i]) : x_labels[i], 11,
         "middle");
  }
  text(p.left + p.width / 2, p.top + p.height + 34, x_label, 12, "middle");
  text(p.left - 45, p.top + p.height / 2, y_label, 12, "middle",
       fmt::format(" transform=\"rotate(-90 {:.1f} {:.1f})\"", p.left - 45, p.top + p.height / 2));
  text(p.left + p.width / 2, p.top - 8, title, 13, "middle", " font-weight=\"bold\"");
}

void SvgFigure::line(const SvgPanel& p, const std::vector<double>& x, const std::vector<double>& y,
                     const std::string& colour, double width, const std::string& dash,
                     const std::string& css_class) {
  if (x.empty()) return;
  std::string pts;
  for (size_t i = 0; i < x.size(); ++i)
    pts += fmt::format("{:.1f},{:.1f} ", p.px(x[i]), p.py(y[i]));
  body_ += fmt::format(
      "<polyline class=\"{}\" points=\"{}\" fill=\"none\" stroke=\"{}\" "
      "stroke-width=\"{}\"{}{}/>\n",
      css_class, pts, colour, width, dash.empty() ? "" : " stroke-dasharray=\"" + dash + "\"",
      clip_attr(p));
}

void SvgFigure::band(const SvgPanel& p, const std::vector<double>& x, const std::vector<double>& lo,
                     const std::vector<double>& hi, const std::string& colour, double opacity) {
  if (x.empty()) return;
  std::string pts;
  for (size_t i = 0; i < x.size(); ++i)
    pts += fmt::format("{:.1f},{:.1f} ", p.px(x[i]), p.py(hi[i]));
  for (size_t i = x.size(); i-- > 0;) pts += fmt::format("{:.1f},{:.1f} ", p.px(x[i]), p.py(lo[i]));
  body_ += fmt::format(
      "<polygon class=\"band\" points=\"{}\" fill=\"{}\" fill-opacity=\"{}\" "
      "stroke=\"none\"{}/>\n",
      pts, colour, opacity, clip_attr(p));
}

void SvgFigure::hline(const SvgPanel& p, double y, const std::string& colour,
                      const std::string& dash, const std::string& css_class) {
  line(p, {p.x_lo, p.x_hi}, {y, y}, colour, 1.5, dash, css_class);
}

void SvgFigure::hband(const SvgPanel& p, double lo, double hi, const std::string& colour,
                      double opacity) {
  band(p, {p.x_lo, p.x_hi}, {lo, lo}, {hi, hi}, colour, opacity);
}

void SvgFigure::error_bar(const SvgPanel& p, double x, double lo, double hi,
                          const std::string& colour) {
  const double xx = p.px(x);
  body_ += fmt::format(
      "<path class=\"errorbar\" d=\"M{0:.1f},{1:.1f}V{2:.1f}M{3:.1f},{1:.1f}H{4:.1f}M{3:.1f},"
      "{2:.1f}H{4:.1f}\" stroke=\"{5}\" fill=\"none\"{6}/>\n",
      xx, p.py(lo), p.py(hi), xx - 3, xx + 3, colour, clip_attr(p));
}

void SvgFigure::marker(const SvgPanel& p, double x, double y, const std::string& colour) {
  body_ += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"3\" fill=\"{}\"/>\n", p.px(x),
                       p.py(y), colour);
}

void SvgFigure::off_scale_marker(const SvgPanel& p, double x, const std::string& colour,
                                 const std::string& value) {
  const double xx = p.px(x), yy = p.top + p.height;
  body_ += fmt::format(
      "<path class=\"off-scale\" d=\"M{:.1f},{:.1f}L{:.1f},{:.1f}L{:.1f},{:.1f}Z\" fill=\"{}\"/>\n",
      xx - 4, yy - 8, xx + 4, yy - 8, xx, yy, colour);
  text(xx + 5, yy - 10, value, 9, "start", fmt::format(" fill=\"{}\"", colour));
}

void SvgFigure::bar(const SvgPanel& p, double x, double half_width, double y,
                    const std::string& colour, const std::string& css_class) {
  const double base = std::clamp(0.0, p.y_lo, p.y_hi);
  const double y0 = p.py(base), y1 = p.py(y);
  body_ += fmt::format(
      "<rect class=\"{}\" x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" "
      "fill=\"{}\"/>\n",
      css_class, p.px(x - half_width), std::min(y0, y1),
      p.px(x + half_width) - p.px(x - half_width), std::abs(y1 - y0), colour);
}

void SvgFigure::text(double x, double y, const std::string& s, int size, const std::string& anchor,
                     const std::string& extra) {
  body_ += fmt::format(
      "<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"{}\" text-anchor=\"{}\"{}>{}"
      "</text>\n",
      x, y, size, anchor, extra, xml_escape(s));
}

void SvgFigure::legend(double x, double y, const std::vector<Entry>& entries, double max_width) {
  double cx = x, cy = y;
  for (const Entry& e : entries) {
    const double w = 30 + 7.0 * static_cast<double>(e.name.size()) + 16;
    if (cx + w > x + max_width && cx > x) {
      cx = x;
      cy += 18;
    }
    if (e.box)
      body_ += fmt::format(
          "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"22\" height=\"10\" fill=\"{}\" "
          "fill-opacity=\"0.5\"/>\n",
          cx, cy - 8, e.colour);
    else
      body_ += fmt::format(
          "<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"{}\" "
          "stroke-width=\"2\"{}/>\n",
          cx, cy - 4, cx + 22, cy - 4, e.colour,
          e.dash.empty() ? "" : " stroke-dasharray=\"" + e.dash + "\"");
    text(cx + 28, cy, e.name, 12);
    cx += w;
  }
}

std::string SvgFigure::str() const {
  return fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} "
      "{1}\" font-family=\"DejaVu Sans, Arial, sans-serif\">\n"
      "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n{2}</svg>\n",
      width_, height_, body_);
}

void SvgFigure::save(const std::string& path) const {
  std::ofstream f(path);
  f << str();
  if (!f) throw IoError(fmt::format("{}: cannot be written", path));
}

}  // namespace gairl
