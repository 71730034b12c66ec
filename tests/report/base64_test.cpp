// Base64 against RFC 4648's test vectors (section 10) and a binary round trip through the tests' own decoder.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "binfuse/report/base64.h"
#include "test_support.h"

namespace binfuse::report {
namespace {

TEST(Base64, Rfc4648Vectors) {
  EXPECT_EQ(base64_encode(std::string("")), "");
  EXPECT_EQ(base64_encode(std::string("f")), "Zg==");
  EXPECT_EQ(base64_encode(std::string("fo")), "Zm8=");
  EXPECT_EQ(base64_encode(std::string("foo")), "Zm9v");
  EXPECT_EQ(base64_encode(std::string("foob")), "Zm9vYg==");
  EXPECT_EQ(base64_encode(std::string("fooba")), "Zm9vYmE=");
  EXPECT_EQ(base64_encode(std::string("foobar")), "Zm9vYmFy");
}


TEST(Base64, BinaryRoundTrip) {
  std::vector<uint8_t> bytes;
  for (int i = 0; i < 256 * 3 + 2; ++i) bytes.push_back(static_cast<uint8_t>((i * 37 + 11) & 0xff));
  const std::string e = base64_encode(bytes.data(), bytes.size());
  EXPECT_EQ(e.size() % 4, 0u);
  EXPECT_EQ(test::base64_decode(e), bytes);  // the tests' own decoder
  const float f[2] = {1.0f, -2.5f};  // little-endian IEEE 754: 00 00 80 3f, 00 00 20 c0
  EXPECT_EQ(base64_encode(f, sizeof f), "AACAPwAAIMA=");
}

}  // namespace
}  // namespace binfuse::report
