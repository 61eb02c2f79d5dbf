#pragma once
// How scores go into JSON reports: a number that may be undefined (no sample) as null, and a threshold as a key.
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

namespace umbra::eval {

inline nlohmann::json nullable(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// 0.5 -> "0.5", 2 -> "2", with `unit` after it.
inline std::string threshold_key(double t, const std::string& unit = "") {
  std::string s = std::to_string(t);
  s.erase(s.find_last_not_of('0') + 1);
  if (s.back() == '.') s.pop_back();
  return s + unit;
}

}  // namespace umbra::eval
