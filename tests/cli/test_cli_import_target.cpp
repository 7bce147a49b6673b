// `sppnet import`'s -o WS, checked before any work: a re-import never deletes trained models, reports or synthetic
// views without --force, `-o .` is a clear error, leftovers of killed imports are removed (or, for a workspace a
// killed import had moved aside, moved back).
#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "tests/support/held_lock.h"
#include "tests/support/temp_dir.h"
#include "run_sppnet.h"
#include "synth/io/workspace.h"
#include "tiny_dataset.h"

namespace sppnet::test {
namespace {

namespace fs = std::filesystem;

// The id of a process that has just exited (and been reaped): nobody owns a leftover named after it.
long dead_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

// `sppnet args` run with `folder` as the current folder.
RunResult sppnet_in(const std::string& folder, const std::string& args) {
  const std::string cmd = "cd '" + folder + "' && " + std::string(SPPNET_BINARY) + " " + args + " 2>&1";
  RunResult r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) r.output.append(buf, n);
  const int raw = ::pclose(p);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

class CliImportTarget : public ::testing::Test {
 protected:
  TempDir dir;
  TinyDataset data{dir.path()};
  std::string q(const std::string& name) const { return "'" + dir.file(name) + "'"; }

  RunResult import_nvm(const std::string& output, const std::string& extra = "") {
    return sppnet("import nvm " + q("scene.nvm") + " --images " + q("") + " -o " + output + " --threads 2 " + extra);
  }
  void SetUp() override {
    data.write_nvm(dir.file("scene.nvm"));
    ASSERT_EQ(import_nvm(q("ws")).status, 0);
  }
  void touch(const std::string& name) {
    fs::create_directories(fs::path(dir.file(name)).parent_path());
    std::ofstream(dir.file(name)) << "work\n";
  }
};

TEST_F(CliImportTarget, RefusesToReplaceAWorkspaceWithModelsOrReportsUnlessForced) {
  for (const std::string& work : {"models/model.sppc", "reports/eval.csv", "synth.views"}) {
    SCOPED_TRACE(work);
    touch("ws/" + work);
    const RunResult r = import_nvm(q("ws"));
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("error: " + dir.file("ws") + ": the workspace holds"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("--force"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("SIFT"), std::string::npos) << "refused only after SIFT:\n" << r.output;
    EXPECT_TRUE(fs::exists(dir.file("ws/" + work)));  // nothing deleted
    fs::remove_all(dir.file("ws/" + fs::path(work).begin()->string()));
  }
  touch("ws/models/model.sppc");
  const RunResult forced = import_nvm(q("ws"), "--force");
  ASSERT_EQ(forced.status, 0) << forced.output;
  EXPECT_FALSE(fs::exists(dir.file("ws/models")));
  EXPECT_NO_THROW(synth::read_workspace(dir.file("ws")));
}

// A model that trains holds its lock (apps/workspace/run_lock.h): not even --force replaces its workspace, and
// the refusal names the PID. Here this process holds the lock, as a running `train` would.
TEST_F(CliImportTarget, AWorkspaceWhoseModelTrainsIsNotReplacedEvenWithForce) {
  fs::create_directories(dir.file("ws/models"));
  const std::string lock = dir.file("ws/models/model.sppc.lock");
  HeldLock held(lock);
  const std::string pid = HeldLock::pid();
  const RunResult r = import_nvm(q("ws"), "--force");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: " + dir.file("ws") + ": a run is using it (PID " + pid + ", holding " +
                          lock + ")"),
            std::string::npos)
      << r.output;
  EXPECT_TRUE(fs::exists(lock));
  held.release();  // the run ends: now --force replaces the workspace
  const RunResult again = import_nvm(q("ws"), "--force");
  EXPECT_EQ(again.status, 0) << again.output;
  EXPECT_FALSE(fs::exists(dir.file("ws/models")));
}

TEST_F(CliImportTarget, DotAndTheCurrentFolderAreRefusedByName) {
  // Run from inside the dataset folder, as a user who types `-o .` would.
  for (const std::string& target : std::vector<std::string>{".", "./", "..", "../" + dir.path().substr(dir.path().rfind('/') + 1)}) {
    SCOPED_TRACE(target);
    const RunResult r = sppnet_in(dir.path(), "import nvm scene.nvm --images . -o " + target);
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("error: -o " + target + ": "), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("internal error"), std::string::npos) << r.output;
  }
}

TEST_F(CliImportTarget, TheTargetIsCheckedBeforeTheSourceIsRead) {
  // A missing model and a target that is a plain folder: the error names the target, so no work was done first.
  touch("notes/readme.txt");
  const RunResult r = sppnet("import colmap " + q("missing_model") + " --images " + q("") + " -o " + q("notes"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: " + dir.file("notes")), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("not a workspace"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir.file("notes/readme.txt")));
}

TEST_F(CliImportTarget, RemovesLeftoversOfKilledImportsButNotOfLiveOnes) {
  const long dead = dead_pid();
  const std::string stale_tmp = "ws.tmp-" + std::to_string(dead), stale_old = "ws.old-" + std::to_string(dead);
  const std::string live = "ws.tmp-" + std::to_string(::getpid());  // this test process is alive
  const std::string other = "ws2.tmp-" + std::to_string(dead);      // another workspace's: not ours to judge
  for (const std::string& name : {stale_tmp, stale_old, live, other}) touch(name + "/scene.json");
  const RunResult r = import_nvm(q("ws"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(fs::exists(dir.file(stale_tmp)));
  EXPECT_FALSE(fs::exists(dir.file(stale_old)));
  EXPECT_TRUE(fs::exists(dir.file(live)));
  EXPECT_TRUE(fs::exists(dir.file(other)));
  EXPECT_NE(r.output.find("note: removed " + dir.file(stale_tmp)), std::string::npos) << r.output;
}

TEST_F(CliImportTarget, AWorkspaceMovedAsideByAKilledImportIsMovedBack) {
  // Killed between its two renames: ws is gone and ws.old-PID holds it, with a trained model.
  touch("ws/models/model.sppc");
  const std::string aside = "ws.old-" + std::to_string(dead_pid());
  fs::rename(dir.file("ws"), dir.file(aside));
  const RunResult r = import_nvm(q("ws"));
  EXPECT_EQ(r.status, 2) << r.output;  // back in place, it holds a model: refused as any such workspace
  EXPECT_NE(r.output.find("note: moved " + dir.file(aside) + " back to " + dir.file("ws")), std::string::npos)
      << r.output;
  EXPECT_TRUE(fs::exists(dir.file("ws/models/model.sppc")));
  EXPECT_FALSE(fs::exists(dir.file(aside)));
}

// Not the target, but what the same import prints first: how an NVM file's measurements were read.
TEST_F(CliImportTarget, TheNvmOriginIsReportedAndCanBeGiven) {
  fs::remove_all(dir.file("ws"));
  const RunResult detected = import_nvm(q("ws"));
  ASSERT_EQ(detected.status, 0) << detected.output;
  EXPECT_NE(detected.output.find("NVM measurements: from the image centre (negative measurements); median "
                                 "reprojection error "),
            std::string::npos)
      << detected.output;
  // Given, the origin is used, but never where the file contradicts it: corner pixels are never negative.
  const RunResult given = import_nvm(q("ws"), "--nvm-origin centre");
  ASSERT_EQ(given.status, 0) << given.output;
  EXPECT_NE(given.output.find("NVM measurements: from the image centre (given); median reprojection error "),
            std::string::npos)
      << given.output;
  const RunResult contradicted = import_nvm(q("ws"), "--nvm-origin corner");
  EXPECT_EQ(contradicted.status, 2) << contradicted.output;
  EXPECT_NE(contradicted.output.find("error: " + dir.file("scene.nvm") + ": expected measurements from the image "
                                     "corner (--nvm-origin corner: never negative), found negative measurements"),
            std::string::npos)
      << contradicted.output;
  const RunResult bad = import_nvm(q("ws"), "--nvm-origin middle");
  EXPECT_EQ(bad.status, 2) << bad.output;
}

}  // namespace
}  // namespace sppnet::test
