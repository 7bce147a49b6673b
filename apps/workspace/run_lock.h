#pragma once
// One run at a time where two would spoil each other's files: an exclusive flock on a lock file held for as long
// as the run lasts, the file holding the holder's PID so that a second run can say who is running. `train` holds
// MODEL.lock (beside the model, which itself is replaced by renames, so it cannot carry the lock); `synth` holds
// WS/synth.lock (it rewrites synth.views and scene.json). The kernel drops the lock when the process ends, however
// it ends, so a lock file left behind never blocks anyone.
#include <optional>
#include <string>

namespace sppnet::apps {

class RunLock {
 public:
  // Takes the lock on `lock_file` or throws std::invalid_argument: "`subject`: expected no other `activity`, found
  // one running (PID …, holding `lock_file`)".
  RunLock(const std::string& lock_file, const std::string& subject, const std::string& activity);
  ~RunLock();
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;

  // The PID written in `lock_file` when a run holds it now ("unknown" when it wrote none), else nothing.
  static std::optional<std::string> holder(const std::string& lock_file);

 private:
  int fd_ = -1;
};

// The lock of one model's training.
class ModelLock : public RunLock {
 public:
  explicit ModelLock(const std::string& model_path)
      : RunLock(lock_path(model_path), model_path, "training of this model") {}
  static std::string lock_path(const std::string& model_path) { return model_path + ".lock"; }
};

// The lock of a workspace's synthesis.
class SynthesisLock : public RunLock {
 public:
  explicit SynthesisLock(const std::string& workspace)
      : RunLock(lock_path(workspace), workspace, "synthesis into this workspace") {}
  static std::string lock_path(const std::string& workspace) { return workspace + "/synth.lock"; }
};

}  // namespace sppnet::apps
