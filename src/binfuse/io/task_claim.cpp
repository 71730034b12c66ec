#include "binfuse/io/task_claim.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <thread>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <system_error>

#include "binfuse/core/error.h"

namespace binfuse::io {
namespace {

std::filesystem::path claim_path(const std::filesystem::path& dir, const std::string& name) {
  return dir / (name + ".claim");
}

std::string this_process() {
  std::array<char, 256> host{};
  if (::gethostname(host.data(), host.size() - 1) != 0) host[0] = '\0';
  return "pid " + std::to_string(::getpid()) + " on " + std::string(host.data());
}

// Same file: the descriptor's inode is the one the path names now. A claim released (unlinked)
// between our open and our lock leaves us locking a file nobody else will see: retry then.
bool still_linked(int fd, const std::filesystem::path& path) {
  struct stat by_fd{}, by_path{};
  if (::fstat(fd, &by_fd) != 0 || ::stat(path.c_str(), &by_path) != 0) return false;
  return by_fd.st_dev == by_path.st_dev && by_fd.st_ino == by_path.st_ino;
}

}  // namespace

std::optional<TaskClaim> TaskClaim::try_claim(const std::filesystem::path& dir, const std::string& name) {
  const std::filesystem::path path = claim_path(dir, name);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  require(!ec, "cannot create the claims folder: " + ec.message(), dir.string(),
          "check the work folder's permissions and free space");
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0)
      throw Error(std::string("cannot open the claim file: ") + std::strerror(errno), path.string(),
                  "check the work folder's permissions and free space");
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      ::close(fd);
      if (err == EWOULDBLOCK) return std::nullopt;
      throw Error(std::string("cannot lock the claim file: ") + std::strerror(err), path.string(),
                  "use a work folder on a local file system (claims are flock(2) locks)");
    }
    if (!still_linked(fd, path)) {  // released by its holder meanwhile: claim the new file
      ::close(fd);
      continue;
    }
    const std::string who = this_process();
    if (::ftruncate(fd, 0) == 0) {
      const ssize_t written = ::pwrite(fd, who.data(), who.size(), 0);
      (void)written;  // the content is for messages only
    }
    return TaskClaim(path, fd);
  }
  throw Error("the claim file kept changing under 100 attempts", path.string(),
              "check that no other program deletes files in the claims folder");
}

TaskClaim TaskClaim::wait_for(const std::filesystem::path& dir, const std::string& name, int poll_ms) {
  for (;;) {
    if (std::optional<TaskClaim> claim = try_claim(dir, name)) return std::move(*claim);
    std::this_thread::sleep_for(std::chrono::milliseconds(std::max(1, poll_ms)));
  }
}

TaskClaim::TaskClaim(TaskClaim&& other) noexcept : path_(std::move(other.path_)), fd_(other.fd_) { other.fd_ = -1; }

TaskClaim& TaskClaim::operator=(TaskClaim&& other) noexcept {
  if (this != &other) {
    release();
    path_ = std::move(other.path_);
    fd_ = other.fd_;
    other.fd_ = -1;
  }
  return *this;
}

TaskClaim::~TaskClaim() { release(); }

void TaskClaim::release() noexcept {
  if (fd_ < 0) return;
  // Unlink while still holding the lock, so that nobody can lock this inode and believe it holds
  // the live claim (try_claim checks that the path still names the inode it locked).
  ::unlink(path_.c_str());
  ::close(fd_);
  fd_ = -1;
}

std::string claim_holder(const std::filesystem::path& dir, const std::string& name) {
  const std::filesystem::path path = claim_path(dir, name);
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return "";
  std::string who;
  if (::flock(fd, LOCK_SH | LOCK_NB) != 0) {  // held
    std::array<char, 300> buffer{};
    const ssize_t n = ::pread(fd, buffer.data(), buffer.size() - 1, 0);
    who = n > 0 ? std::string(buffer.data(), static_cast<size_t>(n)) : "another process";
  }
  ::close(fd);
  return who;
}

}  // namespace binfuse::io
