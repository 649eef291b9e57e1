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
// InputError naming `origin` (file and object) when the bytes are not a readable image.
Image decode_png(const std::vector<std::uint8_t>& png, const std::string& origin);

}  // namespace semap
