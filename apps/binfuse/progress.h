// A progress bar on stderr for long runs; silent when stderr is not a terminal (logs, CI).
#pragma once

#include <chrono>
#include <cstddef>
#include <string>

namespace binfuse::cli {

class Progress {
 public:
  Progress(std::string label, size_t total);
  void step(const std::string& item = "");
  void done();
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

 private:
  std::string label_;
  size_t total_;
  size_t current_ = 0;
  bool enabled_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace binfuse::cli
