#include "eval/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "eval/statistics.h"

namespace sphc::eval {
namespace {

// Panel geometry in SVG user units (pixels).
constexpr double kPanelWidth = 440, kPanelHeight = 330;
constexpr double kMarginLeft = 78, kMarginRight = 18, kMarginTop = 34, kMarginBottom = 58;
constexpr double kLegendWidth = 300, kLegendRow = 19, kTitleHeight = 44;

// Tableau 10: distinguishable, and readable on white.
const char* const kColors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                               "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

// Tick labels people read at a glance: 0.001, 0.25, 64, 1k, 16k, 2M, 3e-5.
std::string tick_label(double v) {
  char buf[32];
  const double a = std::abs(v);
  if (a == 0) return "0";
  if (a >= 1e6) std::snprintf(buf, sizeof buf, "%gM", v / 1e6);
  else if (a >= 1e3) std::snprintf(buf, sizeof buf, "%gk", v / 1e3);
  else if (a < 1e-3) {
    std::snprintf(buf, sizeof buf, "%.0e", v);
    std::string s = buf;  // "3e-05" -> "3e-5"
    const size_t e = s.find("e-0");
    if (e != std::string::npos) s.erase(e + 2, 1);
    return s;
  } else std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

struct Tick {
  double value;
  bool labeled;
};

struct Axis {
  bool log = false;
  double lo = 0, hi = 1;  // in axis units: log10(value) on a log axis
  std::vector<Tick> ticks;

  bool drawable(double v) const { return std::isfinite(v) && (!log || v > 0); }
  double unit(double v) const { return log ? std::log10(v) : v; }
  // Position in [0, 1] along the axis.
  double frac(double v) const { return (unit(v) - lo) / (hi - lo); }
};

Axis make_axis(const std::vector<double>& values, bool log) {
  Axis axis;
  axis.log = log;
  double lo = INFINITY, hi = -INFINITY;
  for (const double v : values) {
    if (!axis.drawable(v)) continue;
    lo = std::min(lo, axis.unit(v));
    hi = std::max(hi, axis.unit(v));
  }
  if (!std::isfinite(lo)) {
    lo = 0;
    hi = 1;
  }
  if (hi - lo < 1e-12) {  // one value: a window around it
    const double half = log ? 0.5 : std::max(std::abs(lo) * 0.1, 0.5);
    lo -= half;
    hi += half;
  }
  const double pad = 0.06 * (hi - lo);
  axis.lo = lo - pad;
  axis.hi = hi + pad;
  auto linear_ticks = [](double lo_value, double hi_value, std::vector<Tick>* out) {
    const double raw = (hi_value - lo_value) / 5;
    const double p = std::pow(10.0, std::floor(std::log10(raw)));
    const double step = raw / p < 1.5 ? p : raw / p < 3.5 ? 2 * p : raw / p < 7.5 ? 5 * p : 10 * p;
    for (double v = std::ceil(lo_value / step) * step; v <= hi_value + 1e-9 * step; v += step) {
      out->push_back({std::abs(v) < 1e-12 * step ? 0.0 : v, true});
    }
  };
  if (log) {
    // Decades; 2 and 5 as well when few decades are visible; every multiple as minor ticks.
    const int d0 = static_cast<int>(std::floor(axis.lo)), d1 = static_cast<int>(std::ceil(axis.hi));
    const double span = axis.hi - axis.lo;
    int labeled = 0;
    for (int d = d0; d <= d1; ++d) {
      for (int m = 1; m <= 9; ++m) {
        const double v = m * std::pow(10.0, d);
        const double u = std::log10(v);
        if (u < axis.lo || u > axis.hi) continue;
        const bool major = m == 1 || (span < 3.5 && (m == 2 || m == 5));
        axis.ticks.push_back({v, major});
        labeled += major;
      }
    }
    if (labeled < 3) {
      // Less than a decade: evenly spaced round values, placed on the log scale.
      std::vector<Tick> ticks;
      linear_ticks(std::pow(10.0, axis.lo), std::pow(10.0, axis.hi), &ticks);
      for (const Tick& t : ticks) {
        if (t.value > 0) axis.ticks.push_back(t);
      }
    }
  } else {
    linear_ticks(axis.lo, axis.hi, &axis.ticks);
  }
  // Increasing, one tick per value (labeled wins), so that label spacing can be checked in order.
  std::sort(axis.ticks.begin(), axis.ticks.end(), [](const Tick& a, const Tick& b) { return a.value < b.value; });
  std::vector<Tick> merged;
  for (const Tick& t : axis.ticks) {
    if (!merged.empty() && std::abs(merged.back().value - t.value) <= 1e-9 * std::abs(t.value)) {
      merged.back().labeled = merged.back().labeled || t.labeled;
    } else {
      merged.push_back(t);
    }
  }
  axis.ticks = std::move(merged);
  return axis;
}

void marker(std::ostringstream& out, size_t series, double x, double y) {
  const char* c = kColors[series % 10];
  const double r = 4;
  switch (series / 10 % 5) {
    case 0:
      out << "<circle cx=\"" << fmt(x) << "\" cy=\"" << fmt(y) << "\" r=\"" << r << "\" fill=\"" << c << "\"/>";
      break;
    case 1:
      out << "<rect x=\"" << fmt(x - r) << "\" y=\"" << fmt(y - r) << "\" width=\"" << 2 * r << "\" height=\"" << 2 * r
          << "\" fill=\"" << c << "\"/>";
      break;
    case 2:
      out << "<polygon points=\"" << fmt(x) << "," << fmt(y - r - 1) << " " << fmt(x - r - 1) << "," << fmt(y + r) << " "
          << fmt(x + r + 1) << "," << fmt(y + r) << "\" fill=\"" << c << "\"/>";
      break;
    case 3:
      out << "<polygon points=\"" << fmt(x) << "," << fmt(y - r - 1) << " " << fmt(x + r + 1) << "," << fmt(y) << " "
          << fmt(x) << "," << fmt(y + r + 1) << " " << fmt(x - r - 1) << "," << fmt(y) << "\" fill=\"" << c << "\"/>";
      break;
    default:
      out << "<polygon points=\"" << fmt(x) << "," << fmt(y + r + 1) << " " << fmt(x - r - 1) << "," << fmt(y - r) << " "
          << fmt(x + r + 1) << "," << fmt(y - r) << "\" fill=\"none\" stroke=\"" << c << "\" stroke-width=\"1.5\"/>";
  }
  out << "\n";
}

// Series past the tenth differ by marker shape, and the fifth shape cycle dashes its line.
std::string dash_of(size_t series) { return series / 10 % 5 == 4 ? " stroke-dasharray=\"5,3\"" : ""; }

void draw_chart(std::ostringstream& out, const Chart& chart, double ox, double oy) {
  std::vector<double> xs, ys;
  for (const PlotSeries& s : chart.series) {
    for (size_t k = 0; k < s.x.size() && k < s.y.size(); ++k) {
      xs.push_back(s.x[k]);
      ys.push_back(s.y[k]);
    }
  }
  Axis ax = make_axis(xs, chart.log_x), ay = make_axis(ys, chart.log_y);
  const double left = ox + kMarginLeft, top = oy + kMarginTop;
  const double width = kPanelWidth - kMarginLeft - kMarginRight, height = kPanelHeight - kMarginTop - kMarginBottom;
  auto px = [&](double v) { return left + ax.frac(v) * width; };
  auto py = [&](double v) { return top + (1 - ay.frac(v)) * height; };

  out << "<g class=\"chart\">\n";
  out << "<text class=\"chart-title\" x=\"" << fmt(left + width / 2) << "\" y=\"" << fmt(oy + 20)
      << "\" text-anchor=\"middle\" font-size=\"14\" font-weight=\"bold\">" << xml_escape(chart.title) << "</text>\n";
  // Grid and ticks.
  out << "<g class=\"axis x-axis\" font-size=\"11\" fill=\"#222\">\n";
  // Labels that would overlap their left neighbour are dropped (the tick stays).
  double last_label_x = -1e9;
  for (Tick t : ax.ticks) {
    const double x = px(t.value);
    if (t.labeled && x - last_label_x < 34) t.labeled = false;
    if (t.labeled) last_label_x = x;
    out << "<line x1=\"" << fmt(x) << "\" y1=\"" << fmt(top) << "\" x2=\"" << fmt(x) << "\" y2=\"" << fmt(top + height)
        << "\" stroke=\"" << (t.labeled ? "#d8d8d8" : "#efefef") << "\" stroke-width=\"1\"/>\n";
    out << "<line x1=\"" << fmt(x) << "\" y1=\"" << fmt(top + height) << "\" x2=\"" << fmt(x) << "\" y2=\""
        << fmt(top + height + (t.labeled ? 5 : 3)) << "\" stroke=\"#222\"/>\n";
    if (t.labeled) {
      out << "<text x=\"" << fmt(x) << "\" y=\"" << fmt(top + height + 18) << "\" text-anchor=\"middle\">"
          << xml_escape(tick_label(t.value)) << "</text>\n";
    }
  }
  out << "<text class=\"axis-label\" x=\"" << fmt(left + width / 2) << "\" y=\"" << fmt(top + height + 38)
      << "\" text-anchor=\"middle\" font-size=\"12\">" << xml_escape(chart.x_label) << "</text>\n</g>\n";
  out << "<g class=\"axis y-axis\" font-size=\"11\" fill=\"#222\">\n";
  double last_label_y = 1e9;
  for (Tick t : ay.ticks) {
    const double y = py(t.value);
    if (t.labeled && last_label_y - y < 16) t.labeled = false;
    if (t.labeled) last_label_y = y;
    out << "<line x1=\"" << fmt(left) << "\" y1=\"" << fmt(y) << "\" x2=\"" << fmt(left + width) << "\" y2=\"" << fmt(y)
        << "\" stroke=\"" << (t.labeled ? "#d8d8d8" : "#efefef") << "\" stroke-width=\"1\"/>\n";
    out << "<line x1=\"" << fmt(left - (t.labeled ? 5 : 3)) << "\" y1=\"" << fmt(y) << "\" x2=\"" << fmt(left)
        << "\" y2=\"" << fmt(y) << "\" stroke=\"#222\"/>\n";
    if (t.labeled) {
      out << "<text x=\"" << fmt(left - 8) << "\" y=\"" << fmt(y + 4) << "\" text-anchor=\"end\">"
          << xml_escape(tick_label(t.value)) << "</text>\n";
    }
  }
  const double label_x = ox + 16, label_y = top + height / 2;
  out << "<text class=\"axis-label\" x=\"" << fmt(label_x) << "\" y=\"" << fmt(label_y)
      << "\" text-anchor=\"middle\" font-size=\"12\" transform=\"rotate(-90 " << fmt(label_x) << " " << fmt(label_y)
      << ")\">" << xml_escape(chart.y_label) << "</text>\n</g>\n";
  out << "<rect x=\"" << fmt(left) << "\" y=\"" << fmt(top) << "\" width=\"" << fmt(width) << "\" height=\""
      << fmt(height) << "\" fill=\"none\" stroke=\"#222\" stroke-width=\"1\"/>\n";

  // Curves.
  size_t dropped = 0, drawn = 0;
  std::vector<double> front_x, front_y;
  for (size_t s = 0; s < chart.series.size(); ++s) {
    const PlotSeries& series = chart.series[s];
    std::vector<std::pair<double, double>> points;
    for (size_t k = 0; k < series.x.size() && k < series.y.size(); ++k) {
      if (ax.drawable(series.x[k]) && ay.drawable(series.y[k])) points.emplace_back(series.x[k], series.y[k]);
      else ++dropped;
    }
    if (points.empty()) continue;
    drawn += points.size();
    out << "<g class=\"curve\" data-series=\"" << xml_escape(series.label) << "\">\n";
    if (points.size() > 1) {
      out << "<polyline fill=\"none\" stroke=\"" << kColors[s % 10] << "\" stroke-width=\"1.8\"" << dash_of(s)
          << " points=\"";
      for (const auto& [x, y] : points) out << fmt(px(x)) << "," << fmt(py(y)) << " ";
      out << "\"/>\n";
    }
    for (const auto& [x, y] : points) {
      marker(out, s, px(x), py(y));
      front_x.push_back(x);
      front_y.push_back(y);
    }
    out << "</g>\n";
  }
  if (chart.pareto_front && !front_x.empty()) {
    const std::vector<size_t> front = pareto_front(front_x, front_y);
    out << "<g class=\"pareto-front\">\n<polyline fill=\"none\" stroke=\"#000\" stroke-width=\"1.2\" "
           "stroke-dasharray=\"4,3\" points=\"";
    // A staircase: between two front points nothing better than the left one is available.
    for (size_t i = 0; i < front.size(); ++i) {
      if (i > 0) out << fmt(px(front_x[front[i]])) << "," << fmt(py(front_y[front[i - 1]])) << " ";
      out << fmt(px(front_x[front[i]])) << "," << fmt(py(front_y[front[i]])) << " ";
    }
    out << "\"/>\n";
    for (const size_t i : front) {
      out << "<circle cx=\"" << fmt(px(front_x[i])) << "\" cy=\"" << fmt(py(front_y[i]))
          << "\" r=\"7\" fill=\"none\" stroke=\"#000\" stroke-width=\"1.4\"/>\n";
    }
    out << "</g>\n";
  }
  if (drawn == 0) {
    out << "<text x=\"" << fmt(left + width / 2) << "\" y=\"" << fmt(top + height / 2)
        << "\" text-anchor=\"middle\" font-size=\"13\" fill=\"#888\">no data</text>\n";
  }
  std::string note = chart.note;
  if (dropped) {
    note += (note.empty() ? "" : "; ") + std::to_string(dropped) + " point" + (dropped > 1 ? "s" : "") +
            " not drawable on this axis (zero, negative or missing)";
  }
  if (!note.empty()) {
    out << "<text x=\"" << fmt(ox + kMarginLeft) << "\" y=\"" << fmt(oy + kPanelHeight - 4)
        << "\" font-size=\"10\" fill=\"#666\">" << xml_escape(note) << "</text>\n";
  }
  out << "</g>\n";
}

}  // namespace

std::string xml_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string render_svg(const Figure& figure) {
  const int columns = std::max(1, figure.columns);
  const int rows = std::max<int>(1, static_cast<int>((figure.charts.size() + columns - 1) / columns));
  const bool pareto = std::any_of(figure.charts.begin(), figure.charts.end(), [](const Chart& c) { return c.pareto_front; });
  const double legend_height = kLegendRow * (static_cast<double>(figure.legend.size()) + (pareto ? 2 : 1)) + 20;
  const double width = columns * kPanelWidth + kLegendWidth;
  const double height = kTitleHeight + std::max(rows * kPanelHeight, legend_height) + 10;
  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" << fmt(width) << "\" height=\""
      << fmt(height) << "\" viewBox=\"0 0 " << fmt(width) << " " << fmt(height)
      << "\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">\n";
  out << "<rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>\n";
  out << "<text class=\"figure-title\" x=\"" << fmt(width / 2) << "\" y=\"28\" text-anchor=\"middle\" font-size=\"17\" "
         "font-weight=\"bold\">"
      << xml_escape(figure.title) << "</text>\n";
  for (size_t i = 0; i < figure.charts.size(); ++i) {
    const double ox = static_cast<double>(i % columns) * kPanelWidth;
    const double oy = kTitleHeight + static_cast<double>(i / columns) * kPanelHeight;
    draw_chart(out, figure.charts[i], ox, oy);
  }
  // The legend, right of the panels.
  const double lx = columns * kPanelWidth + 10, ly = kTitleHeight + 10;
  out << "<g class=\"legend\" font-size=\"12\">\n";
  out << "<text x=\"" << fmt(lx) << "\" y=\"" << fmt(ly + 12) << "\" font-weight=\"bold\">model</text>\n";
  for (size_t s = 0; s < figure.legend.size(); ++s) {
    const double y = ly + kLegendRow * static_cast<double>(s + 1) + 10;
    out << "<line x1=\"" << fmt(lx) << "\" y1=\"" << fmt(y) << "\" x2=\"" << fmt(lx + 26) << "\" y2=\"" << fmt(y)
        << "\" stroke=\"" << kColors[s % 10] << "\" stroke-width=\"1.8\"" << dash_of(s) << "/>";
    marker(out, s, lx + 13, y);
    out << "<text x=\"" << fmt(lx + 34) << "\" y=\"" << fmt(y + 4) << "\">" << xml_escape(figure.legend[s]) << "</text>\n";
  }
  if (pareto) {
    const double y = ly + kLegendRow * static_cast<double>(figure.legend.size() + 1) + 10;
    out << "<line x1=\"" << fmt(lx) << "\" y1=\"" << fmt(y) << "\" x2=\"" << fmt(lx + 26) << "\" y2=\"" << fmt(y)
        << "\" stroke=\"#000\" stroke-width=\"1.2\" stroke-dasharray=\"4,3\"/>"
        << "<circle cx=\"" << fmt(lx + 13) << "\" cy=\"" << fmt(y) << "\" r=\"7\" fill=\"none\" stroke=\"#000\"/>"
        << "<text x=\"" << fmt(lx + 34) << "\" y=\"" << fmt(y + 4) << "\">Pareto front (no point faster and better)</text>\n";
  }
  out << "</g>\n</svg>\n";
  return out.str();
}

}  // namespace sphc::eval
