// Running an external program without a shell: argv is passed as is (no
// string splicing, so paths with spaces or quotes are safe), stdout and
// stderr go to a log file, stdin reads /dev/null.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace geodesc::colmap {

struct ProcessStatus {
  int exit_code = -1;  // valid when signal == 0
  int signal = 0;      // non-zero if the process was killed by a signal
  bool timed_out = false;
  bool ok() const { return signal == 0 && exit_code == 0 && !timed_out; }
  // "exit code 1", "killed by signal 11 (Segmentation fault)", "timed out after 30 s".
  std::string Describe() const;
};

struct ProcessOptions {
  // Set (or replaced) in the child's copy of our environment.
  std::vector<std::pair<std::string, std::string>> environment;
  // Kill the process after this many seconds; 0 = wait forever.
  double timeout_seconds = 0;
};

// The full path of `name` found on PATH (or `name` itself if it contains a
// '/' and is executable); empty if there is none.
std::string FindExecutable(const std::string& name);

// Runs argv[0] (a path) with the arguments argv[1..] and waits for it. The
// log file is truncated and starts with the command line. Throws Error only
// if the program cannot be started or the log cannot be written.
ProcessStatus RunProcess(const std::vector<std::string>& argv, const std::string& log_path,
                         const ProcessOptions& options = {});

}  // namespace geodesc::colmap
