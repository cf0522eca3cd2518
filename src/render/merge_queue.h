// The merge queue of the tiled sampler (thesis 1.3, 2.4.2): producers append to an active deque
// under a lock; the single consumer swaps active and inactive and drains the inactive one
// without locking. The inactive size right after a swap is the adaptive batch's growth signal.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>

#include "render/task.h"

namespace tessera {

class MergeQueue {
  public:
    /// Appends to the active queue and wakes the consumer. Thread-safe (any producer).
    void push(Task task);
    /// Inserts at the front of the active queue (control requests). Thread-safe.
    void prepend(Task task);

    /// Consumer only. Sleeps while the active queue is empty, then swaps active and inactive
    /// under the lock and returns the number of tasks now in inactive(). Tasks still left in
    /// inactive() from the previous swap are kept in front of the new ones (none is lost).
    size_t swap();
    /// Consumer only. As swap() but never sleeps: returns 0 (and swaps nothing) when empty.
    size_t try_swap();
    /// Consumer only. As swap() but gives up after `timeout`, returning 0.
    size_t swap_for(std::chrono::milliseconds timeout);

    /// Consumer only: the queue handed over by the last swap, read and drained without locking.
    std::deque<Task>& inactive() { return inactive_; }

    /// Tasks in the active queue. Thread-safe; a snapshot only.
    size_t active_size() const;

  private:
    size_t swap_locked();

    mutable std::mutex mutex_;
    std::condition_variable cv_;
    std::deque<Task> active_;
    std::deque<Task> inactive_;  // touched by the consumer only, outside the lock
};

}  // namespace tessera
