#include "snnpilot/flight/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <fmt/printf.h>

#include "snnpilot/common/error.hpp"
#include "snnpilot/common/file.hpp"
#include "snnpilot/common/markup.hpp"

namespace snnpilot::flight {

namespace {
std::string num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}
}  // namespace

// Panels stacked vertically into one SVG document (each panel an <svg> nested at its y).
std::string stack_svgs(const std::vector<std::string>& panels, int width, int height,
                       std::vector<int> heights) {
  if (heights.empty()) heights.assign(panels.size(), height);
  int total = 0;
  for (int h : heights) total += h;
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << total
    << "\" viewBox=\"0 0 " << width << " " << total << "\">\n";
  int y = 0;
  for (std::size_t k = 0; k < panels.size(); ++k) {
    std::string p = panels[k];
    if (p.rfind("<?xml", 0) == 0) p = p.substr(p.find('\n') + 1);
    const auto at = p.find("<svg ");
    if (at != std::string::npos) p.insert(at + 5, "x=\"0\" y=\"" + std::to_string(y) + "\" ");
    o << p << "\n";
    y += heights[k];
  }
  o << "</svg>\n";
  return o.str();
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (!(hi > lo)) return {lo};
  const double raw = (hi - lo) / std::max(target, 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;  // the 1-2-2.5-5 step closest (in ratio) to the raw step
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (std::fabs(std::log(m * mag / raw)) < std::fabs(std::log(step / raw))) step = m * mag;
  std::vector<double> t;
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step)
    t.push_back(std::fabs(v) < 1e-12 * step ? 0.0 : v);
  return t;
}

namespace {

// Where data goes on the canvas: the margins, the plot rectangle and the data ranges it shows.
struct PlotFrame {
  double W, H, ml, mr, mt, mb, pw, ph;
  double x0, x1, y0, y1;
  bool log_y;
  double ty(double y) const { return log_y ? std::log10(y) : y; }
  double px(double x) const { return ml + (x - x0) / (x1 - x0) * pw; }
  double py(double y) const { return mt + (1.0 - (y - y0) / (y1 - y0)) * ph; }
};

bool drawable(const PlotOptions& o, double x, double y) {
  return std::isfinite(x) && std::isfinite(y) && !(o.log_y && y <= 0);
}

// The data ranges of every drawable point (the options' limits where given), padded by 5 % when free.
PlotFrame plot_frame(const std::vector<Series>& series, const PlotOptions& o) {
  PlotFrame f{};
  f.W = o.width_px, f.H = o.height_px;
  f.ml = 70, f.mr = 20, f.mt = o.title.empty() ? 20 : 40, f.mb = 55;
  f.log_y = o.log_y;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& s : series) {
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!drawable(o, s.x[i], s.y[i])) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, f.ty(s.y[i]));
      y1 = std::max(y1, f.ty(s.y[i]));
    }
  }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (o.x_min) x0 = *o.x_min;
  if (o.x_max) x1 = *o.x_max;
  if (o.y_min) y0 = f.ty(*o.y_min);
  if (o.y_max) y1 = f.ty(*o.y_max);
  if (x1 <= x0) x1 = x0 + 1;
  if (y1 <= y0) {
    y0 -= 0.5;
    y1 += 0.5;
  } else if (!o.y_min && !o.y_max) {
    const double pad = 0.05 * (y1 - y0);
    y0 -= pad;
    y1 += pad;
  }
  f.x0 = x0, f.x1 = x1, f.y0 = y0, f.y1 = y1;
  f.pw = f.W - f.ml - f.mr, f.ph = f.H - f.mt - f.mb;
  return f;
}

// The background, the grid and the tick labels.
void write_axes(std::ostringstream& os, const PlotFrame& f) {
  const double W = f.W, H = f.H, ml = f.ml, mt = f.mt, pw = f.pw, ph = f.ph;
  os << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
     << "\" viewBox=\"0 0 " << W << " " << H << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  os << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  os << "<rect x=\"" << ml << "\" y=\"" << mt << "\" width=\"" << pw << "\" height=\"" << ph
     << "\" fill=\"#EBEBEB\" stroke=\"none\"/>\n";
  for (double t : nice_ticks(f.x0, f.x1)) {
    os << "<line x1=\"" << num(f.px(t)) << "\" y1=\"" << mt << "\" x2=\"" << num(f.px(t)) << "\" y2=\""
       << mt + ph << "\" stroke=\"white\"/>\n";
    os << "<text x=\"" << num(f.px(t)) << "\" y=\"" << mt + ph + 16 << "\" text-anchor=\"middle\">" << num(t)
       << "</text>\n";
  }
  for (double t : nice_ticks(f.y0, f.y1)) {
    os << "<line x1=\"" << ml << "\" y1=\"" << num(f.py(t)) << "\" x2=\"" << ml + pw << "\" y2=\""
       << num(f.py(t)) << "\" stroke=\"white\"/>\n";
    const double label = f.log_y ? std::pow(10.0, t) : t;
    // log ticks fall between decades: 3 digits are enough
    os << "<text x=\"" << ml - 6 << "\" y=\"" << num(f.py(t) + 4) << "\" text-anchor=\"end\">"
       << (f.log_y ? fmt::sprintf("%.3g", label) : num(label)) << "</text>\n";
  }
}

