// io::TaskClaim against what the claims must guarantee: one holder at a time (also two claims in
// one process), a released claim leaves no file and can be taken again, and the claim of a process
// killed with SIGKILL is free at once (no stale claim to clean up by hand).
#include "binfuse/io/task_claim.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "test_support.h"

namespace binfuse::io {
namespace {

namespace fs = std::filesystem;

TEST(TaskClaim, OneHolderAtATimeAndAReleasedClaimLeavesNoFile) {
  test::TempDir tmp;
  const fs::path dir = tmp / "claims";
  std::optional<TaskClaim> a = TaskClaim::try_claim(dir, "test-Gear_Scene_2");
  ASSERT_TRUE(a.has_value());
  EXPECT_TRUE(fs::exists(dir / "test-Gear_Scene_2.claim"));
  EXPECT_FALSE(TaskClaim::try_claim(dir, "test-Gear_Scene_2").has_value());  // held, even by this process
  EXPECT_TRUE(TaskClaim::try_claim(dir, "test-Gear_Scene_3").has_value());   // another name is free
  EXPECT_EQ(claim_holder(dir, "test-Gear_Scene_2"), "pid " + std::to_string(::getpid()) + " on " + [] {
    char host[256] = {};
    ::gethostname(host, sizeof host - 1);
    return std::string(host);
  }());
  a->release();
  EXPECT_FALSE(fs::exists(dir / "test-Gear_Scene_2.claim"));
  EXPECT_EQ(claim_holder(dir, "test-Gear_Scene_2"), "");
  std::optional<TaskClaim> b = TaskClaim::try_claim(dir, "test-Gear_Scene_2");
  EXPECT_TRUE(b.has_value());
  TaskClaim moved = std::move(*b);  // the moved-from claim releases nothing
  b.reset();
  EXPECT_FALSE(TaskClaim::try_claim(dir, "test-Gear_Scene_2").has_value());
}

TEST(TaskClaim, TheClaimOfAKilledProcessIsFreeAtOnce) {
  test::TempDir tmp;
  const fs::path dir = tmp / "claims";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const auto claim = TaskClaim::try_claim(dir, "simulate-Zigzag_Scene_1");
    if (!claim) ::_exit(3);
    for (;;) ::pause();  // holds it until killed
  }
  // Wait until the child holds it (at most 10 s).
  bool held = false;
  for (int i = 0; i < 1000 && !held; ++i) {
    held = claim_holder(dir, "simulate-Zigzag_Scene_1") == "pid " + std::to_string(child) + " on " + [] {
      char host[256] = {};
      ::gethostname(host, sizeof host - 1);
      return std::string(host);
    }();
    if (!held) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(held);
  EXPECT_FALSE(TaskClaim::try_claim(dir, "simulate-Zigzag_Scene_1").has_value());
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  // The file is still there (the child never released), but nobody holds it.
  EXPECT_TRUE(fs::exists(dir / "simulate-Zigzag_Scene_1.claim"));
  EXPECT_EQ(claim_holder(dir, "simulate-Zigzag_Scene_1"), "");
  EXPECT_TRUE(TaskClaim::try_claim(dir, "simulate-Zigzag_Scene_1").has_value());
}

TEST(TaskClaim, WaitForReturnsOnceTheHolderReleases) {
  test::TempDir tmp;
  const fs::path dir = tmp / "claims";
  std::optional<TaskClaim> first = TaskClaim::try_claim(dir, "bench-json");
  ASSERT_TRUE(first.has_value());
  const auto t0 = std::chrono::steady_clock::now();
  std::thread releaser([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    first->release();
  });
  const TaskClaim second = TaskClaim::wait_for(dir, "bench-json", 10);
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  releaser.join();
  EXPECT_GE(waited, 0.19);
  EXPECT_EQ(claim_holder(dir, "bench-json").substr(0, 4), "pid ");
}

}  // namespace
}  // namespace binfuse::io
