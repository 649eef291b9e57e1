#include "semap/common/pcd_io.hpp"

extern "C" {
#include <lzf.h>
}

#include <algorithm>
#include <charconv>
#include <optional>
#include <functional>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "semap/common/atomic_file.hpp"
#include "semap/common/error.hpp"
#include "semap/common/memory.hpp"

namespace semap {
namespace {

// Upper bounds that keep a lying header from making us allocate absurd amounts.
constexpr std::uint64_t kMaxFields = 1024;
constexpr std::uint64_t kMaxCount = 1 << 16;
// The longest LZF back reference, 3 bytes, copies 264: no stream decodes to more than 88 times
// its size (plus a literal byte or so).
constexpr std::uint64_t kMaxLzfRatio = 88;

struct Field {
  std::string name;
  std::uint32_t size = 4;
  char type = 'F';
  std::uint32_t count = 1;
  std::uint64_t offset = 0;  // byte offset inside one point (binary layout)
};

struct Header {
  std::vector<Field> fields;
  std::uint64_t width = 0, height = 1, points = 0, point_step = 0;
  std::string data;
  float viewpoint[7] = {0, 0, 0, 1, 0, 0, 0};
  std::size_t data_offset = 0;
};

// a * b, or an InputError when it does not fit in 64 bits (a header's sizes multiplied).
std::uint64_t checked_product(const std::string& file, std::uint64_t a, std::uint64_t b, const std::string& what) {
  std::uint64_t product = 0;
  if (__builtin_mul_overflow(a, b, &product)) throw InputError(file, "header " + what + " is too large (" + std::to_string(a) + " x " + std::to_string(b) + ")");
  return product;
}

// The size an LZF stream decodes to, walking its control bytes without writing anything, or
// nullopt when it is not a valid stream (a back reference before its start, cut short): a
// header's claimed size is checked against this before anything is allocated.
std::optional<std::uint64_t> lzf_decoded_size(const unsigned char* in, std::uint64_t size) {
  std::uint64_t i = 0, out = 0;
  while (i < size) {
    const unsigned ctrl = in[i++];
    if (ctrl < 32) {  // a literal run of ctrl + 1 bytes
      if (size - i < ctrl + 1) return std::nullopt;
      i += ctrl + 1;
      out += ctrl + 1;
      continue;
    }
    std::uint64_t length = ctrl >> 5;
    std::uint64_t back = std::uint64_t(ctrl & 31) << 8;
    if (length == 7) {
      if (i >= size) return std::nullopt;
      length += in[i++];
    }
    if (i >= size) return std::nullopt;
    back += in[i++];
    if (back + 1 > out) return std::nullopt;
    out += length + 2;
  }
  return out;
}

std::vector<std::string> split_words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

std::uint64_t parse_count(const std::string& file, const std::string& key, const std::string& text) {
  std::uint64_t value = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), value);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size())
    throw InputError(file, "header " + key + " has a non-integer value '" + text + "'");
  return value;
}

