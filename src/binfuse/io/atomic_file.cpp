#include "binfuse/io/atomic_file.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <fstream>
#include <system_error>

#include "binfuse/core/error.h"

namespace binfuse::io {
namespace {

std::filesystem::path temporary_path_for(const std::filesystem::path& target) {
  std::filesystem::path tmp = target;
  tmp += ".tmp-" + std::to_string(::getpid());
  return tmp;
}

// Removes "<target>.tmp-<pid>" files left by processes that no longer run (a run killed while
// writing); a live process's file, or anything else, is left alone.
void remove_stale_temporaries(const std::filesystem::path& target) {
  std::error_code ec;
  const std::filesystem::path folder = target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
  const std::string prefix = target.filename().string() + ".tmp-";
  for (std::filesystem::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec))
    if (dead_writer_pid(it->path().filename().string(), prefix) > 0) std::filesystem::remove(it->path(), ec);
}

void write_all(const std::filesystem::path& path, const char* data, size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  require(static_cast<bool>(out), "cannot open the file for writing", path.string(),
          "check that the folder is writable");
  out.write(data, static_cast<std::streamsize>(size));
  out.flush();
  require(static_cast<bool>(out), "writing the file failed (disk full?)", path.string(),
          "free disk space or choose another output folder");
}

struct FolderProblem {
  std::string problem, fix;
};

// Why `folder` cannot be (made) an output folder; empty problem when it can, as far as can be told
// without creating it: it is a folder or does not exist, and the nearest folder on its path that
// exists is a folder (not a file) that this process may write into.
FolderProblem output_folder_problem(const std::filesystem::path& folder) {
  std::error_code ec;
  if (std::filesystem::exists(folder, ec) && !std::filesystem::is_directory(folder, ec))
    return {"the output folder is a file, not a folder",
            "give the path of a folder, which is created when missing, or move the file away"};
  std::filesystem::path existing = folder;
  while (!existing.empty() && !std::filesystem::exists(existing, ec)) existing = existing.parent_path();
  if (existing.empty()) existing = ".";
  if (!std::filesystem::is_directory(existing, ec))
    return {"cannot create the output folder: " + existing.string() + " is a file, not a folder",
            "give a path whose folders are folders or do not exist yet"};
  const bool writable = ::access(existing.c_str(), W_OK | X_OK) == 0;
  const int error = errno;
  if (!writable)
    return {"cannot write into the folder " + existing.string() + ": " + std::generic_category().message(error),
            "check the folder's permissions or choose another path"};
  return {};
}

std::string where_of(const std::filesystem::path& path, const std::string& what) {
  return what.empty() ? path.string() : what + " " + path.string();
}

}  // namespace

void check_output_folder(const std::filesystem::path& folder, const std::string& what) {
  require(!folder.empty(), "the output folder's name is empty", where_of(folder, what), "give a folder");
  const FolderProblem p = output_folder_problem(folder);
  require(p.problem.empty(), p.problem, where_of(folder, what), p.fix);
}

void create_output_folder(const std::filesystem::path& folder, const std::string& what) {
  check_output_folder(folder, what);
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (!ec) return;
  // Checked above and failed all the same: a race with another process, or a file system that
  // refuses new folders (/proc, a read-only mount, a full disk).
  const FolderProblem p = output_folder_problem(folder);
  require(p.problem.empty(), p.problem, where_of(folder, what), p.fix);
  throw Error("cannot create the output folder: " + ec.message(), where_of(folder, what),
              "choose a folder on a writable disk with free space");
}

Error error_from_filesystem_error(const std::filesystem::filesystem_error& e) {
  const std::string where = e.path1().string();
  // "filesystem error: cannot create directories: Not a directory [path]" -> the middle part.
  std::string problem = e.what();
  const std::string prefix = "filesystem error: ";
  if (problem.compare(0, prefix.size(), prefix) == 0) problem.erase(0, prefix.size());
  if (const size_t bracket = problem.find(" ["); bracket != std::string::npos) problem.erase(bracket);
  if (!where.empty() && problem.find("create director") != std::string::npos) {
    const FolderProblem p = output_folder_problem(e.path1());
    if (!p.problem.empty()) return Error(p.problem, where, p.fix);
    return Error("cannot create the output folder: " + e.code().message(), where,
                 "choose a folder on a writable disk with free space");
  }
  return Error(problem, where.empty() ? std::string("file system") : where,
               "check the path, its permissions and the free disk space");
}

