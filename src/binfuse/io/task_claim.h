// Exclusive claims of named tasks in a folder shared by several processes (issue 16 item 4: two
// bench-recon processes, shards or identical runs by mistake, on one work folder). A claim is an
// exclusive flock(2) on <dir>/<name>.claim held for as long as the TaskClaim lives; the kernel
// drops it when the process ends in any way (SIGKILL included), so a killed run never leaves a
// claim that blocks the next one. The file holds "pid <n> on <host>" for messages only. Locks are
// those of the local file system (not NFS across machines).
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace binfuse::io {

class TaskClaim {
 public:
  // Claims `name` in `dir` (created when missing) without waiting: nullopt when another process
  // (or another TaskClaim of this one) holds it. Throws binfuse::Error naming the claim file when it
  // cannot be created or locked for another reason.
  static std::optional<TaskClaim> try_claim(const std::filesystem::path& dir, const std::string& name);
  // Claims `name`, waiting (polling every poll_ms) while another process holds it.
  static TaskClaim wait_for(const std::filesystem::path& dir, const std::string& name, int poll_ms = 500);

  TaskClaim(TaskClaim&& other) noexcept;
  TaskClaim& operator=(TaskClaim&& other) noexcept;
  TaskClaim(const TaskClaim&) = delete;
  TaskClaim& operator=(const TaskClaim&) = delete;
  ~TaskClaim();  // release()

  // Removes the claim file and drops the lock (idempotent).
  void release() noexcept;
  const std::filesystem::path& path() const { return path_; }

 private:
  TaskClaim(std::filesystem::path path, int fd) : path_(std::move(path)), fd_(fd) {}
  std::filesystem::path path_;
  int fd_ = -1;
};

// "pid <n> on <host>" of the process that holds the claim `name` in `dir`, "" when none does.
std::string claim_holder(const std::filesystem::path& dir, const std::string& name);

}  // namespace binfuse::io
