#include "core/progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <sstream>

namespace umbra {

namespace {
std::string g_program_name = "umbra";
bool g_quiet = false;

std::string duration_text(double seconds) {
  std::ostringstream out;
  out.precision(seconds < 10 ? 2 : 3);
  if (seconds < 120) {
    out << seconds << " s";
  } else {
    out << int(seconds / 60) << " min " << int(seconds) % 60 << " s";
  }
  return out.str();
}
}  // namespace

void set_program_name(const std::string& name) { g_program_name = name; }
const std::string& program_name() { return g_program_name; }
void set_quiet(bool quiet) { g_quiet = quiet; }
bool quiet() { return g_quiet; }

void log(const std::string& message) { std::cerr << g_program_name << ": " << message << '\n'; }
void summary(const std::string& message) {
  if (!g_quiet) log(message);
}

Progress::Progress(std::string what, std::size_t total, std::string unit)
    : what_(std::move(what)), unit_(std::move(unit)), total_(total), begin_(std::chrono::steady_clock::now()),
      last_draw_(begin_), terminal_(isatty(STDERR_FILENO) != 0) {}

Progress::~Progress() { done(); }

double Progress::seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - begin_).count();
}

void Progress::advance(std::size_t steps) {
  count_ += steps;
  if (terminal_ && !g_quiet) draw(false);
}

void Progress::draw(bool force) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto now = std::chrono::steady_clock::now();
  if (!force && std::chrono::duration<double>(now - last_draw_).count() < 0.25) return;
  last_draw_ = now;
  const std::size_t n = count_;
  const double spent = seconds();
  std::ostringstream line;
  line << '\r' << g_program_name << ": " << what_ << ' ' << n;
  if (total_) line << '/' << total_;
  line << ' ' << unit_ << ", " << duration_text(spent);
  if (total_ && n > 0 && n < total_) line << ", ~" << duration_text(spent / double(n) * double(total_ - n)) << " left";
  line << "\033[K";
  std::cerr << line.str() << std::flush;
}

void Progress::done(const std::string& detail) {
  if (finished_) return;
  finished_ = true;
  if (g_quiet) return;
  if (terminal_) std::cerr << "\r\033[K";
  std::cerr << g_program_name << ": " << what_ << ": " << count_ << ' ' << unit_ << " in " << duration_text(seconds())
            << (detail.empty() ? "" : ", " + detail) << '\n';
}

}  // namespace umbra
