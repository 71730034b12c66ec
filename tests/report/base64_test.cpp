// Base64 against RFC 4648's test vectors (section 10) and a binary round trip decoded here.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "binfuse/report/base64.h"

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

// An independent decoder (bit by bit) recovers every byte value.
std::vector<uint8_t> decode(const std::string& s) {
  const std::string table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<uint8_t> out;
  uint32_t bits = 0;
  int n = 0;
  for (const char c : s) {
    if (c == '=') break;
    bits = (bits << 6) | static_cast<uint32_t>(table.find(c));
    n += 6;
    if (n >= 8) {
      n -= 8;
      out.push_back(static_cast<uint8_t>((bits >> n) & 0xff));
    }
  }
  return out;
}

TEST(Base64, BinaryRoundTrip) {
  std::vector<uint8_t> bytes;
  for (int i = 0; i < 256 * 3 + 2; ++i) bytes.push_back(static_cast<uint8_t>((i * 37 + 11) & 0xff));
  const std::string e = base64_encode(bytes.data(), bytes.size());
  EXPECT_EQ(e.size() % 4, 0u);
  EXPECT_EQ(decode(e), bytes);
  const float f[2] = {1.0f, -2.5f};  // little-endian IEEE 754: 00 00 80 3f, 00 00 20 c0
  EXPECT_EQ(base64_encode(f, sizeof f), "AACAPwAAIMA=");
}

}  // namespace
}  // namespace binfuse::report
