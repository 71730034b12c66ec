// Helpers shared by the tests: where the real data lives, temporary folders.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>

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

}  // namespace binfuse::test
