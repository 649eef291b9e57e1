#include "semap/common/image.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "semap/common/error.hpp"
#include "semap/common/memory.hpp"

namespace semap {

std::vector<std::uint8_t> encode_png(const Image& image) {
  if (image.rgb.size() != std::size_t(image.width) * image.height * 3) throw InternalError("image size does not match its pixels");
  const cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<std::uint8_t> png;
  if (!cv::imencode(".png", bgr, png)) throw InternalError("PNG encoding failed");
  return png;
}

namespace {

cv::Mat view_of(Image& image) { return cv::Mat(image.height, image.width, CV_8UC3, image.rgb.data()); }
cv::Scalar colour(std::uint32_t rgb) { return cv::Scalar((rgb >> 16) & 255, (rgb >> 8) & 255, rgb & 255); }  // the buffer is RGB
cv::Point at(double u, double v) { return cv::Point(int(std::lround(u)), int(std::lround(v))); }

}  // namespace

Image blank_image(int width, int height, std::uint32_t rgb) {
  Image image{width, height, {}};
  image.rgb.resize(std::size_t(width) * height * 3);
  for (std::size_t i = 0; i < image.rgb.size(); i += 3)
    image.rgb[i] = std::uint8_t(rgb >> 16), image.rgb[i + 1] = std::uint8_t(rgb >> 8), image.rgb[i + 2] = std::uint8_t(rgb);
  return image;
}

void draw_dot(Image& image, double u, double v, int size, std::uint32_t rgb) {
  cv::Mat m = view_of(image);
  const cv::Point c = at(u, v);
  cv::rectangle(m, cv::Point(c.x - size / 2, c.y - size / 2), cv::Point(c.x - size / 2 + size - 1, c.y - size / 2 + size - 1), colour(rgb), cv::FILLED);
}

void draw_line(Image& image, double u0, double v0, double u1, double v1, std::uint32_t rgb, int thickness) {
  cv::Mat m = view_of(image);
  cv::line(m, at(u0, v0), at(u1, v1), colour(rgb), thickness);
}

void draw_circle(Image& image, double u, double v, double radius, std::uint32_t rgb, int thickness) {
  cv::Mat m = view_of(image);
  cv::circle(m, at(u, v), int(std::lround(radius)), colour(rgb), thickness);
}

namespace {

// The width and height a PNG's IHDR chunk claims (signature, length, "IHDR", then both
// big-endian), and its bit depth and colour type; nullopt when it is no PNG header.
struct PngHeader {
  std::uint32_t width, height;
  std::uint8_t bit_depth, colour_type;
};
std::optional<PngHeader> png_header(const std::vector<std::uint8_t>& png) {
  static const std::uint8_t signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (png.size() < 33 || !std::equal(signature, signature + 8, png.begin()) || std::string(png.begin() + 12, png.begin() + 16) != "IHDR")
    return std::nullopt;
  auto be32 = [&](std::size_t at) { return std::uint32_t(png[at]) << 24 | std::uint32_t(png[at + 1]) << 16 | std::uint32_t(png[at + 2]) << 8 | png[at + 3]; };
  return PngHeader{be32(16), be32(20), png[24], png[25]};
}

}  // namespace

bool png_rgb8_size(const std::vector<std::uint8_t>& png, int& width, int& height) {
  const auto h = png_header(png);
  if (!h || h->bit_depth != 8 || h->colour_type != 2 || h->width == 0 || h->height == 0 || h->width > 100000 || h->height > 100000)
    return false;
  width = int(h->width);
  height = int(h->height);
  return true;
}

Image decode_png(const std::vector<std::uint8_t>& png, const std::string& origin) {
  // A PNG of a few bytes can claim 30000 x 30000 pixels, which OpenCV allocates before it finds
  // the data missing: the size its header claims is checked first. 2^28 pixels (268 MP) is past
  // every camera a robot carries (OpenCV's own limit is a gigapixel); a tall screenshot is not.
  if (const auto header = png_header(png)) {
    const std::uint64_t w = header->width, h = header->height;
    if (w * h > (std::uint64_t(1) << 28))
      throw InputError(origin, "a PNG image of " + std::to_string(w) + " x " + std::to_string(h) + " pixels (268 million at most)");
    require_memory(w * h * 6, origin, "decoding a PNG image of " + std::to_string(w) + " x " + std::to_string(h) + " pixels", "the image is too large");
  }
  cv::Mat bgr;
  try {
    bgr = cv::imdecode(png, cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    bgr.release();
  }
  if (bgr.empty()) throw InputError(origin, "not a readable PNG image");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  Image image;
  image.width = rgb.cols;
  image.height = rgb.rows;
  image.rgb.assign(rgb.data, rgb.data + rgb.total() * 3);
  return image;
}

}  // namespace semap
