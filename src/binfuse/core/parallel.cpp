#include "binfuse/core/parallel.h"

#include <tbb/global_control.h>
#include <tbb/info.h>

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

}  // namespace binfuse
