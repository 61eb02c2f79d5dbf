#pragma once
// Reading umbra's JSON inputs (views, frames, light files, shadow pairs) with every error located: the file, the
// record (line or item) and the field, and what was expected. A JsonRecord remembers which keys were read, so
// that a key nobody reads (a typo such as "utc_tme") is reported instead of silently ignored, as pbrt reports
// unused parameters.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace umbra {

// The whole file as one JSON value; a file that cannot be opened or parsed is an Error naming it.
nlohmann::json read_json_file(const std::string& path);

// A warning on stderr naming the keys of the object `value` that are not in `known` (prefix: "camera.").
void warn_unknown_keys(const nlohmann::json& value, const std::set<std::string>& known, const std::string& where,
                       const std::string& prefix = "");

class JsonRecord {
 public:
  // `where` locates the record ("views.jsonl:3", "pairs.json: pair 2"); `prefix` names nested fields
  // ("camera.") in messages.
  JsonRecord(const nlohmann::json& value, std::string where, std::string prefix = "");

  bool has(const std::string& key) const;
  const nlohmann::json& raw(const std::string& key);  // required, any type
  std::string string(const std::string& key);
  std::optional<std::string> optional_string(const std::string& key);
  double number(const std::string& key);  // finite
  double number_or(const std::string& key, double fallback);
  int positive_int(const std::string& key);
  double positive_number(const std::string& key);                    // finite, > 0
  double number_in(const std::string& key, double lo, double hi);     // finite, in [lo, hi]
  double number_in_or(const std::string& key, double lo, double hi, double fallback);
  long long integer_in_or(const std::string& key, long long lo, long long hi, long long fallback);
  bool boolean_or(const std::string& key, bool fallback);
  std::vector<double> numbers(const std::string& key, std::size_t expected = 0);  // finite; 0: any count
  Eigen::Vector3d vector3(const std::string& key);
  Eigen::Vector2d vector2(const std::string& key);
  JsonRecord object(const std::string& key);  // a nested record, with its own unknown-key report
  const nlohmann::json& array(const std::string& key);

  // An Error located at this record's field.
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;
  const std::string& where() const { return where_; }

  // The keys present that nothing read, and a warning on stderr naming them (once per record). "about" and
  // "comment" are notes for people (JSON has no comments) and never reported.
  std::vector<std::string> unread_keys() const;
  void warn_unread() const;

 private:
  const nlohmann::json& value_;
  std::string where_, prefix_;
  std::set<std::string> read_;
};

}  // namespace umbra
