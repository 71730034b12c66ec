// Thread-count control for oneTBB. binfuse's parallel code gives identical results for any
// thread count; this only bounds how many threads it uses.
#pragma once

#include <memory>

namespace binfuse {

// While alive, limits oneTBB to `threads` worker threads (0 = all hardware threads).
class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);
  ~ThreadLimit();
  ThreadLimit(const ThreadLimit&) = delete;
  ThreadLimit& operator=(const ThreadLimit&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

int hardware_threads();
// The threads oneTBB may use now: hardware_threads(), or fewer under a ThreadLimit. (A TSDF
// fusion's frame reader, SceneFusion::prefetch, runs on one thread more when this is >= 2.)
int allowed_threads();

}  // namespace binfuse
