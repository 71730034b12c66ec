#include "progress.h"

#include <unistd.h>

#include <cstdio>

namespace binfuse::cli {

Progress::Progress(std::string label, size_t total)
    : label_(std::move(label)), total_(total), enabled_(isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()) {}

void Progress::step(const std::string& item) {
  ++current_;
  if (!enabled_ || total_ == 0) return;
  constexpr int kWidth = 30;
  const double fraction = static_cast<double>(current_) / static_cast<double>(total_);
  const int filled = static_cast<int>(fraction * kWidth);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double eta = fraction > 0 ? elapsed / fraction - elapsed : 0.0;
  std::fprintf(stderr, "\r%s [%s%s] %zu/%zu %5.1fs eta %5.1fs %-20.20s", label_.c_str(),
               std::string(static_cast<size_t>(filled), '#').c_str(),
               std::string(static_cast<size_t>(kWidth - filled), '.').c_str(), current_, total_, elapsed, eta,
               item.c_str());
  std::fflush(stderr);
}

void Progress::done() {
  if (enabled_ && !finished_) std::fprintf(stderr, "\r%*s\r", 100, "");
  finished_ = true;
}

Progress::~Progress() { done(); }

}  // namespace binfuse::cli