Header parse_header(const std::string& file, const std::string& bytes) {
  Header h;
  std::vector<std::uint64_t> sizes, counts;
  std::vector<std::string> types;
  bool have_points = false, have_width = false;
  std::size_t pos = 0;
  while (true) {
    if (pos >= bytes.size()) throw InputError(file, "not a PCD file (no DATA line in the header)");
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) end = bytes.size();
    if (end - pos > 65536) throw InputError(file, "not a PCD file (header line too long)");
    std::string line = bytes.substr(pos, end - pos);
    pos = std::min(end + 1, bytes.size());
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const auto words = split_words(line);
    if (words.empty()) continue;
    const std::string& key = words[0];
    const std::vector<std::string> values(words.begin() + 1, words.end());
    if (key == "VERSION") continue;
    if (key == "FIELDS" || key == "COLUMNS") {
      if (values.empty() || values.size() > kMaxFields) throw InputError(file, "header FIELDS has " + std::to_string(values.size()) + " entries");
      h.fields.clear();
      for (const auto& v : values) {
        // PCL's "_" padding fields may repeat; a named field twice leaves which one is meant open
        if (v != "_" && std::any_of(h.fields.begin(), h.fields.end(), [&](const Field& f) { return f.name == v; }))
          throw InputError(file, "header FIELDS names " + v + " twice");
        h.fields.push_back(Field{v});
      }
    } else if (key == "SIZE") {
      for (const auto& v : values) sizes.push_back(parse_count(file, key, v));
    } else if (key == "TYPE") {
      types = values;
    } else if (key == "COUNT") {
      for (const auto& v : values) counts.push_back(parse_count(file, key, v));
    } else if (key == "WIDTH") {
      if (values.size() != 1) throw InputError(file, "header WIDTH needs one value");
      h.width = parse_count(file, key, values[0]);
      have_width = true;
    } else if (key == "HEIGHT") {
      if (values.size() != 1) throw InputError(file, "header HEIGHT needs one value");
      h.height = parse_count(file, key, values[0]);
    } else if (key == "POINTS") {
      if (values.size() != 1) throw InputError(file, "header POINTS needs one value");
      h.points = parse_count(file, key, values[0]);
      have_points = true;
    } else if (key == "VIEWPOINT") {
      if (values.size() != 7) throw InputError(file, "header VIEWPOINT needs 7 values");
      for (int i = 0; i < 7; ++i) {
        const auto r = std::from_chars(values[i].data(), values[i].data() + values[i].size(), h.viewpoint[i]);
        if (r.ec != std::errc() || !std::isfinite(h.viewpoint[i])) throw InputError(file, "header VIEWPOINT has a bad number '" + values[i] + "'");
      }
      // the sensor's orientation: a rotation, so a unit quaternion (PCL writes 1 0 0 0)
      const double norm = std::sqrt(double(h.viewpoint[3]) * h.viewpoint[3] + double(h.viewpoint[4]) * h.viewpoint[4] +
                                    double(h.viewpoint[5]) * h.viewpoint[5] + double(h.viewpoint[6]) * h.viewpoint[6]);
      if (std::abs(norm - 1.0) > 0.01)
        throw InputError(file, "header VIEWPOINT's orientation " + values[3] + " " + values[4] + " " + values[5] + " " + values[6] +
                                   " is not a unit quaternion (norm " + std::to_string(norm) + ")");
    } else if (key == "DATA") {
      if (values.size() != 1) throw InputError(file, "header DATA needs one value");
      h.data = values[0];
      h.data_offset = pos;
      break;
    } else {
      throw InputError(file, "not a PCD file (unknown header line '" + key + "')");
    }
  }

  const std::size_t n = h.fields.size();
  if (n == 0) throw InputError(file, "header has no FIELDS");
  if (sizes.size() != n) throw InputError(file, "header SIZE has " + std::to_string(sizes.size()) + " entries for " + std::to_string(n) + " fields");
  if (types.size() != n) throw InputError(file, "header TYPE has " + std::to_string(types.size()) + " entries for " + std::to_string(n) + " fields");
  if (counts.empty()) counts.assign(n, 1);
  if (counts.size() != n) throw InputError(file, "header COUNT has " + std::to_string(counts.size()) + " entries for " + std::to_string(n) + " fields");
  std::uint64_t offset = 0;
  for (std::size_t i = 0; i < n; ++i) {
    Field& f = h.fields[i];
    if (types[i].size() != 1 || std::string("IUF").find(types[i][0]) == std::string::npos)
      throw InputError(file, "field " + f.name + " has unknown TYPE '" + types[i] + "'");
    f.type = types[i][0];
    if (!(sizes[i] == 1 || sizes[i] == 2 || sizes[i] == 4 || sizes[i] == 8) || (f.type == 'F' && sizes[i] < 4))
      throw InputError(file, "field " + f.name + " has invalid SIZE " + std::to_string(sizes[i]) + " for TYPE " + types[i]);
    if (counts[i] == 0 || counts[i] > kMaxCount) throw InputError(file, "field " + f.name + " has invalid COUNT " + std::to_string(counts[i]));
    f.size = std::uint32_t(sizes[i]);
    f.count = std::uint32_t(counts[i]);
    f.offset = offset;
    offset += std::uint64_t(f.size) * f.count;  // at most 1024 fields of 8 x 65536 bytes: no overflow
  }
  h.point_step = offset;
  if (!have_width) throw InputError(file, "header has no WIDTH");
  if (h.width == 0 && h.height != 0 && h.points != 0) throw InputError(file, "header WIDTH is 0");
  if (h.height == 0 && h.width != 0) throw InputError(file, "header HEIGHT is 0");
  if (h.width > std::numeric_limits<std::uint32_t>::max() || h.height > std::numeric_limits<std::uint32_t>::max())
    throw InputError(file, "header WIDTH or HEIGHT too large");
  const std::uint64_t grid = checked_product(file, h.width, h.height, "WIDTH x HEIGHT");
  if (!have_points) h.points = grid;
  if (h.points != grid)
    throw InputError(file, "header POINTS " + std::to_string(h.points) + " differs from WIDTH x HEIGHT = " + std::to_string(grid));
  checked_product(file, h.points, h.point_step, "POINTS x the point's bytes");
  if (h.data != "ascii" && h.data != "binary" && h.data != "binary_compressed")
    throw InputError(file, "unknown DATA format '" + h.data + "'");
  return h;
}

