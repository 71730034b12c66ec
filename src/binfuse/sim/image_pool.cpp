#include "binfuse/sim/image_pool.h"

#include <algorithm>
#include <mutex>
#include <utility>
#include <vector>

namespace binfuse::sim {

namespace {

// About two full-scale views' worth of images (a view makes some 120 MB of them, most of which
// are freed and reused within the view), so a process never holds much more than it used.
constexpr size_t kPoolCapBytes = size_t{256} << 20;

// Freed buffers by byte size, reused for images of exactly that size (a view's images come in a
// few sizes: 1280 x 1024 x 1 and x 4 bytes at full scale).
class PoolAllocator final : public cv::MatAllocator {
 public:
  cv::UMatData* allocate(int dims, const int* sizes, int type, void* data, size_t* step,
                         cv::AccessFlag flags, cv::UMatUsageFlags usage) const override {
    // Wrapping caller-owned memory is the standard allocator's business.
    if (data) return cv::Mat::getStdAllocator()->allocate(dims, sizes, type, data, step, flags, usage);
    // Dense layout: each dimension's step is the size of one element of the next.
    auto total = static_cast<size_t>(CV_ELEM_SIZE(type));
    for (int i = dims - 1; i >= 0; --i) {
      if (step) step[i] = total;
      total *= static_cast<size_t>(sizes[i]);
    }
    auto* u = new cv::UMatData(this);
    u->data = u->origdata = static_cast<uchar*>(take(total));
    u->size = total;
    return u;
  }

  bool allocate(cv::UMatData* u, cv::AccessFlag, cv::UMatUsageFlags) const override { return u != nullptr; }

  void deallocate(cv::UMatData* u) const override {
    if (!u) return;
    CV_Assert(u->urefcount == 0 && u->refcount == 0);
    if (!(u->flags & cv::UMatData::USER_ALLOCATED)) give(u->origdata, u->size);
    delete u;
  }

  size_t bytes() const {
    const std::lock_guard lock(mutex_);
    return bytes_;
  }

 private:
  void* take(size_t size) const {
    {
      const std::lock_guard lock(mutex_);
      const auto it = std::find_if(free_.begin(), free_.end(), [&](const auto& f) { return f.first == size; });
      if (it != free_.end()) {
        void* p = it->second;
        *it = free_.back();
        free_.pop_back();
        bytes_ -= size;
        return p;
      }
    }
    return cv::fastMalloc(size);
  }

  void give(void* p, size_t size) const {
    {
      const std::lock_guard lock(mutex_);
      if (bytes_ + size <= kPoolCapBytes) {
        free_.emplace_back(size, p);
        bytes_ += size;
        return;
      }
    }
    cv::fastFree(p);
  }

  mutable std::mutex mutex_;
  mutable std::vector<std::pair<size_t, void*>> free_;
  mutable size_t bytes_ = 0;
};

}  // namespace

cv::MatAllocator* pool_allocator() {
  static auto* allocator = new PoolAllocator;  // intentionally leaked: see the header
  return allocator;
}

size_t pooled_bytes() { return static_cast<PoolAllocator*>(pool_allocator())->bytes(); }

}  // namespace binfuse::sim
