// Replays the fuzz harnesses over corpus files or folders: fuzz_replay <harness> <file or folder>...
// (the ctest FuzzReplay.<harness> of every harness, and a way to re-run a crash input:
// fuzz_replay ply_mesh crash-<sha>). Every harness of fuzz/ is linked in under the name
// binfuse_fuzz_<harness> (fuzz/CMakeLists.txt); the generated fuzz_harnesses.inc lists them.
// Exit status 0 when every input ran, 2 for a bad command line.
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#define BINFUSE_FUZZ_HARNESS(name) extern "C" int binfuse_fuzz_##name(const uint8_t* data, size_t size);
#include "fuzz_harnesses.inc"
#undef BINFUSE_FUZZ_HARNESS

namespace {

struct Harness {
  const char* name;
  int (*test_one_input)(const uint8_t* data, size_t size);
};

constexpr Harness kHarnesses[] = {
#define BINFUSE_FUZZ_HARNESS(name) {#name, binfuse_fuzz_##name},
#include "fuzz_harnesses.inc"
#undef BINFUSE_FUZZ_HARNESS
};

int usage(const char* problem) {
  std::fprintf(stderr, "replay: %s\nusage: fuzz_replay <harness> <corpus file or folder>...\nharnesses:", problem);
  for (const Harness& h : kHarnesses) std::fprintf(stderr, " %s", h.name);
  std::fprintf(stderr, "\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage("no harness given");
  const auto harness = std::find_if(std::begin(kHarnesses), std::end(kHarnesses),
                                    [&](const Harness& h) { return std::strcmp(h.name, argv[1]) == 0; });
  if (harness == std::end(kHarnesses)) return usage((std::string("unknown harness '") + argv[1] + "'").c_str());
  std::vector<std::filesystem::path> files;
  for (int i = 2; i < argc; ++i) {
    const std::filesystem::path p(argv[i]);
    if (std::filesystem::is_directory(p)) {
      for (const auto& e : std::filesystem::recursive_directory_iterator(p))
        if (e.is_regular_file()) files.push_back(e.path());
    } else if (std::filesystem::is_regular_file(p)) {
      files.push_back(p);
    } else {
      std::fprintf(stderr, "replay: %s does not exist\n", argv[i]);
      return 2;
    }
  }
  if (files.empty()) {
    std::fprintf(stderr, "replay: no inputs (give corpus files or folders)\n");
    return 2;
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    harness->test_one_input(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
  }
  std::printf("replayed %zu inputs\n", files.size());
  // The harnesses' scratch folder (fuzz_support.h: work_dir()) goes with the process.
  std::error_code ec;
  std::filesystem::remove_all(std::filesystem::temp_directory_path() / ("binfuse-fuzz-" + std::to_string(::getpid())), ec);
  return 0;
}
