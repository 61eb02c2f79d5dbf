#pragma once
// Errors that reach the user name the file, the record and what was expected.
#include <stdexcept>
#include <string>

namespace umbra {

// Bad input data or a failed computation: tools report it and exit 1.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A command line that parses but asks for something inconsistent: tools report it and exit 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// "file:record: field: message", leaving out the parts that are empty.
std::string located(const std::string& file, const std::string& record, const std::string& message);

// A value for a message, in the shortest form that shows it (1e+300, 0.005, 640), not std::to_string's digits.
std::string shown(double value);

// ": " and the system's reason for the last failed call (errno: "No space left on device", "Permission denied"),
// or nothing when errno is 0: what a message about a failed open or write adds so the user can act on it.
std::string system_reason();

[[noreturn]] void fail(const std::string& file, const std::string& record, const std::string& message);

}  // namespace umbra
