// Integration (issue 16 item 2): outputs survive a killed or failing run. `binfuse fuse` is killed
// with SIGKILL at seeded random moments over its whole run while it replaces an existing mesh: the
// file is always either the old mesh or the new one, byte for byte; the temporary file a killed run
// leaves is removed by the next run. A write past a file-size limit (ulimit -f) fails with an error
// naming the file and leaves the old one intact.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <random>
#include <thread>

#include "binfuse/io/atomic_file.h"
#include "cli_runner.h"
#include "test_support.h"

namespace binfuse {
namespace {

namespace fs = std::filesystem;

std::string bytes_of(const fs::path& p) { return fs::exists(p) ? io::read_file_bytes(p, "mesh") : std::string(); }

std::vector<fs::path> temporaries_of(const fs::path& target) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(target.parent_path()))
    if (e.path().filename().string().rfind(target.filename().string() + ".tmp-", 0) == 0) out.push_back(e.path());
  return out;
}

// Starts `binfuse <args>` (output discarded) and returns its pid.
pid_t spawn_binfuse(const std::string& args) {
  const std::string cmd = "exec " + std::string(BINFUSE_BINARY_PATH) + " " + args + " > /dev/null 2>&1";
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

TEST(CliCrashSafety, AKilledFuseLeavesTheOldOrTheNewMeshNeverAHalfWrittenOne) {
  test::TempDir dir;
  ASSERT_EQ(test::run_binfuse("analytic-scene --out " + (dir / "data").string() + " --views 4 --scale 0.5").status, 0);
  const fs::path scene = dir / "data" / "Analytic" / "Scene_1";
  const fs::path out = dir / "out.ply", reference = dir / "new.ply";
  const std::string old_args = "fuse " + scene.string() + " --voxel-mm 3 --truncation-mm 9 --out ";
  const std::string new_args = "fuse " + scene.string() + " --voxel-mm 1 --truncation-mm 3 --out ";
  ASSERT_EQ(test::run_binfuse(old_args + out.string()).status, 0);
  const std::string old_mesh = bytes_of(out);
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(test::run_binfuse(new_args + reference.string()).status, 0);
  const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string new_mesh = bytes_of(reference);
  ASSERT_NE(old_mesh, new_mesh);

  std::mt19937 rng(16);
  std::uniform_real_distribution<double> moment(0.3 * run_s, 1.5 * run_s);
  int old_seen = 0, new_seen = 0, killed = 0;
  for (int attempt = 0; attempt < 10; ++attempt) {
    if (bytes_of(out) != old_mesh) io::write_bytes_atomically(out, old_mesh);
    const pid_t pid = spawn_binfuse(new_args + out.string());
    ASSERT_GT(pid, 0);
    std::this_thread::sleep_for(std::chrono::duration<double>(moment(rng)));
    killed += kill(pid, SIGKILL) == 0 ? 1 : 0;
    int status = 0;
    waitpid(pid, &status, 0);
    const std::string now = bytes_of(out);
    ASSERT_TRUE(now == old_mesh || now == new_mesh) << "attempt " << attempt << ": " << now.size() << " bytes";
    old_seen += now == old_mesh ? 1 : 0;
    new_seen += now == new_mesh ? 1 : 0;
  }
  EXPECT_GT(killed, 0);
  EXPECT_GT(old_seen, 0);  // some kills landed before the rename
  EXPECT_GT(new_seen, 0);  // and some runs finished first
  // The next complete run replaces the mesh and removes what killed runs left.
  ASSERT_EQ(test::run_binfuse(new_args + out.string()).status, 0);
  EXPECT_EQ(bytes_of(out), new_mesh);
  EXPECT_TRUE(temporaries_of(out).empty());
  std::cout << "kills " << killed << ", old mesh after " << old_seen << ", new mesh after " << new_seen << "\n";
}

TEST(CliCrashSafety, AWritePastTheFileSizeLimitFailsNamingTheFileAndKeepsTheOldOne) {
  test::TempDir dir;
  ASSERT_EQ(test::run_binfuse("analytic-scene --out " + (dir / "data").string() + " --views 2 --scale 0.25").status, 0);
  const fs::path scene = dir / "data" / "Analytic" / "Scene_1";
  const fs::path out = dir / "out.ply";
  io::write_bytes_atomically(out, std::string("ply\nold file\n"));
  // 8 KiB: far less than the mesh.
  const std::string cmd = "sh -c 'ulimit -f 8; exec " + std::string(BINFUSE_BINARY_PATH) + " fuse " + scene.string() +
                          " --voxel-mm 2 --truncation-mm 6 --out " + out.string() + "' 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  char buf[4096];
  for (size_t n; (n = fread(buf, 1, sizeof buf, pipe)) > 0;) output.append(buf, n);
  const int status = pclose(pipe);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by a signal: " << output;
  EXPECT_EQ(WEXITSTATUS(status), 2) << output;
  EXPECT_NE(output.find("out.ply"), std::string::npos) << output;
  EXPECT_NE(output.find("writing the file failed"), std::string::npos) << output;
  EXPECT_EQ(bytes_of(out), "ply\nold file\n");
  EXPECT_TRUE(temporaries_of(out).empty());
}

}  // namespace
}  // namespace binfuse
