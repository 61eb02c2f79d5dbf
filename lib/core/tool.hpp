#pragma once
// What every umbra executable shares: CLI11 parsing (exit 2 on a wrong command line), a catch-all that turns any
// error into "umbra-x: error: ..." on stderr and exit 1, and logs on stderr.
#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace umbra {

// Parses the command line, runs `body`, and returns the process exit code.
int run_tool(CLI::App& app, int argc, char** argv, const std::function<void()>& body);

// A line on stderr prefixed with the tool's name.
void log(const std::string& message);

// A tool's JSON report: to the file `path` (atomically), or to stderr when `path` is empty (stdout carries data).
void write_report(const std::string& path, const nlohmann::json& report);

}  // namespace umbra
