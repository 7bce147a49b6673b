// apps/workspace/stale_files.h: which names are leftovers of which process, and that only those of gone processes go.
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "apps/workspace/stale_files.h"
#include "tests/support/temp_dir.h"

namespace sppnet::test {
namespace {

namespace fs = std::filesystem;
using apps::leftover_pid;

TEST(StaleFiles, ReadsTheProcessIdOfATargetsLeftovers) {
  EXPECT_EQ(leftover_pid("ws.tmp-1234", "ws"), 1234);
  EXPECT_EQ(leftover_pid("ws.old-7", "ws"), 7);
  EXPECT_EQ(leftover_pid("model.sppc.tmp-99"), 99);  // any target
  EXPECT_EQ(leftover_pid("model.sppc.tmp-99", "model.sppc"), 99);
  EXPECT_EQ(leftover_pid("ws2.tmp-1234", "ws"), -1);  // another target's
  EXPECT_EQ(leftover_pid("ws.tmp-1234", "ws2"), -1);
  EXPECT_EQ(leftover_pid("ws.tmp-", "ws"), -1);
  EXPECT_EQ(leftover_pid("ws.tmp-12a", "ws"), -1);
  EXPECT_EQ(leftover_pid("ws.new-12", "ws"), -1);
  EXPECT_EQ(leftover_pid(".tmp-12"), -1);            // no target name at all
  EXPECT_EQ(leftover_pid("ws.tmp-1234567890", "ws"), -1);  // no such process id
  EXPECT_EQ(leftover_pid("ws", "ws"), -1);
}

TEST(StaleFiles, RemovesOnlyTheLeftoversOfGoneProcesses) {
  TempDir dir;
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);  // reaped: its id names no process now
  const std::string dead = std::to_string(child), alive = std::to_string(::getppid());
  for (const std::string& name : std::vector<std::string>{"a.sppc.tmp-" + dead, "a.sppc.tmp-" + alive, "b.sppc", "b.sppc.tmp-x"})
    std::ofstream(dir.file(name)) << "x";
  fs::create_directories(dir.file("ws.old-" + dead + "/models"));

  const std::vector<std::string> removed = apps::remove_stale_leftovers(dir.path());
  EXPECT_EQ(removed.size(), 2u);
  EXPECT_FALSE(fs::exists(dir.file("a.sppc.tmp-" + dead)));
  EXPECT_FALSE(fs::exists(dir.file("ws.old-" + dead)));  // a folder, with what it holds
  EXPECT_TRUE(fs::exists(dir.file("a.sppc.tmp-" + alive)));
  EXPECT_TRUE(fs::exists(dir.file("b.sppc")));
  EXPECT_TRUE(fs::exists(dir.file("b.sppc.tmp-x")));
  EXPECT_TRUE(apps::remove_stale_leftovers(dir.file("missing")).empty());
}

TEST(StaleFiles, ThisProcessAndItsParentExist) {
  EXPECT_TRUE(apps::process_exists(::getpid()));
  EXPECT_TRUE(apps::process_exists(::getppid()));
  EXPECT_FALSE(apps::process_exists(0));
  EXPECT_FALSE(apps::process_exists(-1));
}

}  // namespace
}  // namespace sppnet::test
