#pragma once
// One writer per model file: `train` holds an exclusive flock on MODEL.lock (beside the model, which itself is
// replaced by renames, so it cannot carry the lock) for as long as it runs; the lock file holds the holder's PID so
// that a second run can say who is training. The kernel drops the lock when the process ends, however it ends, so a
// lock file left behind never blocks anyone.
#include <optional>
#include <string>

namespace sppnet::apps {

class ModelLock {
 public:
  // Takes the lock or throws std::invalid_argument naming the model and the PID that holds it.
  explicit ModelLock(const std::string& model_path);
  ~ModelLock();
  ModelLock(const ModelLock&) = delete;
  ModelLock& operator=(const ModelLock&) = delete;

  static std::string lock_path(const std::string& model_path);  // MODEL.lock

  // The PID written in `lock_file` when a run holds it now ("unknown" when it wrote none), else nothing.
  static std::optional<std::string> holder(const std::string& lock_file);

 private:
  int fd_ = -1;
};

}  // namespace sppnet::apps
