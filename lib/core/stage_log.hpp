#pragma once
// Time and memory per stage of a tool's run (the paper's Fig. 15 table, for the run at hand): wall time, the
// resident memory at the end of the stage and the peak so far, from /proc/self/status (Linux).
#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace umbra {

class StageLog {
 public:
  // Ends the stage under way (if any) and starts `name`.
  void start(const std::string& name) {
    end();
    name_ = name;
    begin_ = std::chrono::steady_clock::now();
  }
  void end() {
    if (name_.empty()) return;
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin_).count();
    stages_.push_back({{"stage", name_}, {"seconds", seconds}, {"rss_mib", status_mib("VmRSS:")},
                       {"peak_rss_mib", status_mib("VmHWM:")}});
    name_.clear();
  }
  nlohmann::json json() {
    end();
    return stages_;
  }

 private:
  static double status_mib(const std::string& key) {
    std::ifstream in("/proc/self/status");
    std::string word;
    while (in >> word)
      if (word == key) {
        double kib = 0;
        in >> kib;
        return kib / 1024;
      }
    return -1;
  }
  std::string name_;
  std::chrono::steady_clock::time_point begin_;
  nlohmann::json stages_ = nlohmann::json::array();
};

}  // namespace umbra
