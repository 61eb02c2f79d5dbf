#pragma once
// Outputs are written under a temporary name and renamed into place on commit, so a failed or killed run never
// leaves a file that make would take for finished, and an existing file is only replaced by a complete one.
// What a rename would destroy is written through instead: a path that is a symbolic link replaces the file the
// link reaches (the link is kept; a dangling link's file is made), and one that reaches a named pipe, a device
// (/dev/stdout, /dev/null) or anything else that is not a regular file, or lies under /dev or /proc, is opened
// and written as it is (no temporary: a stream cannot be taken back). A path that is an input of the run
// (core/input_files) is refused.
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

namespace umbra {

class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path target);
  ~AtomicFile();  // removes the temporary when commit() was not reached
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // The name to write to (same folder as the target, so the rename is atomic; the target itself when it is
  // written through).
  const std::filesystem::path& temp_path() const { return temp_; }
  const std::filesystem::path& target() const { return target_; }
  bool written_through() const { return temp_ == replaced_; }
  void commit();

 private:
  std::filesystem::path target_;    // as the user named it, for messages
  std::filesystem::path replaced_;  // the file the rename replaces: the target, or where its symbolic links lead
  std::filesystem::path temp_;
  bool committed_ = false;
  int slot_ = -1;  // where a signal handler finds the temporary
};

// From then on SIGTERM, SIGINT, SIGHUP, SIGQUIT and SIGPIPE remove the temporaries being written before the
// process ends as the signal says (a killed run leaves neither a half file nor a stray NAME.tmpPID). SIGKILL
// cannot be caught: it leaves the temporary, never a half target. SIGXFSZ is ignored: a file past the size limit
// fails its write, which is an error like a full disk.
void remove_temporaries_on_signals();

// Throws umbra::Error, before anything is written, where an AtomicFile at `target` would fail to be made: the
// path (or where its links lead) is a folder, or the nearest existing folder above it is not a folder or cannot
// be written ("PATH: cannot write in FOLDER: Permission denied"). Streams and devices pass.
void check_can_write(const std::filesystem::path& target);
// The same for a folder a tool writes files into (made with its parents when missing).
void check_can_write_into(const std::filesystem::path& folder);

// The folder and its parents, as std::filesystem::create_directories, with an error that names the folder first
// and says why ("PATH: cannot create the folder: Permission denied"). An empty path is the current folder.
void create_folders(const std::filesystem::path& folder);

// Text output to a file (atomically) or to stdout when the path is empty or "-".
class TextOutput {
 public:
  explicit TextOutput(const std::string& path);
  std::ostream& stream();
  void commit();

 private:
  bool to_stdout_;
  std::unique_ptr<AtomicFile> file_;
  std::ofstream out_;
};

}  // namespace umbra
