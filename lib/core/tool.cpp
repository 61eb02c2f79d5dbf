#include "core/tool.hpp"

#include <iostream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace umbra {

namespace {
std::string g_tool_name = "umbra";
}

void log(const std::string& message) { std::cerr << g_tool_name << ": " << message << '\n'; }

int run_tool(CLI::App& app, int argc, char** argv, const std::function<void()>& body) {
  g_tool_name = app.get_name();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << g_tool_name << ": " << e.what() << "\n(run " << g_tool_name << " --help for usage)\n";
    return 2;
  }
  try {
    body();
    return 0;
  } catch (const UsageError& e) {
    std::cerr << g_tool_name << ": " << e.what() << "\n(run " << g_tool_name << " --help for usage)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << g_tool_name << ": error: " << e.what() << '\n';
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

}  // namespace umbra
