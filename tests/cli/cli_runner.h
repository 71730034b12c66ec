// Runs the built binfuse program for the end-to-end CLI tests: exit status and stdout + stderr.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace binfuse::test {

struct CliResult {
  int status = -1;      // exit status, -1 when the program did not exit normally (crash)
  std::string output;   // stdout + stderr
};

inline CliResult run_binfuse(const std::string& args) {
  const std::string cmd = std::string(BINFUSE_BINARY_PATH) + " " + args + " 2>&1";
  CliResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buffer{};
  size_t n = 0;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) r.output.append(buffer.data(), n);
  const int status = pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace binfuse::test
