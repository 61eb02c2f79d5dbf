#include "core/atomic_file.hpp"

#include <unistd.h>

#include <array>
#include <atomic>
#include <csignal>
#include <cstring>
#include <iostream>
#include <memory>

#include "core/error.hpp"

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
    struct sigaction action {};
    action.sa_handler = remove_temporaries_and_reraise;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESETHAND;
    sigaction(s, &action, nullptr);
  }
}

void create_folders(const std::filesystem::path& folder) {
  if (folder.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) fail(folder.string(), "", "cannot create the folder: " + ec.message());
}

AtomicFile::AtomicFile(std::filesystem::path target) : target_(std::move(target)) {
  temp_ = target_;
  temp_ += ".tmp" + std::to_string(::getpid());
  slot_ = claim_slot(temp_.string());
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ignored;
    std::filesystem::remove(temp_, ignored);
  }
  release_slot(slot_);
}

void AtomicFile::commit() {
  std::error_code ec;
  std::filesystem::rename(temp_, target_, ec);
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
