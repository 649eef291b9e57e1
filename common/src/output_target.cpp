#include "semap/common/output_target.hpp"

#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <set>

#include "semap/common/error.hpp"
#include "semap/common/hash.hpp"
#include "semap/common/provenance.hpp"

namespace semap {
namespace fs = std::filesystem;

namespace {

// The deepest folder of `target`'s parents that exists (or the first that is not a folder).
fs::path nearest_existing_parent(const fs::path& target) {
  fs::path folder = target.parent_path();
  std::error_code ec;
  while (!folder.empty() && !fs::exists(folder, ec)) folder = folder.parent_path();
  return folder.empty() ? fs::path(".") : folder;
}

// Why nothing can be written in `folder` now, or "" when something can.
std::string unwritable_reason(const fs::path& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return folder.string() + " is not a folder";
  struct statvfs info {};
  if (::statvfs(folder.c_str(), &info) == 0) {
    if (info.f_flag & ST_RDONLY) return folder.string() + " is on a read-only file system";
    // root may write into the blocks a file system keeps back; others may not
    const auto blocks = ::geteuid() == 0 ? info.f_bfree : info.f_bavail;
    if (double(blocks) * double(info.f_frsize) < 4096.0) return "no space left on the device of " + folder.string();
  }
  if (::access(folder.c_str(), W_OK | X_OK) != 0)
    return "the folder " + folder.string() + " is read-only (no write permission)";
  return "";
}

bool inside(const fs::path& path, const fs::path& folder) {
  const fs::path p = fs::weakly_canonical(path), f = fs::weakly_canonical(folder);
  auto pi = p.begin();
  for (auto fi = f.begin(); fi != f.end(); ++fi, ++pi)
    if (fi->empty() && std::next(fi) == f.end())
      return true;  // a trailing "/" in the folder's name
    else if (pi == p.end() || *pi != *fi)
      return false;
  return true;
}

// A file in `folder` that its folder artifact's provenance does not list, or "" when there is none.
std::string foreign_file(const fs::path& folder) {
  const auto provenance = read_provenance(folder);
  std::set<std::string> listed;
  if (provenance) listed.insert(provenance->files.begin(), provenance->files.end());
  // Folders written before the file list: theirs is every file the recorded hash covers.
  const bool legacy = provenance && provenance->files.empty();
  if (legacy && provenance->artifact_sha256 == content_hash(folder)) return "";
  for (auto it = fs::recursive_directory_iterator(folder); it != fs::recursive_directory_iterator(); ++it) {
    if (it->is_directory() && !it->is_symlink()) continue;
    const std::string relative = it->path().lexically_relative(folder).generic_string();
    if (relative == "provenance.toml" && provenance) continue;
    if (is_semap_temporary(it->path().filename().string())) continue;
    if (!listed.count(relative)) return relative;
  }
  return "";
}

}  // namespace

std::string why_unwritable(const fs::path& target) { return unwritable_reason(nearest_existing_parent(target)); }

bool is_semap_temporary(const std::string& name) {
  const auto at = name.rfind(".tmp.");
  if (name.empty() || name[0] != '.' || at == std::string::npos || at == 0) return false;
  const std::string rest = name.substr(at + 5);  // PID.N or PID.old
  const auto dot = rest.find('.');
  if (dot == 0 || dot == std::string::npos || rest.find_first_not_of("0123456789") != dot) return false;
  const std::string tail = rest.substr(dot + 1);
  return tail == "old" || (!tail.empty() && tail.find_first_not_of("0123456789") == std::string::npos);
}

void check_output_target(const fs::path& target, OutputKind kind, const std::vector<fs::path>& inputs) {
  const std::string name = target.string();
  std::error_code ec;
  const fs::file_status status = fs::status(target, ec);
  const bool exists = fs::exists(status);
  if (kind == OutputKind::File) {
    if (fs::is_directory(status)) throw InputError(name, "is a folder; this output is a file");
    if (exists && !fs::is_regular_file(status))
      throw InputError(name, "exists and is not a regular file (a device, FIFO or socket): refusing to replace it");
    const fs::path sidecar = sidecar_path(target);
    if (fs::exists(sidecar, ec) && !fs::is_regular_file(sidecar, ec))
      throw InputError(name, "its provenance sidecar " + sidecar.string() + " exists and is not a regular file");
  } else {
    if (exists && !fs::is_directory(status))
      throw InputError(name, "exists and is not a folder; this output is a folder");
    for (const auto& input : inputs)
      if (exists && inside(input, target))
        throw InputError(
            name, "holds the input " + input.string() + "; an output folder is replaced, so it must not hold an input");
    if (kind == OutputKind::Folder && exists) {
      const std::string foreign = foreign_file(target);
      if (!foreign.empty())
        throw InputError(name, "holds " + foreign +
                                   ", which semap did not write there; a folder output replaces all it holds: "
                                   "move what you keep, or choose another folder");
    }
  }
  const std::string reason = unwritable_reason(nearest_existing_parent(target));
  if (!reason.empty()) throw InputError(name, "cannot be written: " + reason);
}

void throw_write_failure(const fs::path& target, int error_number) {
  const fs::path folder = nearest_existing_parent(target);
  std::string reason;
  switch (error_number) {
    case ENOSPC:
    case EDQUOT:
      reason = "no space left on the device of " + folder.string();
      break;
    case EROFS:
      reason = folder.string() + " is on a read-only file system";
      break;
    case EACCES:
    case EPERM:
      reason = "the folder " + folder.string() + " is read-only (no write permission)";
      break;
    case ENOTDIR:
      reason = folder.string() + " is not a folder";
      break;
    default: {
      reason = unwritable_reason(folder);
      if (reason.empty()) reason = error_number ? std::strerror(error_number) : "the write failed";
    }
  }
  throw InputError(target.string(), "cannot be written: " + reason);
}

}  // namespace semap
