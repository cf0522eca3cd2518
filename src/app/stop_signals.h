// SIGINT/SIGTERM as a request to write what is rendered and exit: the handler, the signal mask
// every render thread inherits, and the thread that turns an arrived signal into a sampler task.
#pragma once

#include <atomic>
#include <thread>

#include "render/image_sampler.h"

namespace tessera {

/// Installs the SIGINT/SIGTERM handler (replacing a SIG_IGN inherited from a non-interactive
/// shell) and blocks both in the calling thread, so every thread created afterwards (Embree's,
/// TBB's and ours) inherits the mask and the handler runs outside the render's hot threads.
void block_stop_signals();

/// Turns SIGINT/SIGTERM into a write-and-exit request. Its thread is the one of ours that
/// accepts the signals; it polls the self-pipe the handler writes to.
class SignalWatcher {
public:
    explicit SignalWatcher(ImageSampler& sampler);
    ~SignalWatcher();
    /// The signal that requested the stop (SIGINT or SIGTERM), 0 while none has.
    int signal() const { return signal_.load(); }

private:
    ImageSampler& sampler_;
    std::thread thread_;
    std::atomic<bool> done_{false};
    std::atomic<int> signal_{0};
};

}  // namespace tessera
