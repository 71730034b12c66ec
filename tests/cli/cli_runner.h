// Runs the built binfuse program (or a shell command) for the end-to-end CLI tests: exit status and output.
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

// Runs a shell command line; `output` is what it writes to stdout (redirect stderr in `command`).
inline CliResult run_shell(const std::string& command) {
  CliResult r;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buffer{};
  size_t n = 0;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) r.output.append(buffer.data(), n);
  const int status = pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// binfuse with `args`: its exit status and stdout + stderr.
inline CliResult run_binfuse(const std::string& args) {
  return run_shell(std::string(BINFUSE_BINARY_PATH) + " " + args + " 2>&1");
}

// binfuse with `args`, stdout alone (stderr goes to `stderr_file`).
inline CliResult run_binfuse_stdout(const std::string& args, const std::string& stderr_file) {
  return run_shell(std::string(BINFUSE_BINARY_PATH) + " " + args + " 2>" + stderr_file);
}

}  // namespace binfuse::test
