// Helpers shared by the tests: where the real data lives, temporary folders.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

namespace binfuse::test {

inline std::filesystem::path shared_data() { return BINFUSE_SHARED_DATA_DIR; }

// Skips the current test with a reason when ../shared/data/<sub> is absent.
#define BINFUSE_REQUIRE_SHARED_DATA(sub)                                                   \
  do {                                                                                     \
    if (!std::filesystem::exists(::binfuse::test::shared_data() / (sub)))                 \
      GTEST_SKIP() << "real data folder " << (::binfuse::test::shared_data() / (sub))     \
                   << " is absent (it lives in ../shared/data beside the checkout)";       \
  } while (0)

// A fresh temporary folder, removed when the object goes out of scope.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("binfuse_test_" + std::to_string(rd()) + "_" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

// Base64 (RFC 4648) decoded bit by bit: the tests' own decoder, independent of binfuse::report.
inline std::vector<uint8_t> base64_decode(const std::string& s) {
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

}  // namespace binfuse::test
