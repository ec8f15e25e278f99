// A small SVG writer for the report's figures: panels with linear axes and "nice" ticks, lines,
// shaded bands, error bars, bars, reference lines and a legend. No plotting library.
#pragma once

#include <string>
#include <vector>

namespace gairl {

// Tick positions covering [lo, hi] at a step of 1, 2 or 5 × 10^k, about `target` of them.
std::vector<double> nice_ticks(double lo, double hi, int target = 5);
// Tick label: shortest decimal, large values as 10k / 1.5M.
std::string tick_label(double v);
// Text with &, <, >, " escaped.
std::string xml_escape(const std::string& s);

// The fixed colour of an agent or reference line, so every figure uses the same.
std::string series_colour(const std::string& name);

// One set of axes inside an SvgFigure; data coordinates map linearly onto the panel's box.
struct SvgPanel {
  double left, top, width, height;  // box of the plotting area, in pixels
  double x_lo = 0, x_hi = 1, y_lo = 0, y_hi = 1;
  std::string clip = "";  // id of the clipPath axes() defines for this box (bands use it)
  double px(double x) const { return left + (x - x_lo) / (x_hi - x_lo) * width; }
  double py(double y) const { return top + height - (y - y_lo) / (y_hi - y_lo) * height; }
};

class SvgFigure {
 public:
  SvgFigure(int width, int height);
  // Widens the panel's ranges to nice ticks and draws the frame, grid, ticks and axis labels.
  // `x_labels` non-empty: categorical x at 0, 1, … with those labels.
  void axes(SvgPanel& p, const std::string& x_label, const std::string& y_label,
            const std::string& title, const std::vector<std::string>& x_labels = {});
  // Lines, bands and error bars are cut at the panel's frame.
  void line(const SvgPanel& p, const std::vector<double>& x, const std::vector<double>& y,
            const std::string& colour, double width = 2, const std::string& dash = "",
            const std::string& css_class = "line");
  // Shaded area between lo(x) and hi(x).
  void band(const SvgPanel& p, const std::vector<double>& x, const std::vector<double>& lo,
            const std::vector<double>& hi, const std::string& colour, double opacity = 0.2);
  void hline(const SvgPanel& p, double y, const std::string& colour, const std::string& dash,
             const std::string& css_class);
  void hband(const SvgPanel& p, double lo, double hi, const std::string& colour, double opacity);
  void error_bar(const SvgPanel& p, double x, double lo, double hi, const std::string& colour);
  void marker(const SvgPanel& p, double x, double y, const std::string& colour);
  // A mean below the panel's range: a downward triangle on the bottom frame, labelled `value`.
  void off_scale_marker(const SvgPanel& p, double x, const std::string& colour,
                        const std::string& value);
  void bar(const SvgPanel& p, double x, double half_width, double y, const std::string& colour,
           const std::string& css_class = "bar");
  void text(double x, double y, const std::string& s, int size = 12,
            const std::string& anchor = "start", const std::string& extra = "");
  // Legend entries (name, colour, dash) in a row at (x, y).
  struct Entry {
    std::string name, colour, dash;
    bool box = false;  // a shaded box instead of a line
  };
  void legend(double x, double y, const std::vector<Entry>& entries, double max_width);
  std::string str() const;  // the whole document
  void save(const std::string& path) const;

 private:
  static std::string clip_attr(const SvgPanel& p);  // ` clip-path="url(#…)"`, or "" without
  int width_, height_;
  int panels_ = 0;  // clipPaths defined so far (their ids are unique within the figure)
  std::string body_;
};

}  // namespace gairl
