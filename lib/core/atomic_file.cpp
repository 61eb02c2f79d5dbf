#include "core/atomic_file.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <csignal>
#include <cstring>
#include <iostream>
#include <memory>

#include "core/error.hpp"
#include "core/input_files.hpp"

namespace umbra {

namespace {

// The temporaries being written, where a signal handler can find them: fixed slots, no allocation, so that the
// handler only reads atomics and calls unlink (both async-signal-safe).
constexpr std::size_t kSlots = 128, kPathBytes = 4096;
enum SlotState : int { kFree = 0, kFilling = 1, kLive = 2 };
std::array<std::atomic<int>, kSlots> slot_state{};
char slot_path[kSlots][kPathBytes];

int claim_slot(const std::string& path) {
  if (path.size() >= kPathBytes) return -1;
  for (std::size_t i = 0; i < kSlots; ++i) {
    int expected = kFree;
    if (slot_state[i].compare_exchange_strong(expected, kFilling)) {
      std::memcpy(slot_path[i], path.c_str(), path.size() + 1);
      slot_state[i].store(kLive);
      return int(i);
    }
  }
  return -1;  // more files at once than slots: that one is not removed on a signal, but still on an error
}

void release_slot(int slot) {
  if (slot >= 0) slot_state[std::size_t(slot)].store(kFree);
}

// Where a symbolic link chain leads (at most 40 links, as the kernel's limit): the last path in it, which may
// not exist yet. A path that is not a link is its own end.
std::filesystem::path end_of_links(const std::filesystem::path& path) {
  std::filesystem::path at = path;
  for (int hops = 0; hops < 40; ++hops) {
    std::error_code ec;
    if (!std::filesystem::is_symlink(std::filesystem::symlink_status(at, ec))) return at;
    const std::filesystem::path next = std::filesystem::read_symlink(at, ec);
    if (ec) fail(path.string(), "", "cannot read the symbolic link: " + ec.message());
    at = next.is_absolute() ? next : at.parent_path() / next;
  }
  fail(path.string(), "", "too many levels of symbolic links");
}

// A stream, a device or a kernel file: written as it is, never replaced.
bool written_through_at(const std::filesystem::path& path) {
  const std::string absolute = std::filesystem::absolute(path).lexically_normal().string();
  if (absolute.rfind("/dev/", 0) == 0 || absolute.rfind("/proc/", 0) == 0) return true;
  struct stat s {};
  return ::stat(path.c_str(), &s) == 0 && !S_ISREG(s.st_mode) && !S_ISDIR(s.st_mode);
}

extern "C" void remove_temporaries_and_reraise(int signal_number) {
  for (std::size_t i = 0; i < kSlots; ++i)
    if (slot_state[i].load() == kLive) ::unlink(slot_path[i]);
  std::signal(signal_number, SIG_DFL);
  std::raise(signal_number);
}

}  // namespace

void remove_temporaries_on_signals() {
  // A file past the size limit (ulimit -f) must fail its write, and so end in an error that removes the
  // temporary, not in a kill that leaves it; a reader that closed the pipe (| head) ends the run as usual.
  std::signal(SIGXFSZ, SIG_IGN);
  for (const int s : {SIGTERM, SIGINT, SIGHUP, SIGQUIT, SIGPIPE}) {
    // A signal the parent told us to ignore (nohup, a shell's background job's SIGINT) stays ignored.
    struct sigaction inherited {};
    if (sigaction(s, nullptr, &inherited) == 0 && inherited.sa_handler == SIG_IGN) continue;
    struct sigaction action {};
    action.sa_handler = remove_temporaries_and_reraise;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESETHAND;
    sigaction(s, &action, nullptr);
  }
}

namespace {

// Throws unless the nearest existing folder at or above `folder` (where an output named `shown_path` goes, its
// missing folders made) is a folder this process may write in.
void check_nearest_folder(const std::filesystem::path& shown_path, std::filesystem::path folder) {
  std::error_code ec;
  if (folder.empty()) folder = ".";
  while (!std::filesystem::exists(folder, ec) && folder.has_relative_path() && folder != folder.parent_path())
    folder = folder.parent_path().empty() ? "." : folder.parent_path();
  if (!std::filesystem::is_directory(folder, ec))
    fail(shown_path.string(), "", "cannot be written: " + folder.string() + " is not a folder");
  if (::access(folder.c_str(), W_OK | X_OK) != 0)
    fail(shown_path.string(), "", "cannot write in " + folder.string() + system_reason());
}

}  // namespace

void check_can_write(const std::filesystem::path& target) {
  if (written_through_at(target)) return;
  const std::filesystem::path end = end_of_links(target);
  std::error_code ec;
  if (std::filesystem::is_directory(end, ec)) fail(target.string(), "", "is a folder, not a file to write");
  check_nearest_folder(target, end.parent_path());
}

void check_can_write_into(const std::filesystem::path& folder) {
  std::error_code ec;
  if (std::filesystem::exists(folder, ec) && !std::filesystem::is_directory(folder, ec))
    fail(folder.string(), "", "is a file, not a folder to write into");
  check_nearest_folder(folder, folder);
}

void create_folders(const std::filesystem::path& folder) {
  if (folder.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) fail(folder.string(), "", "cannot create the folder: " + ec.message());
}

AtomicFile::AtomicFile(std::filesystem::path target) : target_(std::move(target)) {
  refuse_overwriting_input(target_.string());
  if (written_through_at(target_)) {
    replaced_ = temp_ = target_;
    return;
  }
  replaced_ = end_of_links(target_);
  std::error_code ec;
  if (std::filesystem::is_directory(replaced_, ec)) fail(target_.string(), "", "is a folder, not a file to write");
  create_folders(replaced_.parent_path());  // as check_can_write promised
  temp_ = replaced_;
  temp_ += ".tmp" + std::to_string(::getpid());
  slot_ = claim_slot(temp_.string());
}

AtomicFile::~AtomicFile() {
  if (!committed_ && !written_through()) {
    std::error_code ignored;
    std::filesystem::remove(temp_, ignored);
  }
  release_slot(slot_);
}

void AtomicFile::commit() {
  if (written_through()) {
    committed_ = true;
    return;
  }
  std::error_code ec;
  std::filesystem::rename(temp_, replaced_, ec);
  if (ec) fail(target_.string(), "", "cannot move finished output into place: " + ec.message());
  committed_ = true;
  release_slot(slot_);
  slot_ = -1;
}

TextOutput::TextOutput(const std::string& path) : to_stdout_(path.empty() || path == "-") {
  if (!to_stdout_) {
    file_ = std::make_unique<AtomicFile>(path);
    out_.open(file_->temp_path());
    if (!out_) fail(path, "", "cannot open for writing" + system_reason());
  }
}

std::ostream& TextOutput::stream() { return to_stdout_ ? std::cout : out_; }

void TextOutput::commit() {
  if (to_stdout_) {
    std::cout.flush();
    if (!std::cout) throw Error("cannot write to standard output" + system_reason());
    return;
  }
  out_.close();
  if (!out_) fail(file_->target().string(), "", "write failed" + system_reason());
  file_->commit();
}

}  // namespace umbra
