#include "core/error.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace umbra {

std::string located(const std::string& file, const std::string& record, const std::string& message) {
  std::string out = file;
  if (!record.empty()) out += (out.empty() ? "" : ":") + record;
  if (!out.empty()) out += ": ";
  return out + message;
}

void fail(const std::string& file, const std::string& record, const std::string& message) {
  throw Error(located(file, record, message));
}

std::string system_reason() { return errno ? std::string(": ") + std::strerror(errno) : std::string(); }

std::string shown(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.10g", value);
  return text;
}

}  // namespace umbra
