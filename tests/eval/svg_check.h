// Parses an SVG document with the pugixml OpenImageIO bundles and counts what a chart needs.
#pragma once

#include <OpenImageIO/detail/pugixml/pugixml.hpp>
#include <string>

namespace sphc::test {

struct SvgCounts {
  bool parsed = false;
  std::string parse_error;
  int charts = 0, curves = 0, polylines = 0, legend_entries = 0, pareto_fronts = 0, axis_labels = 0;
  std::string text;  // all text content, space separated
};

inline void count_svg(const OIIO::pugi::xml_node& node, SvgCounts* c) {
  const std::string name = node.name(), cls = node.attribute("class").value();
  if (name == "g" && cls == "chart") ++c->charts;
  if (name == "g" && cls == "curve") ++c->curves;
  if (name == "g" && cls == "pareto-front") ++c->pareto_fronts;
  if (name == "polyline") ++c->polylines;
  if (name == "text" && cls == "axis-label") ++c->axis_labels;
  if (name == "text" && std::string(node.parent().attribute("class").value()) == "legend") ++c->legend_entries;
  if (node.type() == OIIO::pugi::node_pcdata) c->text += std::string(node.value()) + " ";
  for (auto child : node.children()) count_svg(child, c);
}

inline SvgCounts parse_svg(const std::string& svg) {
  SvgCounts c;
  OIIO::pugi::xml_document doc;
  const auto result = doc.load_string(svg.c_str());
  c.parsed = static_cast<bool>(result) && std::string(doc.document_element().name()) == "svg";
  c.parse_error = result.description();
  if (c.parsed) count_svg(doc.document_element(), &c);
  return c;
}

}  // namespace sphc::test
