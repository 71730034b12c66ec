#include "binfuse/sim/image_pool.h"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "binfuse/core/image.h"

namespace binfuse::sim {
namespace {

TEST(ImagePool, AFreedImagesBufferServesTheNextImageOfItsSize) {
  const uchar* first = nullptr;
  {
    FloatImage a = pooled_image(37, 53, 1.5f);
    EXPECT_EQ(a(36, 52), 1.5f);
    first = a.data;
  }
  const size_t held = pooled_bytes();
  EXPECT_GE(held, 37u * 53u * sizeof(float));
  cv::Mat_<int32_t> b = pooled_image(37, 53, int32_t{-1});  // same byte size, other type
  EXPECT_EQ(b.data, first);
  EXPECT_EQ(b(0, 0), -1);
  EXPECT_EQ(pooled_bytes(), held - 37u * 53u * sizeof(float));
  GrayImage c = pooled_image(37, 53, uint8_t{7});  // other size: a new buffer
  EXPECT_NE(c.data, first);
}

TEST(ImagePool, SharedHeadersKeepTheBufferUntilTheLastGoes) {
  FloatImage kept;
  const uchar* data = nullptr;
  {
    FloatImage a = pooled_image(11, 13, 2.0f);
    kept = a;  // shares the buffer
    data = a.data;
  }
  FloatImage other = pooled_image(11, 13, 3.0f);  // must not get the buffer `kept` still uses
  EXPECT_NE(other.data, data);
  EXPECT_EQ(kept(10, 12), 2.0f);
  const FloatImage copy = kept.clone();  // ordinary OpenCV operations work as usual
  EXPECT_EQ(cv::norm(copy, kept, cv::NORM_INF), 0.0);
}

TEST(ImagePool, ThreadsTakeAndGiveBuffersSafely) {
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([t] {
      for (int i = 0; i < 200; ++i) {
        FloatImage a = pooled_image(64 + (i % 3), 48, static_cast<float>(t));
        ASSERT_EQ(a(5, 5), static_cast<float>(t));
      }
    });
  for (auto& th : threads) th.join();
}

}  // namespace
}  // namespace binfuse::sim
