#include "binfuse/core/parallel.h"

#include <tbb/global_control.h>
#include <tbb/info.h>

#include <algorithm>

#include "binfuse/core/error.h"

namespace binfuse {

struct ThreadLimit::Impl {
  std::unique_ptr<tbb::global_control> control;
};

ThreadLimit::ThreadLimit(int threads) : impl_(std::make_unique<Impl>()) {
  require(threads >= 0, "thread count must be >= 0", "threads", "use 0 for all cores");
  if (threads > 0)
    impl_->control = std::make_unique<tbb::global_control>(
        tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
}

ThreadLimit::~ThreadLimit() = default;

int hardware_threads() { return tbb::info::default_concurrency(); }

int allowed_threads() {
  return static_cast<int>(std::min<size_t>(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism),
                                           static_cast<size_t>(hardware_threads())));
}

}  // namespace binfuse
