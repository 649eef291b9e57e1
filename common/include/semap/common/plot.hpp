#pragma once
// Line charts for the stages' and the report's pictures: axes with ticks, labels with units,
// a legend; colours from the Okabe-Ito palette (colour-blind safe).
#include <cstdint>
#include <string>
#include <vector>

#include "semap/common/image.hpp"

namespace semap {

// Okabe-Ito: blue, vermilion, bluish green, reddish purple, orange, sky blue, yellow, black.
std::uint32_t palette_colour(std::size_t index);

struct Curve {
  std::string label;  // empty: not in the legend
  std::uint32_t rgb = 0;
  std::vector<double> x, y;
  int thickness = 2;
};

struct Chart {
  std::string title, x_label, y_label;  // labels with their units, "distance driven (m)"
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;
  std::vector<Curve> curves;
  std::vector<double> y_marks;  // dashed horizontal lines (a target)
};

Image line_chart(const Chart& chart, int width, int height);

// Charts side by side in one picture.
Image side_by_side(const std::vector<Image>& panels);

}  // namespace semap
