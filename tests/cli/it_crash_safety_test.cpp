// Integration (issue 16 item 2): outputs survive a killed or failing run. `binfuse fuse` is killed
// with SIGKILL at seeded random moments over its whole run while it replaces an existing mesh: the
// file is always either the old mesh or the new one, byte for byte; the temporary file a killed run
// leaves is removed by the next run. A write past a file-size limit (ulimit -f) fails with an error
// naming the file and leaves the old one intact. `binfuse simulate --overwrite` killed the same way
// leaves the old scene folder or the new one, whole; a `bench-recon` killed again and again and then
// run to the end gives the same results as one uninterrupted run, with nothing of the killed runs
// left behind.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <functional>
#include <random>
#include <thread>

#include "binfuse/io/atomic_file.h"
#include "binfuse/io/json_util.h"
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


// Every file under `dir` (relative path and bytes), sorted: equal digests mean equal folders.
std::string folder_digest(const fs::path& dir) {
  if (!fs::exists(dir)) return "";
  std::vector<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files.push_back(fs::relative(e.path(), dir).string());
  std::sort(files.begin(), files.end());
  std::string out;
  for (const auto& f : files) out += f + "\n" + io::read_file_bytes(dir / f, "file") + "\n";
  return out;
}

// Paths under `dir` that a killed run leaves: temporary files, staging or set-aside scene folders,
// claims.
std::vector<std::string> leftovers(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.find(".tmp-") != std::string::npos || name.find(".partial-") != std::string::npos ||
        name.find(".old-") != std::string::npos || name.find(".claim") != std::string::npos)
      out.push_back(e.path().string());
  }
  return out;
}

double seconds_of(const std::string& args) {
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(test::run_binfuse(args).status, 0) << args;
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Starts args, kills it with SIGKILL after `after_s`; true when it was still running.
bool kill_after(const std::string& args, double after_s) {
  const pid_t pid = spawn_binfuse(args);
  std::this_thread::sleep_for(std::chrono::duration<double>(after_s));
  const bool killed = kill(pid, SIGKILL) == 0;
  int status = 0;
  waitpid(pid, &status, 0);
  return killed && WIFSIGNALED(status);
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
  const binfuse::test::CliResult limited = binfuse::test::run_shell(cmd);
  const std::string& output = limited.output;
  ASSERT_NE(limited.status, -1) << "killed by a signal: " << output;
  EXPECT_EQ(limited.status, 2) << output;
  EXPECT_NE(output.find("out.ply"), std::string::npos) << output;
  EXPECT_NE(output.find("writing the file failed"), std::string::npos) << output;
  EXPECT_EQ(bytes_of(out), "ply\nold file\n");
  EXPECT_TRUE(temporaries_of(out).empty());
}


TEST(CliCrashSafety, AKilledSimulateLeavesTheOldOrTheNewSceneFolderWhole) {
  test::TempDir dir;
  const std::string common = "simulate --object Gear --views 2 --scale 0.25 --overwrite --out ";
  const fs::path out = dir / "out", scene = dir / "out" / "Gear" / "Scene_1";
  ASSERT_EQ(test::run_binfuse(common + out.string() + " --seed 4").status, 0);
  const std::string old_scene = folder_digest(scene);
  const double run_s = seconds_of(common + (dir / "new").string() + " --seed 3");
  const std::string new_scene = folder_digest(dir / "new" / "Gear" / "Scene_1");
  ASSERT_NE(old_scene, new_scene);
  ASSERT_FALSE(old_scene.empty());
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> moment(0.1 * run_s, 1.3 * run_s);
  int old_seen = 0, new_seen = 0, killed = 0;
  for (int attempt = 0; attempt < 8; ++attempt) {
    killed += kill_after(common + out.string() + " --seed 3", moment(rng)) ? 1 : 0;
    const std::string now = folder_digest(scene);
    ASSERT_TRUE(now == old_scene || now == new_scene) << "attempt " << attempt << ": neither the old nor the new scene";
    old_seen += now == old_scene ? 1 : 0;
    new_seen += now == new_scene ? 1 : 0;
    if (now == new_scene) {  // put the old one back for the next try
      ASSERT_EQ(test::run_binfuse(common + out.string() + " --seed 4").status, 0);
      ASSERT_EQ(folder_digest(scene), old_scene);
    }
  }
  EXPECT_GT(killed, 0);
  EXPECT_GT(old_seen, 0);
  ASSERT_EQ(test::run_binfuse(common + out.string() + " --seed 3").status, 0);
  EXPECT_EQ(folder_digest(scene), new_scene);
  EXPECT_EQ(leftovers(out), std::vector<std::string>{});
  std::cout << "kills " << killed << ", old scene after " << old_seen << ", new scene after " << new_seen << "\n";
}

TEST(CliCrashSafety, ABenchRecon_KilledAgainAndAgainThenRunToTheEnd_GivesTheResultsOfOneUninterruptedRun) {
  test::TempDir dir;
  const std::string common = " --preset quick --parts Gear --full-bins 2 --low-bins 0 --scene-views 2 --no-sweep"
                             " --voxel-mm 1.5 --truncation-mm 4.5 --convergence-every 0 --commit test";
  auto args = [&](const std::string& name) {
    return "bench-recon --work " + (dir / name).string() + " --out " + (dir / name / "docs").string() + common;
  };
  const double run_s = seconds_of(args("reference"));
  std::mt19937 rng(18);
  std::uniform_real_distribution<double> moment(0.05 * run_s, 0.9 * run_s);
  int killed = 0;
  for (int attempt = 0; attempt < 6; ++attempt) killed += kill_after(args("work"), moment(rng)) ? 1 : 0;
  EXPECT_GT(killed, 0);
  ASSERT_EQ(test::run_binfuse(args("work")).status, 0);
  // The same scenes, model, gate and metrics: timings aside, and the work folder's name in paths.
  const std::string work_path = (dir / "work").string(), reference_path = (dir / "reference").string();
  std::function<void(nlohmann::json&)> normalise = [&](nlohmann::json& j) {
    if (j.is_object()) {
      for (auto it = j.begin(); it != j.end();)
        if (it.key().find("seconds") != std::string::npos)
          it = j.erase(it);
        else
          normalise(*it++);
    } else if (j.is_array()) {
      for (auto& v : j) normalise(v);
    } else if (j.is_string()) {
      std::string t = j.get<std::string>();
      for (size_t at; (at = t.find(work_path)) != std::string::npos;) t.replace(at, work_path.size(), reference_path);
      j = t;
    }
  };
  for (const char* file : {"results/Gear_Scene_2.json", "train/inlier_model.json", "train/params.json"}) {
    nlohmann::json mine = io::read_json_file(dir / "work" / file), theirs = io::read_json_file(dir / "reference" / file);
    normalise(mine);
    normalise(theirs);
    EXPECT_EQ(mine.dump(1), theirs.dump(1)) << file;
  }
  for (int n = 1; n <= 2; ++n) {
    const std::string scene = "data/Gear/Scene_" + std::to_string(n);
    EXPECT_EQ(folder_digest(dir / "work" / scene), folder_digest(dir / "reference" / scene)) << scene;
  }
  EXPECT_EQ(leftovers(dir / "work"), std::vector<std::string>{});
  std::cout << "kills " << killed << " of 6 tries within " << run_s << " s\n";
}

}  // namespace
}  // namespace binfuse
