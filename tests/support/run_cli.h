// Runs the geodesc program (GEODESC_CLI_PATH, defined per test binary) through
// /bin/sh and collects its exit code and combined stdout + stderr.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace geodesc::testing {

struct RunResult {
  int code;  // exit status, or 128 + signal number if killed
  std::string output;
};

// `prefix` runs in the same shell before the program (e.g. "ulimit -f 100;").
inline RunResult RunCli(const std::string& args, const std::string& prefix = "") {
  std::string cmd = prefix + " " + std::string(GEODESC_CLI_PATH) + " " + args + " 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), pipe)) > 0) out.append(buf, n);
  int status = ::pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), out};
}

}  // namespace geodesc::testing
