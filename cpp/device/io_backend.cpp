#include "device/io_backend.hpp"

namespace activeseat {

namespace {
BackendResult WrongState(const char* what, LifecycleState s) {
  static const char* names[] = {"unconfigured", "inactive", "active", "finalized"};
  return {BackendStatus::kWrongState,
          std::string(what) + " is not allowed in state " + names[static_cast<int>(s)]};
}
}  // namespace

BackendResult IoBackend::Configure() {
  if (state_ != LifecycleState::kUnconfigured) return WrongState("configure", state_);
  BackendResult r = OnConfigure();
  if (r.ok()) state_ = LifecycleState::kInactive;
  return r;
}

BackendResult IoBackend::Activate() {
  if (state_ != LifecycleState::kInactive) return WrongState("activate", state_);
  BackendResult r = OnActivate();
  if (r.ok()) {
    state_ = LifecycleState::kActive;
  } else {
    write_safe();
  }
  return r;
}

BackendResult IoBackend::Deactivate() {
  if (state_ != LifecycleState::kActive) return WrongState("deactivate", state_);
  // The state leaves kActive first, so no write() can follow the safe output.
  state_ = LifecycleState::kInactive;
  const WriteStatus w = write_safe();
  BackendResult r = OnDeactivate();
  if (r.ok() && w != WriteStatus::kOk) {
    r.status = BackendStatus::kError;
    r.message = "deactivate: the safe output could not be written (status " +
                std::to_string(static_cast<int>(w)) + ")";
  }
  return r;
}

BackendResult IoBackend::Shutdown() {
  if (state_ == LifecycleState::kFinalized) return {BackendStatus::kOk, "already finalized"};
  BackendResult d{BackendStatus::kOk, "ok"};
  if (state_ == LifecycleState::kActive) d = Deactivate();
  if (state_ == LifecycleState::kInactive) write_safe();
  BackendResult r = state_ == LifecycleState::kUnconfigured
                        ? BackendResult{BackendStatus::kOk, "ok"}
                        : OnShutdown();
  state_ = LifecycleState::kFinalized;
  if (!d.ok()) return d;
  return r;
}

}  // namespace activeseat
