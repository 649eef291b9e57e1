#pragma once
// Colour images (RGB, 8 bits, row-major) and their PNG encoding: the one place semap talks to
// an image codec.
#include <cstdint>
#include <string>
#include <vector>

namespace semap {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // width * height * 3
  const std::uint8_t* at(int u, int v) const { return &rgb[(std::size_t(v) * width + u) * 3]; }
};

std::vector<std::uint8_t> encode_png(const Image& image);  // thread-safe

// Drawing for the stages' pictures, in pixel coordinates (u right, v down), colours 0xRRGGBB;
// what falls outside the image is clipped.
Image blank_image(int width, int height, std::uint32_t rgb = 0xFFFFFF);
void draw_dot(Image& image, double u, double v, int size, std::uint32_t rgb);  // a size x size square
void draw_line(Image& image, double u0, double v0, double u1, double v1, std::uint32_t rgb, int thickness = 1);
void draw_circle(Image& image, double u, double v, double radius, std::uint32_t rgb, int thickness = 1);
// True for a PNG of 8-bit RGB (what encode_png writes), with its size from the header alone.
bool png_rgb8_size(const std::vector<std::uint8_t>& png, int& width, int& height);
// InputError naming `origin` (file and object) when the bytes are not a readable image.
Image decode_png(const std::vector<std::uint8_t>& png, const std::string& origin);

}  // namespace semap
