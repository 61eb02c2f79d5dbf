#pragma once
// What every umbra executable shares (the GDAL apps' _bin side): CLI11 parsing in which every command-line
// mistake exits 2, defaults shown in --help, --threads, temporaries removed on SIGTERM/SIGINT, examples under --help that a test runs, --quiet, and a catch-all
// that turns an error into "umbra-x: error: ..." and exit 1. The work itself is one library call.
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/command.hpp"

namespace umbra::cli {

class ToolApp : public Command {
 public:
  ToolApp(const std::string& name, const std::string& description);
  ~ToolApp() override;

  // A command shown under "Examples" in --help. Examples run from the project root after `make demo`
  // (tests/tools/test_examples.sh runs every one).
  ToolApp& example(const std::string& command);

  // Marks the options named ("-o", "--report") as naming files the tool writes. Before the work starts, run()
  // refuses two outputs that name one file, an output that is a file given to another option (what the user
  // gave is never overwritten), and an output that cannot be written (a folder, a folder that is read-only):
  // a run that would fail at its last file fails before its first.
  void outputs(std::initializer_list<const char*> names);
  // The same for options that name a folder the tool writes into (--out-dir).
  void output_folders(std::initializer_list<const char*> names);
  // Marks `option` as naming a folder whose files the tool reads (a COLMAP model): no output may be one of them.
  void input_folder(const char* name);

  // Parses, runs `body`, and returns the exit code: 0 done, 1 bad data or failed work, 2 wrong command line.
  int run(int argc, char** argv, const std::function<void()>& body);

 private:
  explicit ToolApp(std::unique_ptr<CLI::App> app);
  void check_outputs() const;

  std::unique_ptr<CLI::App> owned_app_;  // what Command refers to
  std::vector<std::string> examples_;
  std::vector<const CLI::Option*> outputs_;
  std::vector<const CLI::Option*> output_folders_;  // also in outputs_
  std::vector<const CLI::Option*> input_folders_;
  int threads_ = 0;
};

// A tool's JSON report: to the file `path` (atomically), or to stderr when `path` is empty (stdout carries data).
void write_report(const std::string& path, const nlohmann::json& report);

// One JSON line on stdout, flushed (tools that emit a line per item stream them).
void print_line(const nlohmann::json& line);

}  // namespace umbra::cli
