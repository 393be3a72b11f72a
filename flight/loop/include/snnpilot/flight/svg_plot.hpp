// A hand-written SVG line-plot writer with no dependencies: axes with "nice" ticks, grid, any number
// of series (colour, width, opacity, dashes), a legend. Used for step responses (all runs overlaid,
// the mean bold — the paper's Fig. 4) and reusable for loss curves and the like.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace snnpilot::flight {

struct Series {
  std::string label;  // empty: not in the legend
  std::vector<double> x{}, y{};
  std::string color = "#1f77b4";
  double width = 1.5;
  double opacity = 1.0;
  bool dashed = false;
};

struct PlotOptions {
  std::string title, x_label, y_label;
  int width_px = 900, height_px = 420;
  std::optional<double> y_min, y_max;  // default: from the data
  std::optional<double> x_min, x_max;
  bool log_y = false;  // for loss curves (non-positive values are dropped)
};

/// The SVG document text. Non-finite points break a line rather than corrupt it.
std::string svg_line_plot(const std::vector<Series>& series, const PlotOptions& options);

/// Writes the SVG to `path` (creating the folder); throws snnpilot::Error if it cannot.
void write_svg_line_plot(const std::string& path, const std::vector<Series>& series,
                         const PlotOptions& options);

/// "Nice" tick positions (1, 2, 5 × 10^k) covering [lo, hi] with about `target` ticks.
std::vector<double> nice_ticks(double lo, double hi, int target = 6);

/// Plots (whole SVG documents) stacked vertically into one document, each nested at its y; a panel's
/// height is `heights[k]`, or `height` for all when `heights` is empty.
std::string stack_svgs(const std::vector<std::string>& panels, int width, int height,
                       std::vector<int> heights = {});

}  // namespace snnpilot::flight
