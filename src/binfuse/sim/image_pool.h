// Images of the simulator whose memory is reused from view to view. A multi-megabyte buffer that
// is freed goes back to the kernel (glibc trims or unmaps it) and the next view page-faults it in
// again: on the 2-core development VM a fresh 5 MB image costs about 20 ms of CPU in page faults,
// which made about 0.5 s of a full-scale view's 2.9 s of CPU. An image made here carries a
// cv::MatAllocator that keeps the buffer in a process-wide pool when the image's last header goes
// (wherever that happens, also in the caller), and hands it to the next image of the same byte
// size. The images are ordinary cv::Mat_ otherwise.
#pragma once

#include <opencv2/core.hpp>

namespace binfuse::sim {

// The pooling allocator (one per process; never destroyed, so images may outlive main's statics).
cv::MatAllocator* pool_allocator();

// A rows x cols image from the pool; its pixels are whatever the buffer's last user left.
template <class T>
cv::Mat_<T> pooled_image(int rows, int cols) {
  cv::Mat_<T> m;
  m.allocator = pool_allocator();
  m.create(rows, cols);
  return m;
}

// The same with every pixel set to `value`.
template <class T>
cv::Mat_<T> pooled_image(int rows, int cols, T value) {
  cv::Mat_<T> m = pooled_image<T>(rows, cols);
  m = value;
  return m;
}

// Bytes of freed buffers the pool holds now (for tests).
size_t pooled_bytes();

}  // namespace binfuse::sim
