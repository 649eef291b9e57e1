// The record structure of a ROS 1 bag, checked before rosbag reads it. ROS's own header parser
// (ros::Header::parse in Debian's libcpp_common) trusts a field's length and reads past its
// buffer when a bag is corrupt (fuzz_bag found it: docs/hardening.md), so every record's header
// fields, every length and every offset rosbag will follow is checked against the file here.
//
// Format 2.0 (the ROS wiki's Bags/Format/2.0): "#ROSBAG V2.0\n", then records of
//   <header_len u32> <fields: <field_len u32> name=value ...> <data_len u32> <data>
// Ops: 0x03 bag header (index_pos u64), 0x05 chunk (compression, size; its data holds records),
// 0x07 connection (its data is a header too), 0x02 message data, 0x04 index data (offsets into
// a chunk's records), 0x06 chunk info (chunk_pos u64).
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "bag_import.hpp"
#include "semap/common/error.hpp"
#include "semap/common/memory.hpp"

namespace semap::bag {
namespace {

using Fields = std::map<std::string, std::string>;

std::uint32_t u32(const char* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);  // bags are little-endian, as every machine semap runs on
  return v;
}
std::uint64_t u64(const char* p) {
  std::uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}

// The fields of one record header; "" in `why` when they are sound.
Fields parse_fields(const char* header, std::uint64_t length, std::string& why) {
  Fields fields;
  for (std::uint64_t at = 0; at < length;) {
    if (length - at < 4) return why = "a header field's length is cut off", fields;
    const std::uint32_t field = u32(header + at);
    at += 4;
    if (field > length - at)
      return why = "a header field of " + std::to_string(field) + " bytes runs past its header", fields;
    const std::string text(header + at, field);
    const auto eq = text.find('=');
    if (eq == std::string::npos) return why = "a header field without '='", fields;
    fields[text.substr(0, eq)] = text.substr(eq + 1);
    at += field;
  }
  return fields;
}

// One record at `at` of `size` bytes of `bytes`: its fields and where its data lies.
struct Record {
  Fields fields;
  std::uint64_t data = 0, data_length = 0, end = 0;
  int op = -1;
};

bool read_record(const char* bytes, std::uint64_t size, std::uint64_t at, Record& record, std::string& why) {
  if (size - at < 4) return why = "a record's header length is cut off", false;
  const std::uint32_t header = u32(bytes + at);
  if (header > size - at - 4)
    return why = "a record header of " + std::to_string(header) + " bytes runs past the end", false;
  record.fields = parse_fields(bytes + at + 4, header, why);
  if (!why.empty()) return false;
  const std::uint64_t data_at = at + 4 + header;
  if (size - data_at < 4) return why = "a record's data length is cut off", false;
  record.data_length = u32(bytes + data_at);
  record.data = data_at + 4;
  if (record.data_length > size - record.data)
    return why = "a record's data of " + std::to_string(record.data_length) + " bytes runs past the end", false;
  record.end = record.data + record.data_length;
  const auto op = record.fields.find("op");
  if (op == record.fields.end() || op->second.size() != 1) return why = "a record without a one-byte op", false;
  record.op = static_cast<unsigned char>(op->second[0]);
  return true;
}

// The records inside an uncompressed chunk's data: sound headers, and where each starts.
std::set<std::uint64_t> chunk_records(const char* data, std::uint64_t size, std::string& why) {
  std::set<std::uint64_t> starts;
  for (std::uint64_t at = 0; at < size && why.empty();) {
    Record r;
    if (!read_record(data, size, at, r, why)) break;
    if (r.op == 0x07) parse_fields(data + r.data, r.data_length, why);  // a connection's data is a header
    starts.insert(at);
    at = r.end;
  }
  return starts;
}

std::uint64_t field_u64(const Fields& f, const std::string& name, std::string& why) {
  const auto it = f.find(name);
  if (it == f.end() || it->second.size() != 8) return why = "field " + name + " is not 8 bytes", 0;
  return u64(it->second.data());
}

}  // namespace

void check_bag_structure(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(name, "cannot open for reading");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string magic = "#ROSBAG V2.0\n";
  if (bytes.compare(0, magic.size(), magic) != 0)
    throw InputError(name, "not a readable ROS 1 bag (no '#ROSBAG V2.0' line: only format 2.0 is read)");
  std::string why;
  std::set<std::uint64_t> starts, chunks;
  std::map<std::uint64_t, std::set<std::uint64_t>> chunk_starts;  // uncompressed chunks' inner records
  std::map<std::uint64_t, std::uint64_t> chunk_sizes;             // every chunk's uncompressed size
  std::uint64_t index_pos = 0, last_chunk = 0;
  std::vector<std::pair<std::uint64_t, Record>> indexes, infos;
  for (std::uint64_t at = magic.size(); at < bytes.size();) {
    Record r;
    if (!read_record(bytes.data(), bytes.size(), at, r, why))
      throw InputError(name, "is corrupt or cut short at byte " + std::to_string(at) + ": " + why);
    starts.insert(at);
    if (r.op == 0x03) index_pos = field_u64(r.fields, "index_pos", why);
    if (r.op == 0x07) parse_fields(bytes.data() + r.data, r.data_length, why);
    if (r.op == 0x05) {
      chunks.insert(at);
      last_chunk = at;
      const auto size = r.fields.find("size");
      if (size == r.fields.end() || size->second.size() != 4)
        why = "a chunk without its 4-byte size";
      else
        chunk_sizes[at] = u32(size->second.data());
      // rosbag allocates what a chunk says it decompresses to: no more than the memory there is
      if (why.empty() && r.fields["compression"] == "none" && chunk_sizes[at] != r.data_length)
        why = "an uncompressed chunk unlike its size";
      if (why.empty())
        require_memory(chunk_sizes[at], name, "a chunk of " + std::to_string(chunk_sizes[at]) + " bytes",
                       "the bag is corrupt or too large");
      if (why.empty() && r.fields["compression"] == "none")
        chunk_starts[at] = chunk_records(bytes.data() + r.data, r.data_length, why);
    }
    if (r.op == 0x04) indexes.emplace_back(last_chunk, r);
    if (r.op == 0x06) infos.emplace_back(at, r);
    if (!why.empty()) throw InputError(name, "is corrupt at byte " + std::to_string(at) + ": " + why);
    at = r.end;
  }
  // Every offset rosbag follows lands on a record of the right kind.
  if (index_pos != 0 && index_pos != bytes.size() && !starts.count(index_pos))
    throw InputError(name,
                     "is corrupt: its index position " + std::to_string(index_pos) + " is not the start of a record");
  for (const auto& [at, info] : infos)
    if (const std::uint64_t chunk = field_u64(info.fields, "chunk_pos", why); !why.empty() || !chunks.count(chunk))
      throw InputError(name, "is corrupt at byte " + std::to_string(at) + ": a chunk info points at no chunk");
  for (const auto& [chunk, index] : indexes) {
    const auto inner = chunk_starts.find(chunk);
    const std::uint64_t size = chunk_sizes.count(chunk) ? chunk_sizes[chunk] : 0;
    for (std::uint64_t e = index.data; e + 12 <= index.end; e += 12) {  // (time u64, offset u32)
      const std::uint32_t offset = u32(bytes.data() + e + 8);
      if (offset >= size || (inner != chunk_starts.end() && !inner->second.count(offset)))
        throw InputError(name, "is corrupt: an index entry points at byte " + std::to_string(offset) +
                                   " of a chunk, where no record starts");
    }
  }
}

}  // namespace semap::bag
