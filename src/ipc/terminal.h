// Keys on the controlling terminal while rendering (s save, p preview, t tev, q quit, h help),
// with the terminal's mode restored on every way out: normal return, exit(), fatal signals.
#pragma once

#include <atomic>
#include <functional>
#include <thread>

namespace tessera {

/// When stdin is a TTY: switches it to non-canonical, no-echo input (ISIG kept, so Ctrl-C still
/// is SIGINT) and starts a thread that hands each key to `on_key`. Otherwise does nothing.
/// The saved mode is restored by the destructor, at exit() and by handlers of SIGSEGV, SIGBUS,
/// SIGFPE, SIGILL and SIGABRT that restore it and re-raise. One instance at a time.
class TerminalKeys {
  public:
    explicit TerminalKeys(std::function<void(char)> on_key);
    ~TerminalKeys();
    TerminalKeys(const TerminalKeys&) = delete;
    TerminalKeys& operator=(const TerminalKeys&) = delete;

    /// Whether keys are being read (stdin is a TTY and its mode could be changed).
    bool active() const { return active_; }

  private:
    std::function<void(char)> on_key_;
    bool active_ = false;
    std::atomic<bool> done_{false};
    std::thread thread_;
};

/// Restores the terminal mode saved by the live TerminalKeys, if any. Async-signal-safe.
void restore_terminal();

}  // namespace tessera
