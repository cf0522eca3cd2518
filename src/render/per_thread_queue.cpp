// Per-thread render queues: a locked deque per worker, stealing the oldest task of the others,
// one shared sleep/wake condition variable for idle workers.
#include "render/per_thread_queue.h"

#include <stdexcept>
#include <string>
#include <utility>

namespace tessera {

PerThreadQueue::PerThreadQueue(int workers) {
    if (workers < 1) {
        throw std::invalid_argument("per-thread render queues need >= 1 worker, got " +
                                    std::to_string(workers));
    }
    queues_.reserve(size_t(workers));
    for (int i = 0; i < workers; ++i) queues_.push_back(std::make_unique<Lane>());
}

void PerThreadQueue::wake_one() {
    // pending_ was raised (seq_cst) before sleepers_ is read here, and a sleeper raises
    // sleepers_ before it reads pending_ under sleep_mutex_: one of the two sees the other, and
    // taking the mutex orders this notify after the sleeper's check, so no wake-up is lost.
    if (sleepers_.load() > 0) {
        std::lock_guard<std::mutex> lock(sleep_mutex_);
        sleep_cv_.notify_one();
    }
}

void PerThreadQueue::push(Task task, int owner) {
    if (task.type == TaskType::kPoison) {
        drain_poison_.store(true);
        std::lock_guard<std::mutex> lock(sleep_mutex_);
        sleep_cv_.notify_all();
        return;
    }
    if (drain_poison_.load()) return;  // behind the pill: never returned, as in RenderQueue
    Lane& lane = *queues_[size_t(owner) % queues_.size()];
    {
        std::lock_guard<std::mutex> lock(lane.mutex);
        lane.tasks.push_back(std::move(task));
        pending_.fetch_add(1);
    }
    wake_one();
}

void PerThreadQueue::prepend(Task task, int owner) {
    if (task.type == TaskType::kPoison) {
        stop_now_.store(true);
        std::lock_guard<std::mutex> lock(sleep_mutex_);
        sleep_cv_.notify_all();
        return;
    }
    Lane& lane = *queues_[size_t(owner) % queues_.size()];
    {
        std::lock_guard<std::mutex> lock(lane.mutex);
        lane.tasks.push_front(std::move(task));
        pending_.fetch_add(1);
    }
    wake_one();
}

bool PerThreadQueue::try_take(size_t i, Task& out) {
    Lane& lane = *queues_[i];
    std::lock_guard<std::mutex> lock(lane.mutex);
    if (lane.tasks.empty()) return false;
    out = std::move(lane.tasks.front());
    lane.tasks.pop_front();
    pending_.fetch_sub(1);
    return true;
}

Task PerThreadQueue::pop(int worker) {
    const size_t n = queues_.size();
    const size_t self = size_t(worker) % n;
    for (;;) {
        if (stop_now_.load()) return Task{};
        Task t;
        if (try_take(self, t)) return t;
        for (size_t k = 1; k < n; ++k) {
            if (try_take((self + k) % n, t)) {
                steals_.fetch_add(1, std::memory_order_relaxed);
                return t;
            }
        }
        std::unique_lock<std::mutex> lock(sleep_mutex_);
        sleepers_.fetch_add(1);
        sleep_cv_.wait(lock, [this] {
            return pending_.load() > 0 || drain_poison_.load() || stop_now_.load();
        });
        sleepers_.fetch_sub(1);
        // Poisoned and nothing left anywhere: exit. pending_ can only be 0 here once every
        // queued task was taken (it is raised under the lane lock before a task is visible).
        if (pending_.load() == 0 && drain_poison_.load()) return Task{};
        // Otherwise look again: a task came (another worker may take it first; then sleep again).
    }
}

size_t PerThreadQueue::size() const {
    const int64_t p = pending_.load();
    return p > 0 ? size_t(p) : 0;
}

}  // namespace tessera