int field_index(const Header& h, const std::string& name) {
  for (std::size_t i = 0; i < h.fields.size(); ++i)
    if (h.fields[i].name == name) return int(i);
  return -1;
}

// Raw bytes of one field of one point, as a number (integers exactly, floats widened).
double as_number(const char* p, const Field& f) {
  switch (f.type) {
    case 'F': {
      if (f.size == 4) { float v; std::memcpy(&v, p, 4); return v; }
      double v; std::memcpy(&v, p, 8); return v;
    }
    case 'U': {
      std::uint64_t v = 0; std::memcpy(&v, p, f.size); return double(v);
    }
    default: {
      std::int64_t v = 0; std::memcpy(&v, p, f.size);
      const int shift = 64 - 8 * int(f.size);
      return double((v << shift) >> shift);  // sign-extend
    }
  }
}

std::uint32_t as_bits32(const char* p, const Field& f) {
  std::uint32_t v = 0;
  std::memcpy(&v, p, std::min<std::uint32_t>(f.size, 4));
  return v;
}

// Accessor over the decoded data: binary (point-interleaved) or compressed (field-major).
struct Layout {
  const char* data;
  const Header& h;
  bool field_major;
  const char* at(std::uint64_t point, const Field& f) const {
    if (!field_major) return data + point * h.point_step + f.offset;
    return data + f.offset * h.points + point * std::uint64_t(f.size) * f.count;
  }
};