// A clip id of its own: stacked into one document (stack_svgs), plots sharing an id would all be clipped
// to the first one's rectangle (a lower panel of another height then loses its low values).
std::string clip_id(const std::vector<Series>& series, const PlotOptions& o, const PlotFrame& f) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a of what makes this plot this plot
  auto mix = [&](const std::string& t) {
    for (unsigned char c : t) h = (h ^ c) * 1099511628211ull;
  };
  mix(o.title);
  mix(std::to_string(f.W) + "x" + std::to_string(f.H) + "/" + std::to_string(series.size()));
  for (const auto& s : series) mix(s.label + "/" + std::to_string(s.x.size()));
  return "plot" + std::to_string(h % 1000000007ull);
}

// One series as polylines, broken where a point cannot be drawn.
void write_series(std::ostringstream& os, const PlotFrame& f, const PlotOptions& o, const Series& s) {
  std::ostringstream pts;
  bool have_last = false;
  double last_x = 0, last_y = 0;
  auto flush = [&]() {
    have_last = false;
    const std::string p = pts.str();
    if (!p.empty()) {
      os << "<polyline fill=\"none\" stroke=\"" << markup_escape(s.color) << "\" stroke-width=\"" << s.width
         << "\" stroke-opacity=\"" << s.opacity << "\"" << (s.dashed ? " stroke-dasharray=\"6,4\"" : "")
         << " points=\"" << p << "\"/>\n";
    }
    pts.str("");
  };
  for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
    if (!drawable(o, s.x[i], s.y[i])) {
      flush();
      continue;
    }
    // Points closer than half a pixel to the last one drawn add nothing but bytes (keep the last).
    const double X = f.px(s.x[i]), Y = f.py(f.ty(s.y[i]));
    const bool last_point = i + 1 == std::min(s.x.size(), s.y.size());
    if (have_last && !last_point && std::fabs(X - last_x) < 0.5 && std::fabs(Y - last_y) < 0.5) continue;
    have_last = true;
    last_x = X;
    last_y = Y;
    pts << fmt::format("{:.1f},{:.1f} ", X, Y);
  }
  flush();
}

// The frame, the title, the axis labels and the legend.
void write_labels(std::ostringstream& os, const PlotFrame& f, const PlotOptions& o,
                  const std::vector<Series>& series) {
  const double W = f.W, H = f.H, ml = f.ml, mt = f.mt, pw = f.pw, ph = f.ph;
  os << "</g>\n<rect x=\"" << ml << "\" y=\"" << mt << "\" width=\"" << pw << "\" height=\"" << ph
     << "\" fill=\"none\" stroke=\"#444\"/>\n";
  if (!o.title.empty())
    os << "<text x=\"" << W / 2 << "\" y=\"24\" text-anchor=\"middle\" font-size=\"15\">"
       << markup_escape(o.title) << "</text>\n";
  os << "<text x=\"" << ml + pw / 2 << "\" y=\"" << H - 12 << "\" text-anchor=\"middle\">"
     << markup_escape(o.x_label) << "</text>\n";
  os << "<text transform=\"translate(18," << mt + ph / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
     << markup_escape(o.y_label) << "</text>\n";
  double ly = mt + 14;
  std::size_t longest = 0;
  for (const auto& s : series) longest = std::max(longest, s.label.size());
  // Wide enough for the longest label (≈6.5 px a character at 12 px), never left of the plot.
  const double lx = std::max(ml + 10.0, ml + pw - 40.0 - 6.5 * double(longest));
  for (const auto& s : series) {
    if (s.label.empty()) continue;
    os << "<line x1=\"" << lx << "\" y1=\"" << ly - 4 << "\" x2=\"" << lx + 24 << "\" y2=\"" << ly - 4
       << "\" stroke=\"" << markup_escape(s.color) << "\" stroke-width=\"" << std::max(s.width, 2.0) << "\""
       << (s.dashed ? " stroke-dasharray=\"6,4\"" : "") << "/>\n";
    os << "<text x=\"" << lx + 30 << "\" y=\"" << ly << "\">" << markup_escape(s.label) << "</text>\n";
    ly += 16;
  }
  os << "</svg>\n";
}

}  // namespace

std::string svg_line_plot(const std::vector<Series>& series, const PlotOptions& o) {
  const PlotFrame f = plot_frame(series, o);
  std::ostringstream os;
  write_axes(os, f);
  const std::string clip = clip_id(series, o, f);
  os << "<defs><clipPath id=\"" << clip << "\"><rect x=\"" << f.ml << "\" y=\"" << f.mt << "\" width=\""
     << f.pw << "\" height=\"" << f.ph << "\"/></clipPath></defs>\n<g clip-path=\"url(#" << clip << ")\">\n";
  for (const auto& s : series) write_series(os, f, o, s);
  write_labels(os, f, o, series);
  return os.str();
}

void write_svg_line_plot(const std::string& path, const std::vector<Series>& series,
                         const PlotOptions& options) {
  const std::filesystem::path p(path);
  std::error_code ec;
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path(), ec);
  files::write_file_atomically(path, svg_line_plot(series, options));
}

}  // namespace snnpilot::flight
