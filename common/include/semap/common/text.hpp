#pragma once
// Small text helpers shared by readers of delimited attributes.
#include <string>
#include <vector>

namespace semap {

// The parts of `text` between `separator`s, empty parts included ("a,,b" has three; "" has one).
inline std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t at; (at = text.find(separator, start)) != std::string::npos; start = at + 1) parts.push_back(text.substr(start, at - start));
  parts.push_back(text.substr(start));
  return parts;
}

}  // namespace semap
