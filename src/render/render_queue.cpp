// Render queue: blocking pop with a poison pill that is returned but never removed.
#include "render/render_queue.h"

#include <utility>

namespace tessera {

void RenderQueue::push(Task task) {
    const bool poison = task.type == TaskType::kPoison;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        tasks_.push_back(std::move(task));
    }
    // A poison pill has to reach every sleeping popper, not just one.
    if (poison) {
        cv_.notify_all();
    } else {
        cv_.notify_one();
    }
}

void RenderQueue::prepend(Task task) {
    const bool poison = task.type == TaskType::kPoison;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        tasks_.push_front(std::move(task));
    }
    if (poison) {
        cv_.notify_all();
    } else {
        cv_.notify_one();
    }
}

Task RenderQueue::pop() {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [this] { return !tasks_.empty(); });
    if (tasks_.front().type == TaskType::kPoison) {
        // Wake the next sleeper too: a notify_one for a task pushed earlier may have been
        // consumed by this thread, and the pill must still reach everyone.
        cv_.notify_all();
        return tasks_.front();
    }
    Task task = std::move(tasks_.front());
    tasks_.pop_front();
    return task;
}

size_t RenderQueue::size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return tasks_.size();
}

}  // namespace tessera
