// The render queue of the tiled sampler (thesis 2.4.2): a mutex + condition variable around a
// deque, with high-priority prepend and a poison pill that every popping thread sees.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>

#include "render/task.h"

namespace tessera {

class RenderQueue {
  public:
    /// Appends a task and wakes one waiting popper (all of them for a poison pill). Thread-safe.
    void push(Task task);
    /// Inserts a task at the front (high priority). Thread-safe.
    void prepend(Task task);
    /// Blocks until the queue is non-empty, then returns the front task. A poison pill is
    /// returned but left in the queue, so every render thread that pops afterwards sees it too
    /// (and tasks queued behind it are never returned). Thread-safe.
    Task pop();
    /// Number of queued tasks (a poison pill counts). Thread-safe; a snapshot only.
    size_t size() const;

  private:
    mutable std::mutex mutex_;
    std::condition_variable cv_;
    std::deque<Task> tasks_;
};

}  // namespace tessera
