#include "common/command.hpp"

#include <CLI/CLI.hpp>
#include <array>
#include <cmath>

namespace umbra::cli {

namespace {
template <class V>
Check check_of(V validator) {
  return Check(std::make_shared<const CLI::Validator>(std::move(validator)));
}

// A number above 0 (or at least 0), said in the message as a bound a person reads: CLI11's own checks print the
// upper end of their range, DBL_MAX, in 309 digits.
CLI::Validator lower_bound(bool strict) {
  return CLI::Validator(
      [strict](std::string& text) -> std::string {
        double value = 0;
        if (!CLI::detail::lexical_cast(text, value)) return "expected a number, got " + text;
        if (!std::isfinite(value)) return "expected a finite number, got " + text;
        if (strict ? value > 0 : value >= 0) return "";
        return std::string("expected a number ") + (strict ? "above 0" : "of 0 or more") + ", got " + text;
      },
      strict ? "POSITIVE" : "NONNEGATIVE");
}
}  // namespace

Check Range(int lo, int hi) { return check_of(CLI::Range(lo, hi)); }
Check Range(double lo, double hi) { return check_of(CLI::Range(lo, hi)); }
Check IsMember(std::initializer_list<std::string> names) { return check_of(CLI::IsMember(std::vector<std::string>(names))); }
Check IsMember(std::initializer_list<int> values) { return check_of(CLI::IsMember(std::vector<int>(values))); }
const Check PositiveNumber = check_of(lower_bound(true));
const Check NonNegativeNumber = check_of(lower_bound(false));

Option* Option::check(const Check& check) {
  option_->check(check.validator());
  return this;
}
Option* Option::required(bool value) {
  option_->required(value);
  return this;
}
Option* Option::needs(Option* other) {
  option_->needs(other->option_);
  return this;
}
Option* Option::needs(const std::string& name) {
  option_->needs(name);
  return this;
}
Option* Option::excludes(Option* other) {
  option_->excludes(other->option_);
  return this;
}
Option* Option::excludes(const std::string& name) {
  option_->excludes(name);
  return this;
}
Option* Option::expected(int count) {
  option_->expected(count);
  return this;
}
Option* Option::expected(int min, int max) {
  option_->expected(min, max);
  return this;
}
Option* Option::delimiter(char separator) {
  option_->delimiter(separator);
  return this;
}
Option* Option::take_all() {
  option_->take_all();
  return this;
}
Option* Option::allow_extra_args(bool value) {
  option_->allow_extra_args(value);
  return this;
}
Option* Option::default_text(const std::string& text) {
  option_->default_str(text);
  return this;
}
std::size_t Option::count() const { return option_->count(); }

Command::~Command() = default;

Option* Command::wrap(CLI::Option* option) {
  for (auto& o : options_)
    if (o.raw() == option) return &o;
  return &options_.emplace_back(option);
}

template <class T>
Option* Command::add_option(const std::string& name, T& value, const std::string& help) {
  return wrap(app_->add_option(name, value, help));
}

// Every type a tool declares an option of.
template Option* Command::add_option(const std::string&, int&, const std::string&);
template Option* Command::add_option(const std::string&, unsigned&, const std::string&);
template Option* Command::add_option(const std::string&, unsigned long&, const std::string&);
template Option* Command::add_option(const std::string&, float&, const std::string&);
template Option* Command::add_option(const std::string&, double&, const std::string&);
template Option* Command::add_option(const std::string&, std::string&, const std::string&);
template Option* Command::add_option(const std::string&, std::optional<int>&, const std::string&);
template Option* Command::add_option(const std::string&, std::optional<double>&, const std::string&);
template Option* Command::add_option(const std::string&, std::optional<std::string>&, const std::string&);
template Option* Command::add_option(const std::string&, std::vector<int>&, const std::string&);
template Option* Command::add_option(const std::string&, std::vector<double>&, const std::string&);
template Option* Command::add_option(const std::string&, std::vector<std::string>&, const std::string&);

Option* Command::add_flag(const std::string& name, bool& value, const std::string& help) {
  return wrap(app_->add_flag(name, value, help));
}

Command* Command::add_subcommand(const std::string& name, const std::string& description) {
  return subcommands_.emplace_back(new Command(app_->add_subcommand(name, description))).get();
}

void Command::require_subcommand(int count) { app_->require_subcommand(count); }
void Command::fallthrough() { app_->fallthrough(); }
Option* Command::get_option(const std::string& name) { return wrap(app_->get_option(name)); }
Option* Command::find_option(const std::string& name) {
  CLI::Option* option = app_->get_option_no_throw(name);
  return option ? wrap(option) : nullptr;
}

std::vector<Command*> Command::given_subcommands() {
  std::vector<Command*> given;
  for (auto& sub : subcommands_)
    if (*sub) given.push_back(sub.get());
  return given;
}

Command::operator bool() const { return bool(*app_); }

}  // namespace umbra::cli
