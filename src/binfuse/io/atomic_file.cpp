#include "binfuse/io/atomic_file.h"

#include <unistd.h>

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
