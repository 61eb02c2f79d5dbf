#include "core/json_reader.hpp"

#include <cmath>
#include <fstream>

#include "core/error.hpp"
#include "core/input_files.hpp"
#include "core/progress.hpp"

namespace umbra {

using nlohmann::json;

json read_json_file(const std::string& path) {
  open_input(path, "a JSON file");
  std::ifstream in(path);
  if (!in) fail(path, "", "cannot open the file");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {  // parse errors, and numbers beyond double (out_of_range.406)
    fail(path, "", std::string("not valid JSON: ") + e.what());
  }
}

JsonRecord::JsonRecord(const json& value, std::string where, std::string prefix)
    : value_(value), where_(std::move(where)), prefix_(std::move(prefix)) {
  if (!value_.is_object())
    throw Error(located(where_, "", (prefix_.empty() ? "" : prefix_.substr(0, prefix_.size() - 1) + ": ") +
                                        "expected a JSON object, got " + value_.dump()));
}

void JsonRecord::fail(const std::string& key, const std::string& message) const {
  throw Error(located(where_, "", prefix_ + key + ": " + message));
}

bool JsonRecord::has(const std::string& key) const { return value_.contains(key); }

const json& JsonRecord::raw(const std::string& key) {
  read_.insert(key);
  const auto it = value_.find(key);
  if (it == value_.end()) fail(key, "missing");
  return *it;
}

std::string JsonRecord::string(const std::string& key) {
  const json& v = raw(key);
  if (!v.is_string()) fail(key, "expected a string, got " + v.dump());
  return v.get<std::string>();
}

std::optional<std::string> JsonRecord::optional_string(const std::string& key) {
  if (!has(key)) return std::nullopt;
  return string(key);
}

double JsonRecord::number(const std::string& key) {
  const json& v = raw(key);
  if (!v.is_number()) fail(key, "expected a number, got " + v.dump());
  const double d = v.get<double>();
  if (!std::isfinite(d)) fail(key, "not finite");
  return d;
}

double JsonRecord::number_or(const std::string& key, double fallback) { return has(key) ? number(key) : fallback; }

int JsonRecord::positive_int(const std::string& key) {
  const json& v = raw(key);
  if (!v.is_number_integer() || v.get<long long>() <= 0 || v.get<long long>() > 1LL << 30)
    fail(key, "expected a positive integer, got " + v.dump());
  return v.get<int>();
}

double JsonRecord::positive_number(const std::string& key) {
  const double d = number(key);
  if (!(d > 0)) fail(key, "expected a positive number, got " + raw(key).dump());
  return d;
}

double JsonRecord::number_in(const std::string& key, double lo, double hi) {
  const double d = number(key);
  if (!(d >= lo && d <= hi))
    fail(key, "expected a number in [" + json(lo).dump() + ", " + json(hi).dump() + "], got " + raw(key).dump());
  return d;
}

double JsonRecord::number_in_or(const std::string& key, double lo, double hi, double fallback) {
  return has(key) ? number_in(key, lo, hi) : fallback;
}

long long JsonRecord::integer_in_or(const std::string& key, long long lo, long long hi, long long fallback) {
  if (!has(key)) return fallback;
  const json& v = raw(key);
  if (!v.is_number_integer() || v.get<long long>() < lo || v.get<long long>() > hi)
    fail(key, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + v.dump());
  return v.get<long long>();
}

bool JsonRecord::boolean_or(const std::string& key, bool fallback) {
  if (!has(key)) return fallback;
  const json& v = raw(key);
  if (!v.is_boolean()) fail(key, "expected true or false, got " + v.dump());
  return v.get<bool>();
}

std::vector<double> JsonRecord::numbers(const std::string& key, std::size_t expected) {
  const json& v = raw(key);
  if (!v.is_array()) fail(key, "expected an array of numbers, got " + v.dump());
  if (expected && v.size() != expected)
    fail(key, "expected " + std::to_string(expected) + " values, got " + std::to_string(v.size()));
  std::vector<double> out;
  for (const auto& x : v) {
    if (!x.is_number()) fail(key, "expected numbers, got " + x.dump());
    out.push_back(x.get<double>());
    if (!std::isfinite(out.back())) fail(key, "not finite");
  }
  return out;
}

Eigen::Vector3d JsonRecord::vector3(const std::string& key) {
  const auto v = numbers(key, 3);
  return {v[0], v[1], v[2]};
}

Eigen::Vector2d JsonRecord::vector2(const std::string& key) {
  const auto v = numbers(key, 2);
  return {v[0], v[1]};
}

JsonRecord JsonRecord::object(const std::string& key) { return JsonRecord(raw(key), where_, prefix_ + key + "."); }

const json& JsonRecord::array(const std::string& key) {
  const json& v = raw(key);
  if (!v.is_array()) fail(key, "expected an array, got " + v.dump());
  return v;
}

std::vector<std::string> JsonRecord::unread_keys() const {
  std::vector<std::string> out;
  for (const auto& [key, value] : value_.items())
    if (!read_.count(key) && key != "about" && key != "comment") out.push_back(prefix_ + key);
  return out;
}

namespace {

void warn_about(const std::vector<std::string>& unread, const std::string& where) {
  if (unread.empty()) return;
  std::string list;
  for (const auto& k : unread) list += (list.empty() ? "'" : ", '") + k + "'";
  log("warning: " + located(where, "", "unknown key" + std::string(unread.size() > 1 ? "s " : " ") + list +
                                           " ignored (a typo?)"));
}

}  // namespace

void JsonRecord::warn_unread() const { warn_about(unread_keys(), where_); }

void warn_unknown_keys(const json& value, const std::set<std::string>& known, const std::string& where,
                       const std::string& prefix) {
  if (!value.is_object()) return;
  std::vector<std::string> unknown;
  for (const auto& [key, v] : value.items())
    if (!known.count(key)) unknown.push_back(prefix + key);
  warn_about(unknown, where);
}

}  // namespace umbra
