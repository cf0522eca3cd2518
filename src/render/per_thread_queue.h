// Per-thread render queues with work stealing (thesis 5.2): one small locked deque per render
// thread, so the merge thread and a render thread meet on that thread's lock only; an idle render
// thread steals the oldest task of another queue before it sleeps. Same poison semantics as
// RenderQueue.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <vector>

#include "render/task.h"

namespace tessera {

/// Why a lock per queue and not a lock-free Chase-Lev deque: every task here renders a whole
/// window (milliseconds to seconds), so a queue operation costs well under 1% of a task even with
/// a mutex; what per-thread queues remove is the one lock every thread and the merge thread
/// fight over. An uncontended mutex is ~20 ns, and the code stays checkable by TSan.
class PerThreadQueue {
  public:
    /// `workers` queues (>= 1; std::invalid_argument otherwise), one per render thread.
    explicit PerThreadQueue(int workers);

    int workers() const { return int(queues_.size()); }

    /// Appends a task to queue `owner % workers()` and wakes a sleeping popper. A poison pill
    /// (TaskType::kPoison) is not queued: from then on, pop() returns a poison pill to every
    /// caller once every queue is empty (tasks queued before it are still returned; tasks
    /// pushed after it are dropped, never returned). Thread-safe.
    void push(Task task, int owner);
    /// A poison pill here stops at once: every pop() from now on returns a poison pill, whatever
    /// is still queued. Any other task goes to the front of queue `owner % workers()`.
    /// Thread-safe.
    void prepend(Task task, int owner);
    /// Returns the front task of queue `worker` (0 <= worker < workers()); if that is empty,
    /// the front (oldest) task of another queue, tried in the order worker+1, worker+2, ...
    /// (a steal); if all are empty, sleeps until a task or a poison pill comes. Thread-safe.
    Task pop(int worker);

    /// Queued tasks over all queues (the poison pill does not count). Thread-safe; a snapshot.
    size_t size() const;
    /// Tasks pop() took from a queue other than the caller's own. Thread-safe; a snapshot.
    uint64_t steals() const { return steals_.load(std::memory_order_relaxed); }

  private:
    struct alignas(64) Lane {  // one cache line each: lanes do not false-share
        std::mutex mutex;
        std::deque<Task> tasks;
    };
    bool try_take(size_t lane, Task& out);
    void wake_one();

    std::vector<std::unique_ptr<Lane>> queues_;
    /// Tasks in all lanes; changed under the lane's lock, read by sleepers.
    std::atomic<int64_t> pending_{0};
    std::atomic<int> sleepers_{0};
    std::atomic<bool> drain_poison_{false};  ///< poison pushed: exit once everything is taken
    std::atomic<bool> stop_now_{false};      ///< poison prepended: exit at once
    std::atomic<uint64_t> steals_{0};
    std::mutex sleep_mutex_;
    std::condition_variable sleep_cv_;
};

}  // namespace tessera
