// Example-only helper: a line plot (e.g. accuracy vs threshold) written as SVG. Not part
// of the library.
#pragma once

#include <algorithm>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace heatpose_examples {

struct Series {
  std::string label;
  std::vector<double> x;
  std::vector<double> y;
  std::string colour = "#1f77b4";
};

struct PlotOptions {
  std::string title;
  std::string x_label;
  std::string y_label;
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;
  int width = 640, height = 420;
};

inline bool write_svg_plot(const std::string& path, const std::vector<Series>& series, const PlotOptions& o) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return false;
  const double left = 70, right = 20, top = 40, bottom = 55;
  const double pw = o.width - left - right, ph = o.height - top - bottom;
  auto sx = [&](double x) { return left + (x - o.x_min) / (o.x_max - o.x_min) * pw; };
  auto sy = [&](double y) { return top + ph - (y - o.y_min) / (o.y_max - o.y_min) * ph; };
  std::fprintf(
      f, "<svg xmlns='http://www.w3.org/2000/svg' width='%d' height='%d' font-family='sans-serif' font-size='12'>\n",
      o.width, o.height);
  std::fprintf(f, "<rect width='100%%' height='100%%' fill='white'/>\n");
  std::fprintf(f, "<text x='%g' y='22' font-size='15' text-anchor='middle'>%s</text>\n", left + pw / 2,
               o.title.c_str());
  for (int i = 0; i <= 5; ++i) {
    const double gx = o.x_min + (o.x_max - o.x_min) * i / 5, gy = o.y_min + (o.y_max - o.y_min) * i / 5;
    std::fprintf(f, "<line x1='%g' y1='%g' x2='%g' y2='%g' stroke='#ddd'/>\n", sx(gx), top, sx(gx), top + ph);
    std::fprintf(f, "<line x1='%g' y1='%g' x2='%g' y2='%g' stroke='#ddd'/>\n", left, sy(gy), left + pw, sy(gy));
    std::fprintf(f, "<text x='%g' y='%g' text-anchor='middle'>%g</text>\n", sx(gx), top + ph + 18, gx);
    std::fprintf(f, "<text x='%g' y='%g' text-anchor='end'>%g</text>\n", left - 6, sy(gy) + 4, gy);
  }
  std::fprintf(f, "<rect x='%g' y='%g' width='%g' height='%g' fill='none' stroke='black'/>\n", left, top, pw, ph);
  std::fprintf(f, "<text x='%g' y='%d' text-anchor='middle'>%s</text>\n", left + pw / 2, o.height - 12,
               o.x_label.c_str());
  std::fprintf(f, "<text transform='translate(18,%g) rotate(-90)' text-anchor='middle'>%s</text>\n", top + ph / 2,
               o.y_label.c_str());
  for (const Series& se : series) {
    std::string pts;
    for (std::size_t i = 0; i < std::min(se.x.size(), se.y.size()); ++i) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.2f,%.2f ", sx(se.x[i]), sy(se.y[i]));
      pts += buf;
    }
    std::fprintf(f, "<polyline fill='none' stroke='%s' stroke-width='2' points='%s'/>\n", se.colour.c_str(),
                 pts.c_str());
  }
  // The legend in the plot's lower-right corner (where recall and accuracy curves are not),
  // on a white box sized to the longest label: 12 px sans-serif is at most ~7 px per
  // character.
  std::size_t longest = 0;
  for (const Series& se : series) longest = std::max(longest, se.label.size());
  const double box_w = 40 + 7.0 * static_cast<double>(longest), box_h = 8 + 18.0 * static_cast<double>(series.size());
  const double bx = left + pw - box_w - 10, by = top + ph - box_h - 10;
  if (!series.empty())
    std::fprintf(f, "<rect x='%g' y='%g' width='%g' height='%g' fill='white' fill-opacity='0.9' stroke='#999'/>\n", bx,
                 by, box_w, box_h);
  for (std::size_t s = 0; s < series.size(); ++s) {
    const double ly = by + 13 + 18 * static_cast<double>(s);
    std::fprintf(f, "<line x1='%g' y1='%g' x2='%g' y2='%g' stroke='%s' stroke-width='3'/>\n", bx + 8, ly, bx + 32, ly,
                 series[s].colour.c_str());
    std::fprintf(f, "<text x='%g' y='%g'>%s</text>\n", bx + 38, ly + 4, series[s].label.c_str());
  }
  std::fprintf(f, "</svg>\n");
  return std::fclose(f) == 0;
}

}  // namespace heatpose_examples
