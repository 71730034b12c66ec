// Shared by the fuzz harnesses (fuzz/*_fuzz.cpp, docs/reliability.md). Each harness defines
// LLVMFuzzerTestOneInput: it hands the input to one reader of binfuse and accepts only one outcome
// besides success, a binfuse::Error (the clear what / where / fix message every bad input must
// get). Anything else (another exception, a crash, a sanitizer report, a hang) is a bug. The same
// harness is built twice: with libFuzzer (make fuzz, clang), and into fuzz_replay (replay_main.cpp,
// the entry point renamed binfuse_fuzz_<name>) whose ctest runs it over its corpus in
// fuzz/corpus/<name>/ (make test).
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "binfuse/core/error.h"
#include "binfuse/core/hash.h"

namespace binfuse::fuzz {

// A folder of this process under the system temp folder (created once, kept: the harness runs
// millions of times; the files in it are overwritten).
inline const std::filesystem::path& work_dir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("binfuse-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline void write_bytes(const std::filesystem::path& path, const uint8_t* data, size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

// The input as a file named `name` in work_dir().
inline std::filesystem::path input_file(const std::string& name, const uint8_t* data, size_t size) {
  const auto path = work_dir() / name;
  write_bytes(path, data, size);
  return path;
}

// Formats that end in an FNV-1a checksum of everything before it (volume, PPF model, observation
// cache): the input is taken as the body and the checksum appended, so that the fuzzer reaches the
// parser behind the check instead of only the check.
inline std::string with_checksum(const uint8_t* data, size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  const uint64_t c = fnv1a(bytes.data(), bytes.size());
  bytes.append(reinterpret_cast<const char*>(&c), sizeof(c));
  return bytes;
}

// Runs fn; a binfuse::Error is the accepted answer to bad input, everything else escapes.
template <typename Fn>
int accept_errors(Fn fn) {
  try {
    fn();
  } catch (const Error&) {
  }
  return 0;
}

}  // namespace binfuse::fuzz
