#pragma once
// Every file a run reads or will read, so that no output of the same run can replace one: a render named like a
// photo its views file lists, an overlay written over a source image, a cache over the mesh it was made from.
// Readers register what they open (open_input); loaders of files that name other files (a views file's photos,
// sensor and platform files) declare those before any output is claimed; the writers (OutputNames::claim and
// AtomicFile) refuse a path that is registered, by spelling and by device and inode (hard links).
#include <optional>
#include <string>

namespace umbra {

// The registry is a run's: a tool turns it on for its one run (cli::ToolApp); a program that uses the library
// for many tasks (the unit tests) writes and reads its own files freely while it is off. Off by default.
void guard_inputs(bool on);

// Refuses a path that exists and is not a regular file (a folder, a FIFO, a device such as /dev/zero: reading
// one would block or never end): "PATH: WHAT: not a regular file (a named pipe)". A missing path is left to
// the reader's own "cannot open". Then registers the path as an input of the run.
void open_input(const std::string& path, const std::string& what);

// Registers `path` as an input of the run without looking at it; `role` says whose it is, for the message
// ("the photo of view 'x.png'").
void declare_input(const std::string& path, const std::string& role);

// The role of the input at `path` (any spelling of it, or a hard link to it), if the run has one there.
std::optional<std::string> input_at(const std::string& path);

// Throws umbra::Error when `path` is an input of the run: "PATH: would overwrite ROLE, an input of this run".
void refuse_overwriting_input(const std::string& path);

}  // namespace umbra
