// Double-buffered merge queue: producers lock only to append; the consumer locks only to swap.
#include "render/merge_queue.h"

#include <utility>

namespace tessera {

void MergeQueue::push(Task task) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        active_.push_back(std::move(task));
    }
    cv_.notify_one();
}

void MergeQueue::prepend(Task task) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        active_.push_front(std::move(task));
    }
    cv_.notify_one();
}

size_t MergeQueue::swap_locked() {
    if (inactive_.empty()) {
        active_.swap(inactive_);
    } else {
        // The consumer did not finish draining; keep its leftovers first so order is preserved.
        for (Task& t : active_) inactive_.push_back(std::move(t));
        active_.clear();
    }
    return inactive_.size();
}

size_t MergeQueue::swap() {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [this] { return !active_.empty(); });
    return swap_locked();
}

size_t MergeQueue::try_swap() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (active_.empty()) return 0;
    return swap_locked();
}

size_t MergeQueue::swap_for(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!cv_.wait_for(lock, timeout, [this] { return !active_.empty(); })) return 0;
    return swap_locked();
}

size_t MergeQueue::active_size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return active_.size();
}

}  // namespace tessera