long dead_writer_pid(const std::string& name, const std::string& prefix) {
  if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) return 0;
  const std::string digits = name.substr(prefix.size());
  if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) return 0;
  const auto pid = static_cast<pid_t>(std::stol(digits));
  return pid != ::getpid() && ::kill(pid, 0) == -1 && errno == ESRCH ? static_cast<long>(pid) : 0;
}

void write_file_atomically(const std::filesystem::path& target,
                           const std::function<void(const std::filesystem::path& tmp)>& writer) {
  require(!target.empty() && target.has_filename(), "output file name is empty", target.string(),
          "give a file name");
  std::error_code ec;
  const std::filesystem::path parent = target.parent_path();
  if (!parent.empty()) create_output_folder(parent, "");
  require(!std::filesystem::is_directory(target), "the output path is a folder", target.string(),
          "give a file name");
  remove_stale_temporaries(target);
  const std::filesystem::path tmp = temporary_path_for(target);
  try {
    writer(tmp);
    require(std::filesystem::is_regular_file(tmp), "the writer produced no file", tmp.string(),
            "this is a bug in binfuse; please report it");
    std::filesystem::rename(tmp, target, ec);
    require(!ec, "cannot move the finished file into place: " + ec.message(), target.string(),
            "check that the folder is writable");
  } catch (...) {
    std::filesystem::remove(tmp, ec);
    throw;
  }
}

void check_output_file(const std::filesystem::path& target, const std::string& flag,
                       const std::vector<std::string>& extensions) {
  const std::string where = flag.empty() ? target.string() : flag + " " + target.string();
  require(!target.empty() && target.has_filename(), "output file name is empty", where, "give a file name");
  if (!extensions.empty()) {
    std::string ext = target.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    std::string allowed;
    for (const auto& e : extensions) allowed += (allowed.empty() ? "" : " or ") + e;
    require(std::find(extensions.begin(), extensions.end(), ext) != extensions.end(),
            "the output must be a " + allowed + " file", where, "name it *" + extensions.front());
  }
  std::error_code ec;
  require(!std::filesystem::is_directory(target, ec), "the output path is a folder", where, "give a file name");
  // The target's folder, or where it would be created.
  const std::filesystem::path parent = target.parent_path().empty() ? std::filesystem::path(".") : target.parent_path();
  const FolderProblem p = output_folder_problem(parent);
  // A parent that is a file is the first file on the path: say so in the file's terms.
  if (std::filesystem::exists(parent, ec) && !std::filesystem::is_directory(parent, ec))
    throw Error("cannot create the output folder: " + parent.string() + " is a file, not a folder", where,
                "give a path whose folders are folders or do not exist yet");
  require(p.problem.empty(), p.problem, where, p.fix);
}

void write_bytes_atomically(const std::filesystem::path& target, const char* data, size_t size) {
  write_file_atomically(target, [&](const std::filesystem::path& tmp) { write_all(tmp, data, size); });
}

void write_bytes_atomically(const std::filesystem::path& target, const std::string& bytes) {
  write_bytes_atomically(target, bytes.data(), bytes.size());
}

void write_bytes_atomically(const std::filesystem::path& target, const std::vector<uint8_t>& bytes) {
  write_bytes_atomically(target, reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

std::string read_file_bytes(const std::filesystem::path& path, const std::string& what) {
  std::error_code ec;
  require(std::filesystem::exists(path, ec), what + " does not exist", path.string(),
          "check the path");
  require(!std::filesystem::is_directory(path, ec), what + " is a folder, not a file",
          path.string(), "give the path of a file");
  std::ifstream in(path, std::ios::binary);
  require(static_cast<bool>(in), "cannot open " + what + " for reading", path.string(),
          "check the file's permissions");
  std::string bytes;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  require(size >= 0, "cannot determine the size of " + what, path.string(), "check the file");
  bytes.resize(static_cast<size_t>(size));
  in.seekg(0, std::ios::beg);
  in.read(bytes.data(), size);
  require(static_cast<bool>(in) || in.gcount() == size, "reading " + what + " failed",
          path.string(), "check the file");
  return bytes;
}

}  // namespace binfuse::io