// ASCII text to the same point-interleaved binary layout, so one decoder serves all three.
std::string ascii_to_binary(const std::string& file, const Header& h, const std::string& bytes) {
  std::uint64_t values_per_point = 0;
  for (const auto& f : h.fields) values_per_point += f.count;
  const std::uint64_t available = bytes.size() - h.data_offset;
  // each value takes at least 1 byte and a separator (the last one's may be the file's end)
  if (h.points > 0 && available + 1 < checked_product(file, h.points, 2 * values_per_point, "POINTS x values"))
    throw InputError(file, "truncated: header declares " + std::to_string(h.points) + " points but the ASCII data is only " +
                               std::to_string(available) + " bytes");
  std::string out(h.points * h.point_step, '\0');  // at most 4 times the text: 8-byte values from 2 characters
  const char* p = bytes.data() + h.data_offset;
  const char* end = bytes.data() + bytes.size();
  auto skip_space = [&] { while (p < end && (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')) ++p; };
  for (std::uint64_t i = 0; i < h.points; ++i) {
    char* dst = out.data() + i * h.point_step;
    for (const auto& f : h.fields) {
      for (std::uint32_t c = 0; c < f.count; ++c, dst += f.size) {
        skip_space();
        if (p >= end) throw InputError(file, "truncated: ASCII data ends at point " + std::to_string(i) + " of " + std::to_string(h.points));
        const char* token_end = p;
        while (token_end < end && !(*token_end == ' ' || *token_end == '\t' || *token_end == '\n' || *token_end == '\r')) ++token_end;
        std::from_chars_result r{};
        if (f.type == 'F' && f.size == 4) { float v; r = std::from_chars(p, token_end, v); std::memcpy(dst, &v, 4); }
        else if (f.type == 'F') { double v; r = std::from_chars(p, token_end, v); std::memcpy(dst, &v, 8); }
        else if (f.type == 'U') { std::uint64_t v; r = std::from_chars(p, token_end, v); std::memcpy(dst, &v, f.size); }
        else { std::int64_t v; r = std::from_chars(p, token_end, v); std::memcpy(dst, &v, f.size); }
        if (r.ec != std::errc() || r.ptr != token_end)
          throw InputError(file, "bad value '" + std::string(p, std::min<std::size_t>(token_end - p, 32)) + "' for field " + f.name + " of point " + std::to_string(i));
        p = token_end;
      }
    }
  }
  return out;
}

}  // namespace

PcdFormat parse_pcd_format(const std::string& name) {
  if (name == "ascii") return PcdFormat::Ascii;
  if (name == "binary") return PcdFormat::Binary;
  if (name == "binary_compressed") return PcdFormat::BinaryCompressed;
  throw InternalError("unknown PCD format " + name);
}

PointCloud read_pcd(const std::filesystem::path& path) {
  const std::string file = path.string();
  const std::string bytes = read_file(path);
  const Header h = parse_header(file, bytes);

  std::string decoded;
  const char* data = nullptr;
  bool field_major = false;
  const std::uint64_t data_size = h.points * h.point_step;
  const std::uint64_t available = bytes.size() - h.data_offset;
  if (h.data == "binary") {
    if (available < data_size)
      throw InputError(file, "truncated: header declares " + std::to_string(h.points) + " points (" + std::to_string(data_size) +
                                 " bytes) but only " + std::to_string(available) + " bytes follow");
    data = bytes.data() + h.data_offset;
  } else if (h.data == "binary_compressed") {
    if (available < 8) throw InputError(file, "truncated: binary_compressed data has no size words");
    std::uint32_t compressed = 0, uncompressed = 0;
    std::memcpy(&compressed, bytes.data() + h.data_offset, 4);
    std::memcpy(&uncompressed, bytes.data() + h.data_offset + 4, 4);
    if (std::uint64_t(uncompressed) != data_size)
      throw InputError(file, "binary_compressed data holds " + std::to_string(uncompressed) + " bytes but the header declares " +
                                 std::to_string(h.points) + " points of " + std::to_string(h.point_step) + " bytes");
    if (compressed > available - 8)
      throw InputError(file, "truncated: compressed data is " + std::to_string(available - 8) + " of " + std::to_string(compressed) + " bytes");
    if (data_size > std::uint64_t(compressed) * kMaxLzfRatio + 1024)
      throw InputError(file, "binary_compressed sizes are inconsistent (" + std::to_string(compressed) + " bytes cannot expand to " +
                                 std::to_string(data_size) + ")");
    // What the stream really decodes to, before the buffer it claims is allocated.
    const auto decodes_to = lzf_decoded_size(reinterpret_cast<const unsigned char*>(bytes.data() + h.data_offset + 8), compressed);
    if (!decodes_to) throw InputError(file, "corrupt binary_compressed data (not an LZF stream)");
    if (*decodes_to != data_size)
      throw InputError(file, "corrupt binary_compressed data: it decodes to " + std::to_string(*decodes_to) + " bytes, the header declares " +
                                 std::to_string(data_size));
    require_memory(data_size + h.points * sizeof(float) * 8, file, "decoding " + std::to_string(h.points) + " points",
                   "the file is larger than this machine can read");
    decoded.resize(data_size);
    if (data_size > 0) {
      const unsigned int got = lzf_decompress(bytes.data() + h.data_offset + 8, compressed, decoded.data(), unsigned(data_size));
      if (got != data_size) throw InputError(file, "corrupt binary_compressed data (LZF decoding failed)");
    }
    data = decoded.data();
    field_major = true;
  } else {
    decoded = ascii_to_binary(file, h, bytes);
    data = decoded.data();
  }

  const int ix = field_index(h, "x"), iy = field_index(h, "y"), iz = field_index(h, "z");
  if (ix < 0 || iy < 0 || iz < 0) throw InputError(file, "no x, y, z fields");
  for (int i : {ix, iy, iz})
    if (h.fields[i].type != 'F') throw InputError(file, "field " + h.fields[i].name + " is not floating point");
  int irgb = field_index(h, "rgb");
  if (irgb < 0) irgb = field_index(h, "rgba");
  const int inx = field_index(h, "normal_x"), iny = field_index(h, "normal_y"), inz = field_index(h, "normal_z");
  const bool have_normals = inx >= 0 && iny >= 0 && inz >= 0;
  const int icurv = field_index(h, "curvature");
  const int ilabel = field_index(h, "label");
  const int iflags = field_index(h, "flags");
  const int icount = field_index(h, "point_count");
  if (irgb >= 0 && h.fields[irgb].size != 4) throw InputError(file, "field " + h.fields[irgb].name + " must have SIZE 4");
  if (ilabel >= 0 && (h.fields[ilabel].type == 'F' || h.fields[ilabel].size > 4)) throw InputError(file, "field label must be an integer of at most 4 bytes");

  const Layout layout{data, h, field_major};
  PointCloud cloud;
  cloud.width = std::uint32_t(h.width);
  cloud.height = std::uint32_t(h.height);
  cloud.sensor_origin = Eigen::Vector3f(h.viewpoint[0], h.viewpoint[1], h.viewpoint[2]);
  cloud.sensor_orientation = Eigen::Quaternionf(h.viewpoint[3], h.viewpoint[4], h.viewpoint[5], h.viewpoint[6]);
  const std::size_t n = std::size_t(h.points);
  cloud.points.resize(n);
  if (irgb >= 0) cloud.rgb.resize(n);
  if (have_normals) cloud.normals.resize(n);
  if (icurv >= 0) cloud.curvature.resize(n);
  if (ilabel >= 0) cloud.labels.resize(n);
  if (iflags >= 0 && h.fields[iflags].type != 'F') cloud.flags.resize(n);
  if (icount >= 0 && h.fields[icount].type != 'F') cloud.counts.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    cloud.points[i] = Eigen::Vector3f(float(as_number(layout.at(i, h.fields[ix]), h.fields[ix])),
                                      float(as_number(layout.at(i, h.fields[iy]), h.fields[iy])),
                                      float(as_number(layout.at(i, h.fields[iz]), h.fields[iz])));
    if (irgb >= 0) cloud.rgb[i] = as_bits32(layout.at(i, h.fields[irgb]), h.fields[irgb]) & 0xFFFFFFu;
    if (have_normals)
      cloud.normals[i] = Eigen::Vector3f(float(as_number(layout.at(i, h.fields[inx]), h.fields[inx])),
                                         float(as_number(layout.at(i, h.fields[iny]), h.fields[iny])),
                                         float(as_number(layout.at(i, h.fields[inz]), h.fields[inz])));
    if (icurv >= 0) cloud.curvature[i] = float(as_number(layout.at(i, h.fields[icurv]), h.fields[icurv]));
    if (ilabel >= 0) cloud.labels[i] = std::uint32_t(as_number(layout.at(i, h.fields[ilabel]), h.fields[ilabel]));
    if (!cloud.flags.empty()) cloud.flags[i] = std::uint32_t(as_number(layout.at(i, h.fields[iflags]), h.fields[iflags]));
    if (!cloud.counts.empty()) cloud.counts[i] = std::uint32_t(as_number(layout.at(i, h.fields[icount]), h.fields[icount]));
  }
  return cloud;
}

namespace {

std::string format_float(float v) {
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, r.ptr);
}

// One output column: name, PCD type letter and a getter of its 4 bytes for point i.
struct Column {
  std::string name;
  char type;
  std::function<std::uint32_t(std::size_t)> bits;
};

std::uint32_t float_bits(float v) {
  std::uint32_t b;
  std::memcpy(&b, &v, 4);
  return b;
}

}  // namespace

