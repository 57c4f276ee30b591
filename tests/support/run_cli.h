// Runs the geodesc program (GEODESC_CLI_PATH, defined for the CLI test
// binary) with a shell command line; returns its exit code and its stdout +
// stderr together.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace geodesc::testing {

struct RunResult {
  int code;
  std::string output;
};

inline RunResult RunProgram(const std::string& program, const std::string& args) {
  const std::string cmd = program + " " + args + " 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return {-1, "popen failed"};
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), pipe)) > 0) out.append(buf, n);
  const int status = ::pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), out};
}

#ifdef GEODESC_CLI_PATH
inline RunResult RunCli(const std::string& args) { return RunProgram(GEODESC_CLI_PATH, args); }
#endif

}  // namespace geodesc::testing
