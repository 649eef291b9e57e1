#include "semap/common/image.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "semap/common/error.hpp"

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

Image decode_png(const std::vector<std::uint8_t>& png, const std::string& origin) {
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
