// Silences file descriptor 2 for a scope. Image codecs (libpng, libjpeg) print
// their own warnings on stderr for a damaged file; we report such files with
// our own one-line error instead. Process-wide: other threads' stderr output
// during the scope is lost too.
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>

namespace geodesc {

class SilenceStderr {
 public:
  SilenceStderr() {
    std::fflush(stderr);
    saved_ = ::dup(STDERR_FILENO);
    int null = ::open("/dev/null", O_WRONLY);
    if (saved_ >= 0 && null >= 0) ::dup2(null, STDERR_FILENO);
    if (null >= 0) ::close(null);
  }
  ~SilenceStderr() {
    std::fflush(stderr);
    if (saved_ >= 0) {
      ::dup2(saved_, STDERR_FILENO);
      ::close(saved_);
    }
  }
  SilenceStderr(const SilenceStderr&) = delete;
  SilenceStderr& operator=(const SilenceStderr&) = delete;

 private:
  int saved_ = -1;
};

}  // namespace geodesc
