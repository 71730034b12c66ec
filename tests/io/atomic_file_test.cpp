#include "binfuse/io/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <functional>

#include "binfuse/core/error.h"
#include "test_support.h"

namespace binfuse::io {
namespace {

namespace fs = std::filesystem;

size_t files_in(const fs::path& dir) {
  size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::recursive_directory_iterator(dir)) ++n;
  return n;
}

TEST(AtomicFile, WritesAndCreatesParentFolders) {
  test::TempDir tmp;
  const fs::path target = tmp / "a/b/out.txt";
  write_bytes_atomically(target, std::string("hello\n"));
  EXPECT_EQ(read_file_bytes(target, "test file"), "hello\n");
  // a, a/b, a/b/out.txt and nothing else (no temporary file left).
  EXPECT_EQ(files_in(tmp.path()), 3u);
}

TEST(AtomicFile, ReplacesExistingFile) {
  test::TempDir tmp;
  const fs::path target = tmp / "out.txt";
  write_bytes_atomically(target, std::string("old"));
  write_bytes_atomically(target, std::vector<uint8_t>{'n', 'e', 'w'});
  EXPECT_EQ(read_file_bytes(target, "test file"), "new");
  EXPECT_EQ(files_in(tmp.path()), 1u);
}

TEST(AtomicFile, FailingWriterLeavesTargetUntouchedAndNoTemporary) {
  test::TempDir tmp;
  const fs::path target = tmp / "out.txt";
  write_bytes_atomically(target, std::string("complete"));
  fs::path seen_tmp;
  EXPECT_THROW(write_file_atomically(target,
                                     [&](const fs::path& t) {
                                       seen_tmp = t;
                                       std::ofstream(t) << "half";
                                       throw Error("simulated failure", t.string(), "");
                                     }),
               Error);
  EXPECT_EQ(read_file_bytes(target, "test file"), "complete");
  EXPECT_FALSE(fs::exists(seen_tmp));
  EXPECT_NE(seen_tmp.filename().string().find("out.txt.tmp-"), std::string::npos);
  EXPECT_EQ(files_in(tmp.path()), 1u);
}

TEST(AtomicFile, TemporariesOfDeadProcessesAreRemovedOthersKept) {
  test::TempDir dir;
  const auto target = dir / "mesh.ply";
  // A pid that has exited (a reaped child) and one that runs (init, pid 1).
  const pid_t child = fork();
  if (child == 0) _exit(0);
  waitpid(child, nullptr, 0);
  const auto dead = dir / ("mesh.ply.tmp-" + std::to_string(child));
  const auto live = dir / "mesh.ply.tmp-1";
  for (const auto& p : {dead, live}) io::write_bytes_atomically(p, std::string("partial"));
  io::write_bytes_atomically(dir / "other.ply.tmp-999999999", std::string("not ours"));
  io::write_bytes_atomically(target, std::string("complete"));
  EXPECT_FALSE(std::filesystem::exists(dead));
  EXPECT_TRUE(std::filesystem::exists(live));
  EXPECT_TRUE(std::filesystem::exists(dir / "other.ply.tmp-999999999"));
  EXPECT_EQ(io::read_file_bytes(target, "test"), "complete");
}

TEST(AtomicFile, WriterThatWritesNothingIsAnError) {
  test::TempDir tmp;
  EXPECT_THROW(write_file_atomically(tmp / "out.txt", [](const fs::path&) {}), Error);
  EXPECT_FALSE(fs::exists(tmp / "out.txt"));
}

TEST(AtomicFile, TargetThatIsAFolderIsAnError) {
  test::TempDir tmp;
  fs::create_directories(tmp / "dir");
  EXPECT_THROW(write_bytes_atomically(tmp / "dir", std::string("x")), Error);
}

// check_output_file refuses up front what write_file_atomically would refuse only after the work
// (docs/reliability.md F1, F3), names the flag, and creates nothing.
TEST(AtomicFile, CheckOutputFileRefusesBadPathsBeforeTheWork) {
  test::TempDir tmp;
  std::ofstream(tmp / "file.json") << "a file";
  fs::create_directories(tmp / "folder");
  EXPECT_NO_THROW(check_output_file(tmp / "new.ply", "--mesh", {".ply"}));
  EXPECT_NO_THROW(check_output_file(tmp / "a/b/c/new.PLY", "--mesh", {".ply"}));  // folders to be created
  EXPECT_NO_THROW(check_output_file(tmp / "file.json", "--out"));                 // an existing file is replaced later
  EXPECT_NO_THROW(check_output_file("relative.tiff", "--out", {".tif", ".tiff"}));
  auto message = [](const fs::path& target, const std::vector<std::string>& extensions) {
    try {
      check_output_file(target, "--mesh", extensions);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  for (const fs::path& bad : {tmp / "file.json/m.ply", tmp / "file.json/deeper/m.ply", tmp / "folder", tmp / "m.txt",
                              fs::path()}) {
    const std::string m = message(bad, {".ply"});
    EXPECT_NE(m.find("--mesh"), std::string::npos) << bad << ": " << m;
    EXPECT_EQ(m.find("(accepted)"), std::string::npos) << bad;
  }
  EXPECT_NE(message(tmp / "file.json/m.ply", {}).find("is a file, not a folder"), std::string::npos);
  EXPECT_NE(message(tmp / "m.txt", {".ply"}).find("must be a .ply file"), std::string::npos);
  EXPECT_FALSE(fs::exists(tmp / "a"));  // nothing was created
  EXPECT_EQ(files_in(tmp.path()), 2u);
}

// Output folders (docs/reliability.md F7): a file in the way, a folder under a file, and a file
// system that refuses new folders are named with the flag, the path and what to do, never as
// "filesystem error: cannot create directories: Not a directory [path]".
TEST(AtomicFile, OutputFoldersThatCannotBeCreatedAreNamedWithTheFlag) {
  test::TempDir tmp;
  std::ofstream(tmp / "file") << "a file";
  auto message = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  const std::string is_file = message([&] { create_output_folder(tmp / "file", "--out"); });
  EXPECT_NE(is_file.find("--out " + (tmp / "file").string() + ": the output folder is a file, not a folder"),
            std::string::npos) << is_file;
  EXPECT_NE(is_file.find("(give the path of a folder"), std::string::npos) << is_file;
  const std::string under = message([&] { create_output_folder(tmp / "file/x/y", "--work"); });
  EXPECT_NE(under.find("--work " + (tmp / "file/x/y").string() + ": cannot create the output folder: " +
                       (tmp / "file").string() + " is a file, not a folder"),
            std::string::npos) << under;
  EXPECT_EQ(message([&] { check_output_folder(tmp / "file", "--out"); }), is_file);
  // /proc takes no new folder, even for root, who passes the permission check.
  const std::string proc = message([&] { create_output_folder("/proc/binfuse_no/such", "--out"); });
  EXPECT_NE(proc.find("--out /proc/binfuse_no/such: "), std::string::npos) << proc;
  EXPECT_NE(proc.find("cannot"), std::string::npos) << proc;
  EXPECT_EQ(proc.find("filesystem error"), std::string::npos) << proc;
  EXPECT_NO_THROW(check_output_folder(tmp / "a/b", "--out"));
  EXPECT_FALSE(fs::exists(tmp / "a"));  // checking creates nothing
  EXPECT_NO_THROW(create_output_folder(tmp / "a/b", "--out"));
  EXPECT_TRUE(fs::is_directory(tmp / "a/b"));
  EXPECT_NO_THROW(create_output_folder(tmp / "a/b", "--out"));  // an existing folder is fine
  // The CLI's last resort for a create_directories that a command did not check itself.
  try {
    fs::create_directories(tmp / "file");
    ADD_FAILURE() << "created a folder over a file";
  } catch (const fs::filesystem_error& e) {
    const Error error = error_from_filesystem_error(e);
    EXPECT_EQ(error.where(), (tmp / "file").string());
    EXPECT_EQ(error.problem(), "the output folder is a file, not a folder") << error.what();
  }
}

TEST(AtomicFile, ReadErrorsNameTheFile) {
  test::TempDir tmp;
  try {
    read_file_bytes(tmp / "missing.png", "depth image");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.png"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos);
  }
  EXPECT_THROW(read_file_bytes(tmp.path(), "depth image"), Error);
  // A folder is named as one (F7), not as a stream's "basic_filebuf::underflow … Is a directory".
  try {
    read_file_bytes(tmp.path(), "the --config file");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.problem(), "the --config file is a folder, not a file") << e.what();
  }
}

}  // namespace
}  // namespace binfuse::io
