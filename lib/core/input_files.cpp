#include "core/input_files.hpp"

#include <sys/stat.h>

#include <atomic>
#include <map>
#include <mutex>
#include <utility>

#include "core/error.hpp"
#include "core/output_names.hpp"

namespace umbra {

namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::string, std::string> role_of_path;  // same_file(path) -> role
  std::map<std::pair<dev_t, ino_t>, std::string> role_of_inode;
};

Registry& registry() {
  static Registry r;
  return r;
}

std::atomic<bool> guarding{false};

// Follows symbolic links: the file a path reaches is what a write through it would replace.
std::optional<std::pair<dev_t, ino_t>> inode_of(const std::string& path) {
  struct stat s {};
  if (::stat(path.c_str(), &s) != 0) return std::nullopt;
  return std::make_pair(s.st_dev, s.st_ino);
}

const char* kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISFIFO(mode)) return "a named pipe";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a plain file";
}

}  // namespace

void open_input(const std::string& path, const std::string& what) {
  struct stat s {};
  if (::stat(path.c_str(), &s) == 0 && !S_ISREG(s.st_mode))
    fail(path, "", (what.empty() ? "" : what + ": ") + "not a regular file (" + kind_of(s.st_mode) +
                       "): umbra reads inputs from plain files only");
  declare_input(path, what.empty() ? "a file it reads" : what);
}

void guard_inputs(bool on) { guarding = on; }

void declare_input(const std::string& path, const std::string& role) {
  if (!guarding || path.empty() || path == "-") return;
  const std::string spelling = same_file(path);
  const auto inode = inode_of(path);
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  r.role_of_path.emplace(spelling, role);
  if (inode) r.role_of_inode.emplace(*inode, role);
}

std::optional<std::string> input_at(const std::string& path) {
  if (!guarding || path.empty() || path == "-") return std::nullopt;
  const std::string spelling = same_file(path);
  const auto inode = inode_of(path);
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  if (const auto it = r.role_of_path.find(spelling); it != r.role_of_path.end()) return it->second;
  if (inode)
    if (const auto it = r.role_of_inode.find(*inode); it != r.role_of_inode.end()) return it->second;
  return std::nullopt;
}

void refuse_overwriting_input(const std::string& path) {
  if (const auto role = input_at(path))
    fail(path, "", "would overwrite " + *role + ", an input of this run: umbra never writes over its inputs");
}

}  // namespace umbra
