// A stacked-bar chart as a standalone SVG document, for `impasto bench`: one horizontal bar per label (a
// size, a style, a peer), split into its stages, so where the time goes is read at a glance.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace impasto {

struct ChartBar {
    std::string label;                                     // left of the bar
    std::vector<std::pair<std::string, double>> stages;    // (stage name, value), drawn left to right
};

// Each stage name keeps one colour in every bar; colours are handed out in the order stage names first
// appear, so charts whose bars list their stages in the same order colour them alike. Every segment is a
// <rect class="seg"> with a <title> tooltip "stage: value unit"; the legend lists each stage once; a linear
// axis with ticks is labelled with the unit; each bar's total is printed at its end.
// Throws impasto::Error when there are no bars, or a value is negative, infinite or NaN.
std::string stackedBarSvg(const std::string& title, const std::string& unit, const std::vector<ChartBar>& bars);

// Text made safe for SVG/XML content and attribute values: & < > " and ' become entities.
std::string escapeXml(const std::string& text);

}  // namespace impasto