std::string encode_pcd(const PointCloud& cloud, PcdFormat format) {
  cloud.check_consistent();
  const std::size_t n = cloud.size();
  std::vector<Column> columns = {
      {"x", 'F', [&](std::size_t i) { return float_bits(cloud.points[i].x()); }},
      {"y", 'F', [&](std::size_t i) { return float_bits(cloud.points[i].y()); }},
      {"z", 'F', [&](std::size_t i) { return float_bits(cloud.points[i].z()); }}};
  // rgb as PCL stores it: the packed integer's bits in a float field.
  if (cloud.has_rgb()) columns.push_back({"rgb", 'F', [&](std::size_t i) { return cloud.rgb[i]; }});
  if (cloud.has_normals()) {
    columns.push_back({"normal_x", 'F', [&](std::size_t i) { return float_bits(cloud.normals[i].x()); }});
    columns.push_back({"normal_y", 'F', [&](std::size_t i) { return float_bits(cloud.normals[i].y()); }});
    columns.push_back({"normal_z", 'F', [&](std::size_t i) { return float_bits(cloud.normals[i].z()); }});
  }
  if (!cloud.curvature.empty()) columns.push_back({"curvature", 'F', [&](std::size_t i) { return float_bits(cloud.curvature[i]); }});
  if (cloud.has_labels()) columns.push_back({"label", 'U', [&](std::size_t i) { return cloud.labels[i]; }});
  if (!cloud.flags.empty()) columns.push_back({"flags", 'U', [&](std::size_t i) { return cloud.flags[i]; }});
  if (!cloud.counts.empty()) columns.push_back({"point_count", 'U', [&](std::size_t i) { return cloud.counts[i]; }});

  const bool organized = cloud.height > 1 && std::size_t(cloud.width) * cloud.height == n;
  std::string header = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS";
  for (const auto& c : columns) header += " " + c.name;
  header += "\nSIZE";
  for (std::size_t c = 0; c < columns.size(); ++c) header += " 4";
  header += "\nTYPE";
  for (const auto& c : columns) header += std::string(" ") + c.type;
  header += "\nCOUNT";
  for (std::size_t c = 0; c < columns.size(); ++c) header += " 1";
  header += "\nWIDTH " + std::to_string(organized ? cloud.width : n) + "\nHEIGHT " + std::to_string(organized ? cloud.height : 1);
  const auto& o = cloud.sensor_origin;
  const auto& q = cloud.sensor_orientation;
  header += "\nVIEWPOINT " + format_float(o.x()) + " " + format_float(o.y()) + " " + format_float(o.z()) + " " +
            format_float(q.w()) + " " + format_float(q.x()) + " " + format_float(q.y()) + " " + format_float(q.z());
  header += "\nPOINTS " + std::to_string(n) + "\nDATA ";

  std::string out;
  if (format == PcdFormat::Ascii) {
    out = header + "ascii\n";
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t c = 0; c < columns.size(); ++c) {
        const std::uint32_t b = columns[c].bits(i);
        if (columns[c].type == 'U') {
          out += std::to_string(b);
        } else {
          float v;
          std::memcpy(&v, &b, 4);
          out += format_float(v);
        }
        out += c + 1 < columns.size() ? ' ' : '\n';
      }
    }
    return out;
  }
  const std::size_t step = 4 * columns.size();
  std::string raw(n * step, '\0');
  for (std::size_t c = 0; c < columns.size(); ++c) {
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t b = columns[c].bits(i);
      // binary: point-interleaved; binary_compressed: field-major, as PCL lays it out
      const std::size_t at = format == PcdFormat::Binary ? i * step + 4 * c : (c * n + i) * 4;
      std::memcpy(raw.data() + at, &b, 4);
    }
  }
  if (format == PcdFormat::Binary) return header + "binary\n" + raw;

  std::string compressed(raw.size() + raw.size() / 16 + 64, '\0');
  unsigned int size = 0;
  if (!raw.empty()) {
    size = lzf_compress(raw.data(), unsigned(raw.size()), compressed.data(), unsigned(compressed.size()));
    if (size == 0) throw InternalError("LZF compression failed");
  }
  const std::uint32_t sizes[2] = {size, std::uint32_t(raw.size())};
  out = header + "binary_compressed\n";
  out.append(reinterpret_cast<const char*>(sizes), 8);
  out.append(compressed.data(), size);
  return out;
}

}  // namespace semap
