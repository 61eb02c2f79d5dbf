#include "common/tool_app.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>

#include <tbb/global_control.h>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/input_files.hpp"
#include "core/memory_budget.hpp"
#include "core/output_names.hpp"
#include "core/progress.hpp"

namespace umbra::cli {

namespace {
std::unique_ptr<CLI::App> make_app(const std::string& name, const std::string& description) {
  return std::make_unique<CLI::App>(description, name);
}
}  // namespace

ToolApp::ToolApp(const std::string& name, const std::string& description) : ToolApp(make_app(name, description)) {}

ToolApp::~ToolApp() = default;

ToolApp::ToolApp(std::unique_ptr<CLI::App> app) : Command(app.get()), owned_app_(std::move(app)) {
  CLI::App& cli = *owned_app_;
  cli.option_defaults()->always_capture_default();
  cli.add_flag_callback("-q,--quiet", [] { set_quiet(true); }, "no progress or summary lines on stderr (warnings and errors still)");
  cli.add_option_function<double>("--memory-gb", [](double gib) { set_memory_budget_gib(gib); },
                                  "the most memory one allocation may ask for, GiB (default 16)")
      ->check(CLI::PositiveNumber);
  // From the environment too, so that a whole pipeline can be run on one thread (the determinism test does).
  cli.add_option("--threads", threads_, "worker threads (0: all cores); outputs are the same for any number")
      ->check(CLI::Range(0, 4096))
      ->envname("UMBRA_THREADS");
  cli.get_formatter()->column_width(34);
}

ToolApp& ToolApp::example(const std::string& command) {
  examples_.push_back(command);
  std::string text = "Examples (from the project root after `make demo`):";
  for (const auto& e : examples_) text += "\n  " + e;
  owned_app_->footer(text);
  return *this;
}

void ToolApp::outputs(std::initializer_list<const char*> names) {
  for (const char* name : names) outputs_.push_back(owned_app_->get_option(name));
}

void ToolApp::output_folders(std::initializer_list<const char*> names) {
  for (const char* name : names) {
    outputs_.push_back(owned_app_->get_option(name));
    output_folders_.push_back(outputs_.back());
  }
}

void ToolApp::input_folder(const char* name) { input_folders_.push_back(owned_app_->get_option(name)); }

namespace {

std::string option_label(const CLI::Option* option) {
  const std::string name = option->get_name(false, true);
  return name.empty() ? option->get_name() : name;
}

// A number on the command line that is not finite (nan, inf, 1e400) is a mistake for every option umbra has,
// a subcommand's too (umbra-plan stereo --base-to-height nan).
void refuse_non_finite_numbers(const CLI::App& app) {
  for (const CLI::Option* o : app.get_options())
    for (const std::string& value : o->results()) {
      char* end = nullptr;
      const double v = std::strtod(value.c_str(), &end);
      if (end != value.c_str() && *end == '\0' && !std::isfinite(v))
        throw UsageError(option_label(o) + " " + value + ": expected a finite number");
    }
  for (const CLI::App* sub : app.get_subcommands()) refuse_non_finite_numbers(*sub);
}

}  // namespace

void ToolApp::check_outputs() const {
  std::map<std::string, const CLI::Option*> written;  // file -> the output option naming it
  for (const CLI::Option* o : outputs_)
    for (const std::string& value : o->results()) {
      if (value.empty() || value == "-") continue;
      const bool folder = std::find(output_folders_.begin(), output_folders_.end(), o) != output_folders_.end();
      try {
        if (folder) check_can_write_into(value);
        else check_can_write(value);
      } catch (const Error& e) {
        throw Error(option_label(o) + " " + e.what());
      }
      const auto [it, inserted] = written.emplace(same_file(value), o);
      if (!inserted)
        throw UsageError(option_label(it->second) + " and " + option_label(o) + " both write " + value);
    }
  for (const CLI::Option* o : owned_app_->get_options()) {
    if (std::find(outputs_.begin(), outputs_.end(), o) != outputs_.end()) continue;
    for (const std::string& value : o->results()) {
      std::error_code ec;
      if (value.empty() || !std::filesystem::exists(value, ec)) continue;
      const auto it = written.find(same_file(value));
      if (it != written.end())
        throw UsageError(value + " is given to " + option_label(o) + " and would be overwritten by " +
                         option_label(it->second) + ": umbra never writes over its inputs");
    }
  }
  for (const CLI::Option* o : input_folders_)
    for (const std::string& folder : o->results()) {
      std::error_code ec;
      for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
        const auto it = written.find(same_file(entry.path().string()));
        if (it != written.end())
          throw UsageError(entry.path().string() + " belongs to " + option_label(o) + " and would be overwritten by " +
                           option_label(it->second) + ": umbra never writes over its inputs");
      }
    }
}

int ToolApp::run(int argc, char** argv, const std::function<void()>& body) {
  CLI::App& cli = *owned_app_;
  const std::string name = cli.get_name();
  set_program_name(name);
  try {
    cli.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return cli.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return cli.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << name << ": " << e.what() << "\n(run " << name << " --help for usage)\n";
    return 2;
  }
  remove_temporaries_on_signals();
  guard_inputs(true);  // this process is one run: nothing it reads may be written (core/input_files)
  std::unique_ptr<tbb::global_control> thread_limit;
  if (threads_ > 0)
    thread_limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, std::size_t(threads_));
  try {
    refuse_non_finite_numbers(cli);
    check_outputs();
    body();
    // A report on a full disk or a closed descriptor is lost: that is an error, not a success.
    std::cout.flush();
    if (!std::cout) throw Error("cannot write the results to standard output" + system_reason());
    return 0;
  } catch (const UsageError& e) {
    std::cerr << name << ": " << e.what() << "\n(run " << name << " --help for usage)\n";
    return 2;
  } catch (const std::bad_alloc&) {
    std::cerr << name << ": error: out of memory (a size in the input may be absurd; --memory-gb bounds what is asked for)\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << name << ": error: " << e.what() << '\n';
    return 1;
  }
}

void write_report(const std::string& path, const nlohmann::json& report) {
  if (path.empty()) {
    std::cerr << report.dump(2) << '\n';
    return;
  }
  TextOutput out(path);
  out.stream() << report.dump(2) << '\n';
  out.commit();
}

void print_line(const nlohmann::json& line) { std::cout << line.dump() << std::endl; }

}  // namespace umbra::cli
