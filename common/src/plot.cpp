#include "semap/common/plot.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace semap {
namespace {

cv::Scalar bgr(std::uint32_t rgb) { return cv::Scalar(rgb & 0xFF, (rgb >> 8) & 0xFF, (rgb >> 16) & 0xFF); }

// A "nice" tick step (1, 2 or 5 times a power of ten) for about `count` ticks over `span`.
double tick_step(double span, int count) {
  const double raw = span / std::max(1, count), power = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (raw <= m * power) return m * power;
  return 10 * power;
}

std::string tick_text(double v, double step) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, step >= 1 ? "%.0f" : step >= 0.1 ? "%.1f" : "%.2f", v);
  return buffer;
}

Image to_image(const cv::Mat& mat) {
  Image image;
  image.width = mat.cols;
  image.height = mat.rows;
  image.rgb.resize(std::size_t(mat.cols) * std::size_t(mat.rows) * 3);
  for (int v = 0; v < mat.rows; ++v)
    for (int u = 0; u < mat.cols; ++u) {
      const auto& p = mat.at<cv::Vec3b>(v, u);
      std::uint8_t* out = &image.rgb[(std::size_t(v) * std::size_t(mat.cols) + std::size_t(u)) * 3];
      out[0] = p[2], out[1] = p[1], out[2] = p[0];
    }
  return image;
}

}  // namespace

std::uint32_t palette_colour(std::size_t index) {
  static const std::uint32_t colours[] = {0x0072B2, 0xD55E00, 0x009E73, 0xCC79A7, 0xE69F00, 0x56B4E9, 0xF0E442, 0x000000};
  return colours[index % 8];
}

Image line_chart(const Chart& chart, int width, int height) {
  cv::Mat mat(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 70, right = 20, top = 40, bottom = 55;
  const int pw = width - left - right, ph = height - top - bottom;
  const double xs = chart.x_max > chart.x_min ? chart.x_max - chart.x_min : 1, ys = chart.y_max > chart.y_min ? chart.y_max - chart.y_min : 1;
  auto to_px = [&](double x, double y) {
    return cv::Point(left + int(std::lround((x - chart.x_min) / xs * pw)), top + ph - int(std::lround((y - chart.y_min) / ys * ph)));
  };
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  const cv::Scalar black(0, 0, 0), grey(200, 200, 200);
  // Grid, ticks and their numbers.
  const double xstep = tick_step(xs, 8), ystep = tick_step(ys, 6);
  for (double x = std::ceil(chart.x_min / xstep) * xstep; x <= chart.x_max + 1e-9; x += xstep) {
    cv::line(mat, to_px(x, chart.y_min), to_px(x, chart.y_max), grey, 1);
    const std::string t = tick_text(x, xstep);
    cv::putText(mat, t, to_px(x, chart.y_min) + cv::Point(-4 * int(t.size()), 20), font, 0.45, black, 1, cv::LINE_AA);
  }
  for (double y = std::ceil(chart.y_min / ystep) * ystep; y <= chart.y_max + 1e-9; y += ystep) {
    cv::line(mat, to_px(chart.x_min, y), to_px(chart.x_max, y), grey, 1);
    const std::string t = tick_text(y, ystep);
    cv::putText(mat, t, to_px(chart.x_min, y) + cv::Point(-10 - 9 * int(t.size()), 5), font, 0.45, black, 1, cv::LINE_AA);
  }
  for (double y : chart.y_marks)
    for (int u = 0; u < pw; u += 12) cv::line(mat, cv::Point(left + u, to_px(0, y).y), cv::Point(left + std::min(pw, u + 6), to_px(0, y).y), black, 1);
  cv::rectangle(mat, cv::Point(left, top), cv::Point(left + pw, top + ph), black, 1);
  cv::putText(mat, chart.title, cv::Point(left, top - 14), font, 0.6, black, 1, cv::LINE_AA);
  cv::putText(mat, chart.x_label, cv::Point(left + pw / 2 - 4 * int(chart.x_label.size()), height - 12), font, 0.5, black, 1, cv::LINE_AA);
  cv::Mat label(24, std::max(1, ph), CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(label, chart.y_label, cv::Point(std::max(0, ph / 2 - 4 * int(chart.y_label.size())), 17), font, 0.5, black, 1, cv::LINE_AA);
  cv::Mat turned;
  cv::rotate(label, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
  turned.copyTo(mat(cv::Rect(4, top, turned.cols, turned.rows)));
  // The curves, clipped to the plot.
  cv::Mat plot = mat(cv::Rect(left, top, pw + 1, ph + 1));
  for (const auto& c : chart.curves) {
    std::vector<cv::Point> points;
    for (std::size_t i = 0; i < c.x.size() && i < c.y.size(); ++i) points.push_back(to_px(c.x[i], c.y[i]) - cv::Point(left, top));
    if (points.size() >= 2) cv::polylines(plot, points, false, bgr(c.rgb), c.thickness, cv::LINE_AA);
    else if (points.size() == 1) cv::circle(plot, points[0], c.thickness + 1, bgr(c.rgb), cv::FILLED);
  }
  // The legend, bottom right inside the plot (rising curves leave it free).
  int labelled = 0, row = 0, widest = 0, baseline = 0;
  for (const auto& c : chart.curves)
    if (!c.label.empty()) ++labelled, widest = std::max(widest, cv::getTextSize(c.label, font, 0.45, 1, &baseline).width);
  for (const auto& c : chart.curves) {
    if (c.label.empty()) continue;
    const cv::Point at(left + pw - widest - 44, top + ph - 12 - 20 * (labelled - 1 - row++));
    cv::line(mat, at + cv::Point(0, -4), at + cv::Point(24, -4), bgr(c.rgb), 3, cv::LINE_AA);
    cv::putText(mat, c.label, at + cv::Point(32, 0), font, 0.45, black, 1, cv::LINE_AA);
  }
  return to_image(mat);
}

Image side_by_side(const std::vector<Image>& panels) {
  int width = 0, height = 0;
  for (const auto& p : panels) width += p.width, height = std::max(height, p.height);
  Image out = blank_image(width, height);
  int offset = 0;
  for (const auto& p : panels) {
    for (int v = 0; v < p.height; ++v)
      std::copy_n(&p.rgb[std::size_t(v) * std::size_t(p.width) * 3], std::size_t(p.width) * 3,
                  &out.rgb[(std::size_t(v) * std::size_t(width) + std::size_t(offset)) * 3]);
    offset += p.width;
  }
  return out;
}

}  // namespace semap
