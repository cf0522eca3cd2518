// The control thread of a render: answers `tessera ctl status` itself and turns save / preview /
// tev / stop into sampler requests whose replies the merge thread sends after the write.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>

#include "ipc/control_queue.h"
#include "render/image_sampler.h"

namespace tessera {

/// Splits a sampler request's payload into the reply token ControlServer put ahead of its path
/// (0: none, e.g. a key or a signal) and the path.
std::pair<uint64_t, std::string> untoken(const std::string& payload);

/// The control thread: polls this process's messages on the user's queue (never blocking the
/// render), answers `status` itself and turns the other commands into sampler requests whose
/// replies the merge thread sends after the write (reply()).
class ControlServer {
public:
    /// status: the text of a `status` reply (called on the control thread).
    ControlServer(ImageSampler& sampler, std::function<std::string()> status);
    ~ControlServer();
    uint64_t start_time() const { return start_; }

    /// Merge thread: answers the request behind `token` (0: none, e.g. a key or a signal).
    void reply(uint64_t token, bool ok, const std::string& text);

    /// A flood of requests is served at most this many per loop turn, and no request is taken
    /// while this many replies wait for room on the reply queue (the rest wait in the queue).
    static constexpr int kBurst = 64;
    static constexpr size_t kMaxOutbox = 256;
    /// The control thread's CPU budget: this share of one core on average, bursts of kCpuBurst s.
    static constexpr double kCpuShare = 0.01;
    static constexpr double kCpuBurst = 0.02;

private:
    /// Queues the reply for the control thread (any thread; never blocks, never drops).
    void send_reply(const ControlMessage& req, bool ok, const std::string& text);
    /// Control thread: sends queued replies in order until the reply queue is full. A reply is
    /// dropped only when its addressee has exited, or after 60 s without room.
    void flush_replies();
    /// A warning about a control message; after 10, only counted (a flood must not flood stderr).
    void warn(const std::string& line);
    void loop();
    void handle(const ControlMessage& m);

    ImageSampler& sampler_;
    std::function<std::string()> status_;
    const pid_t pid_;
    const uint64_t start_;
    std::unique_ptr<ControlQueue> queue_;
    std::mutex mutex_;
    std::map<uint64_t, ControlMessage> pending_;
    struct Outgoing {
        ControlMessage reply;
        std::chrono::steady_clock::time_point queued;
    };
    std::deque<Outgoing> outbox_;  ///< guarded by mutex_
    uint64_t warnings_ = 0, dropped_ = 0;  ///< control thread (and the destructor after it)
    std::chrono::steady_clock::time_point last_sweep_{};  ///< control thread: last sweep_dead()
    uint64_t next_token_ = 0;
    std::atomic<bool> done_{false};
    std::mutex wake_mutex_;             ///< with wake_: the idle wait that the destructor ends
    std::condition_variable wake_;
    std::thread thread_;
};

}  // namespace tessera
