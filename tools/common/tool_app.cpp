#include "common/tool_app.hpp"

#include <iostream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"

namespace umbra::cli {

ToolApp::ToolApp(const std::string& name, const std::string& description) : CLI::App(description, name) {
  option_defaults()->always_capture_default();
  add_flag_callback("-q,--quiet", [] { set_quiet(true); }, "no progress or summary lines on stderr (warnings and errors still)");
  get_formatter()->column_width(34);
}

ToolApp& ToolApp::example(const std::string& command) {
  examples_.push_back(command);
  std::string text = "Examples (from the project root after `make demo`):";
  for (const auto& e : examples_) text += "\n  " + e;
  footer(text);
  return *this;
}

int ToolApp::run(int argc, char** argv, const std::function<void()>& body) {
  set_program_name(get_name());
  try {
    parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << get_name() << ": " << e.what() << "\n(run " << get_name() << " --help for usage)\n";
    return 2;
  }
  try {
    body();
    return 0;
  } catch (const UsageError& e) {
    std::cerr << get_name() << ": " << e.what() << "\n(run " << get_name() << " --help for usage)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << get_name() << ": error: " << e.what() << '\n';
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
