// A small SVG chart writer for the sweep's plots: panels of x/y line charts with linear or
// logarithmic axes, one curve per series, a shared legend and an optional Pareto front.
// Pure text output (no dependencies); the result is a standalone SVG 1.1 document.
#pragma once

#include <string>
#include <vector>

namespace sphc::eval {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;  // one point per entry; points not drawable on an axis are dropped
};

struct Chart {
  std::string title;
  std::string x_label, y_label;  // with units, e.g. "blob size [bytes]"
  bool log_x = false, log_y = false;
  std::vector<PlotSeries> series;  // series i has the colour and marker of legend entry i
  // Marks the points no other point beats in both coordinates (both minimized), over all series.
  bool pareto_front = false;
  std::string note;  // small print under the chart, e.g. how many points were dropped
};

struct Figure {
  std::string title;
  std::vector<std::string> legend;  // one label per series index, shared by all charts
  std::vector<Chart> charts;        // laid out row by row
  int columns = 2;
};

std::string render_svg(const Figure& figure);

// Escapes &, <, >, " and ' for XML text and attributes.
std::string xml_escape(const std::string& text);

}  // namespace sphc::eval
