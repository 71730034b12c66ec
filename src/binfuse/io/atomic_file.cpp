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

}  // namespace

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
  if (!parent.empty()) {
    std::filesystem::create_directories(parent, ec);
    require(!ec, "cannot create the output folder: " + ec.message(), parent.string(),
            "check the path and its permissions");
  }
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
  // The nearest folder on the path that exists: the target's folder, or where it would be created.
  std::filesystem::path existing = target.parent_path();
  while (!existing.empty() && !std::filesystem::exists(existing, ec)) existing = existing.parent_path();
  if (existing.empty()) existing = ".";
  require(std::filesystem::is_directory(existing, ec),
          "cannot create the output folder: " + existing.string() + " is a file, not a folder", where,
          "give a path whose folders are folders (or do not exist yet)");
  const bool writable = ::access(existing.c_str(), W_OK | X_OK) == 0;
  const int error = errno;
  require(writable, "cannot write into the folder " + existing.string() + ": " + std::generic_category().message(error),
          where, "check the folder's permissions or choose another path");
}

void write_bytes_atomically(const std::filesystem::path& target, const std::string& bytes) {
  write_file_atomically(target, [&](const std::filesystem::path& tmp) {
    write_all(tmp, bytes.data(), bytes.size());
  });
}

void write_bytes_atomically(const std::filesystem::path& target, const std::vector<uint8_t>& bytes) {
  write_file_atomically(target, [&](const std::filesystem::path& tmp) {
    write_all(tmp, reinterpret_cast<const char*>(bytes.data()), bytes.size());
  });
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
