#pragma once
// What a tool says on stderr while it works: its name before every message, and progress of long work. On a
// terminal the progress line is rewritten in place with counts, time spent and time left; when stderr is not a
// terminal (a pipeline, CI) only the final summary is printed; --quiet prints neither.
#include <atomic>
#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>

namespace umbra {

// Set once by the tool's main ("umbra-render"); messages are prefixed with it.
void set_program_name(const std::string& name);
const std::string& program_name();

// --quiet: no progress lines and no summaries (warnings and errors still go out).
void set_quiet(bool quiet);
bool quiet();

// A line on stderr prefixed with the program's name.
void log(const std::string& message);
// A summary line ("wrote 4 views"): like log, but --quiet leaves it out.
void summary(const std::string& message);

class Progress {
 public:
  // `what` names the work ("item buffers"), `total` counts its steps in `unit`s ("views"); 0 when unknown.
  Progress(std::string what, std::size_t total, std::string unit);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void advance(std::size_t steps = 1);  // thread-safe
  // Ends the display with "what: N units in T s[, detail]" (once; the destructor calls it without detail).
  void done(const std::string& detail = "");
  double seconds() const;

 private:
  void draw(bool force);
  std::string what_, unit_;
  std::size_t total_;
  std::atomic<std::size_t> count_{0};
  std::chrono::steady_clock::time_point begin_, last_draw_;
  std::mutex mutex_;
  bool terminal_, finished_ = false;
};

}  // namespace umbra
