#include "core/atomic_file.hpp"

#include <unistd.h>

#include <iostream>
#include <memory>

#include "core/error.hpp"

namespace umbra {

AtomicFile::AtomicFile(std::filesystem::path target) : target_(std::move(target)) {
  temp_ = target_;
  temp_ += ".tmp" + std::to_string(::getpid());
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ignored;
    std::filesystem::remove(temp_, ignored);
  }
}

void AtomicFile::commit() {
  std::error_code ec;
  std::filesystem::rename(temp_, target_, ec);
  if (ec) fail(target_.string(), "", "cannot move finished output into place: " + ec.message());
  committed_ = true;
}

TextOutput::TextOutput(const std::string& path) : to_stdout_(path.empty() || path == "-") {
  if (!to_stdout_) {
    file_ = std::make_unique<AtomicFile>(path);
    out_.open(file_->temp_path());
    if (!out_) fail(path, "", "cannot open for writing");
  }
}

std::ostream& TextOutput::stream() { return to_stdout_ ? std::cout : out_; }

void TextOutput::commit() {
  if (to_stdout_) {
    std::cout.flush();
    if (!std::cout) throw Error("cannot write to standard output");
    return;
  }
  out_.close();
  if (!out_) fail(file_->target().string(), "", "write failed");
  file_->commit();
}

}  // namespace umbra
