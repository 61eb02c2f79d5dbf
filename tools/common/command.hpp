#pragma once
// The command-line kit's own face: what a tool declares (options, flags, subcommands, checks on values) without
// CLI11's templates in its translation unit. CLI11 is compiled once, in command.cpp; every tool used to
// instantiate its parser and help formatter again (about 146 kB of code and 15-30 s of compiling per tool).
// The names and chaining follow CLI11's, so a declaration reads as it would there.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace CLI {
class App;
class Option;
class Validator;
}  // namespace CLI

namespace umbra::cli {

// A check on an option's value, shown in --help: Range, IsMember, PositiveNumber, NonNegativeNumber.
class Check {
 public:
  explicit Check(std::shared_ptr<const CLI::Validator> validator) : validator_(std::move(validator)) {}
  const CLI::Validator& validator() const { return *validator_; }

 private:
  std::shared_ptr<const CLI::Validator> validator_;
};

Check Range(int lo, int hi);
Check Range(double lo, double hi);
Check IsMember(std::initializer_list<std::string> names);
Check IsMember(std::initializer_list<int> values);
extern const Check PositiveNumber, NonNegativeNumber;

class Option {
 public:
  explicit Option(CLI::Option* option) : option_(option) {}
  Option* check(const Check& check);
  Option* required(bool value = true);
  Option* needs(Option* other);
  Option* needs(const std::string& name);
  Option* excludes(Option* other);
  Option* excludes(const std::string& name);
  Option* expected(int count);
  Option* expected(int min, int max);
  Option* delimiter(char separator);
  Option* take_all();
  Option* allow_extra_args(bool value);
  Option* default_text(const std::string& text);  // what --help shows as the default, where the value is resolved later
  std::size_t count() const;  // times given on the command line
  CLI::Option* raw() const { return option_; }

 private:
  CLI::Option* option_;
};

// A command or subcommand: its options and flags. Values are written to the variables given when parsing.
class Command {
 public:
  Command(const Command&) = delete;
  Command& operator=(const Command&) = delete;
  virtual ~Command();

  // T: int, unsigned, std::size_t, float, double, std::string, std::optional of int, double or std::string, and
  // std::vector of int, double or std::string (instantiated in command.cpp; another type is a link error there).
  template <class T>
  Option* add_option(const std::string& name, T& value, const std::string& help = "");
  Option* add_flag(const std::string& name, bool& value, const std::string& help = "");
  Command* add_subcommand(const std::string& name, const std::string& description);
  void require_subcommand(int count);
  void fallthrough();
  Option* get_option(const std::string& name);   // throws when there is none
  Option* find_option(const std::string& name);  // nullptr when there is none
  // The subcommands given on the command line.
  std::vector<Command*> given_subcommands();
  explicit operator bool() const;  // a subcommand: it was given

 protected:
  explicit Command(CLI::App* app) : app_(app) {}
  Option* wrap(CLI::Option* option);

 private:
  CLI::App* app_;
  std::deque<Option> options_;                     // stable addresses for the Option* handed out
  std::deque<std::unique_ptr<Command>> subcommands_;
};

}  // namespace umbra::cli
