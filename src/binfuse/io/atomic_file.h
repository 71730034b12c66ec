// Atomic file output: a writer fills "<name>.tmp-<pid>" beside the target, which is then renamed
// onto the target, so a failure (exception, crash, full disk) never leaves a half-written file
// under the target's name (DESIGN.md, "Errors"; issue 2, bad input).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "binfuse/core/error.h"

namespace binfuse::io {

// Calls writer(tmp) with tmp = target's folder / (target's file name + ".tmp-<pid>"), then renames
// tmp onto target. Creates the target's parent folders when missing. When writer throws, tmp is
// removed and the exception is rethrown; the target is left as it was. Temporary files of the same
// target left by processes that no longer run (killed mid-write) are removed first. Throws binfuse::Error naming
// the target when the folder cannot be created, the writer left no file, or the rename fails.
void write_file_atomically(const std::filesystem::path& target,
                           const std::function<void(const std::filesystem::path& tmp)>& writer);

// Checks, before any work, that write_file_atomically(target, ...) can succeed later, so that a
// command refuses a bad output path before it computes or writes anything (docs/reliability.md,
// F1, F3): target names a file (not a folder) whose lower-case extension is one of `extensions`
// (with the dot, e.g. ".ply"; empty: any), and its folder exists or can be created (the nearest
// existing ancestor is a writable folder, not a file). Creates and writes nothing. Throws
// binfuse::Error naming `flag` and the path ("--mesh out/m.ply").
void check_output_file(const std::filesystem::path& target, const std::string& flag,
                       const std::vector<std::string>& extensions = {});

// Output folders (docs/reliability.md, F7). `what` names the folder in the message: the flag the
// user typed ("--out", "--work") or a description; the error's where is "<what> <folder>" (the
// folder alone when `what` is empty). check_output_folder checks, creating nothing, that
// create_output_folder(folder, ...) can succeed: folder is a folder or does not exist, and its
// nearest existing ancestor is a writable folder, not a file. create_output_folder checks the same,
// then creates the folder and its parents. Both throw binfuse::Error naming the path that is in
// the way (a file, a folder without write permission, a file system that refuses new folders) and
// what to do, instead of the bare "filesystem error: cannot create directories: Not a directory".
void check_output_folder(const std::filesystem::path& folder, const std::string& what);
void create_output_folder(const std::filesystem::path& folder, const std::string& what);

// The binfuse::Error for a std::filesystem::filesystem_error that escaped a caller (the CLI's
// last resort): names e.path1() as the where, and for a folder that could not be created, the part
// of the path in the way and what to do (as create_output_folder).
Error error_from_filesystem_error(const std::filesystem::filesystem_error& e);

// For a file or folder name "<prefix><pid>" left by a writer that no longer runs (killed mid-write):
// that pid; 0 when the name has another form, or the pid is this process's or still runs. The one
// rule for leftovers of killed writers (temporary files here, staging scene folders in robi.h).
long dead_writer_pid(const std::string& name, const std::string& prefix);

// Writes bytes to target atomically (via write_file_atomically); Error naming the file on failure.
void write_bytes_atomically(const std::filesystem::path& target, const char* data, size_t size);
void write_bytes_atomically(const std::filesystem::path& target, const std::string& bytes);
void write_bytes_atomically(const std::filesystem::path& target, const std::vector<uint8_t>& bytes);

// Reads a whole file. Throws binfuse::Error naming the file when it is missing, a folder ("<what>
// is a folder, not a file", never a stream's "basic_filebuf::underflow … Is a directory"), or
// unreadable. `what` names the kind of file in the message ("depth image", "PLY file", ...).
std::string read_file_bytes(const std::filesystem::path& path, const std::string& what);

}  // namespace binfuse::io
