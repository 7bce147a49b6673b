#pragma once
// A lock file held by this test process as a running `train` or `synth` would hold it (apps/workspace/run_lock.h:
// an exclusive flock, the holder's PID inside), to check what other runs do meanwhile.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <string>

#include <gtest/gtest.h>

namespace sppnet::test {

class HeldLock {
 public:
  explicit HeldLock(const std::string& path) : fd_(::open(path.c_str(), O_RDWR | O_CREAT, 0644)) {
    EXPECT_GE(fd_, 0) << path;
    EXPECT_EQ(::flock(fd_, LOCK_EX | LOCK_NB), 0) << path;
    EXPECT_EQ(::write(fd_, pid().data(), pid().size()), ssize_t(pid().size())) << path;
  }
  ~HeldLock() { release(); }
  HeldLock(const HeldLock&) = delete;
  HeldLock& operator=(const HeldLock&) = delete;

  void release() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  static std::string pid() { return std::to_string(::getpid()); }

 private:
  int fd_ = -1;
};

}  // namespace sppnet::test
