#pragma once
// Runs the built livgo executable and captures what a user would see.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace livgo::test {

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr, interleaved
};

inline CommandResult run_livgo(const std::string& arguments) {
  const std::string command = std::string(LIVGO_BINARY_DIR) + "/livgo " + arguments + " 2>&1";
  CommandResult result;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return result;
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.output.append(buffer.data(), n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

}  // namespace livgo::test
