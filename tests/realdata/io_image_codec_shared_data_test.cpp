// Every PNG and BMP of the shared real data (7-Scenes depth and colour, Middlebury pairs and
// disparities, the ROBI sample's pattern images) decodes with binfuse's codecs exactly as OpenCV's
// imgcodecs decodes it, and binfuse's PNG / BMP writer gives back OpenCV's bytes for it.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "binfuse/io/atomic_file.h"
#include "binfuse/io/image_codec.h"
#include "test_support.h"

namespace binfuse::io {
namespace {

TEST(ImageCodecRealData, EverySharedImageDecodesAsOpenCvDecodesIt) {
  BINFUSE_REQUIRE_SHARED_DATA("");
  int png = 0, bmp = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(test::shared_data())) {
    const std::string ext = entry.path().extension().string();
    if (!entry.is_regular_file() || (ext != ".png" && ext != ".bmp")) continue;
    const std::string bytes = read_file_bytes(entry.path(), "image");
    const cv::Mat peer = cv::imdecode(std::vector<uint8_t>(bytes.begin(), bytes.end()), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(peer.empty()) << entry.path();
    const DecodedImage ours = ext == ".png" ? decode_png(bytes) : decode_bmp(bytes);
    ASSERT_TRUE(ours.problem.empty()) << entry.path() << ": " << ours.problem;
    ASSERT_EQ(ours.image.type(), peer.type()) << entry.path();
    ASSERT_EQ(ours.image.size(), peer.size()) << entry.path();
    cv::Mat diff;
    cv::compare(ours.image.reshape(1), peer.reshape(1), diff, cv::CMP_NE);
    EXPECT_EQ(cv::countNonZero(diff), 0) << entry.path();
    std::vector<uint8_t> theirs;
    ASSERT_TRUE(cv::imencode(ext, peer, theirs));
    EXPECT_EQ(ext == ".png" ? encode_png(peer, "test") : encode_bmp(peer, "test"), theirs) << entry.path();
    ++(ext == ".png" ? png : bmp);
  }
  // The shared data holds 112 PNGs and 8 BMPs (if it grows, more are checked).
  EXPECT_GE(png, 100);
  EXPECT_GE(bmp, 8);
}

}  // namespace
}  // namespace binfuse::io
