// Render and merge queues: poison-pill semantics, priority, blocking, and no loss or duplication
// of tasks under many producers (run under ThreadSanitizer in CI).
#include "render/render_queue.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <thread>
#include <vector>

#include "render/merge_queue.h"

namespace tessera {
namespace {

using namespace std::chrono_literals;

Task render_task(uint64_t id) {
    Task t;
    t.type = TaskType::kRender;
    t.scheduled = id;
    return t;
}

TEST(RenderQueue, PoisonIsSeenByEveryPopperAndStaysQueued) {
    RenderQueue q;
    q.push(Task{});  // default task = poison
    constexpr int kThreads = 6;
    std::vector<std::future<TaskType>> got;
    for (int i = 0; i < kThreads; ++i) {
        got.push_back(std::async(std::launch::async, [&q] { return q.pop().type; }));
    }
    for (auto& f : got) {
        ASSERT_EQ(f.wait_for(5s), std::future_status::ready);
        EXPECT_EQ(f.get(), TaskType::kPoison);
    }
    EXPECT_EQ(q.size(), 1u);
    EXPECT_EQ(q.pop().type, TaskType::kPoison);
    EXPECT_EQ(q.size(), 1u);
}

TEST(RenderQueue, PoisonWakesEverySleepingPopper) {
    RenderQueue q;
    constexpr int kThreads = 5;
    std::atomic<int> returned{0};
    std::vector<std::thread> poppers;
    for (int i = 0; i < kThreads; ++i) {
        poppers.emplace_back([&] {
            if (q.pop().type == TaskType::kPoison) returned.fetch_add(1);
        });
    }
    std::this_thread::sleep_for(30ms);  // let them block
    EXPECT_EQ(returned.load(), 0);
    q.push(Task{});
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    while (returned.load() < kThreads && std::chrono::steady_clock::now() < deadline) {
        std::this_thread::sleep_for(1ms);
    }
    EXPECT_EQ(returned.load(), kThreads);
    if (returned.load() < kThreads) q.push(Task{});  // a second notify_all, so join can end
    for (auto& t : poppers) t.join();
}

TEST(RenderQueue, TasksBeforePoisonAreReturnedFirst) {
    RenderQueue q;
    q.push(render_task(1));
    q.push(render_task(2));
    q.push(Task{});
    EXPECT_EQ(q.pop().scheduled, 1u);
    EXPECT_EQ(q.pop().scheduled, 2u);
    EXPECT_EQ(q.pop().type, TaskType::kPoison);
    EXPECT_EQ(q.pop().type, TaskType::kPoison);
}

TEST(RenderQueue, PrependJumpsTheQueue) {
    RenderQueue q;
    q.push(render_task(1));
    q.push(render_task(2));
    q.prepend(render_task(3));
    q.prepend(render_task(4));
    EXPECT_EQ(q.size(), 4u);
    EXPECT_EQ(q.pop().scheduled, 4u);
    EXPECT_EQ(q.pop().scheduled, 3u);
    EXPECT_EQ(q.pop().scheduled, 1u);
    EXPECT_EQ(q.pop().scheduled, 2u);
    EXPECT_EQ(q.size(), 0u);
}

TEST(RenderQueue, PopBlocksUntilPush) {
    RenderQueue q;
    std::atomic<bool> done{false};
    auto f = std::async(std::launch::async, [&] {
        Task t = q.pop();
        done.store(true);
        return t.scheduled;
    });
    EXPECT_EQ(f.wait_for(50ms), std::future_status::timeout);
    EXPECT_FALSE(done.load());
    q.push(render_task(42));
    ASSERT_EQ(f.wait_for(5s), std::future_status::ready);
    EXPECT_EQ(f.get(), 42u);
}

TEST(MergeQueue, SwapBlocksWhileActiveIsEmpty) {
    MergeQueue q;
    auto f = std::async(std::launch::async, [&] { return q.swap(); });
    EXPECT_EQ(f.wait_for(50ms), std::future_status::timeout);
    q.push(render_task(7));
    ASSERT_EQ(f.wait_for(5s), std::future_status::ready);
    EXPECT_EQ(f.get(), 1u);
    ASSERT_EQ(q.inactive().size(), 1u);
    EXPECT_EQ(q.inactive().front().scheduled, 7u);
}

TEST(MergeQueue, SwapReturnsInactiveSizeAndLeavesNewTasksActive) {
    MergeQueue q;
    for (uint64_t i = 0; i < 3; ++i) q.push(render_task(i));
    EXPECT_EQ(q.swap(), 3u);
    q.push(render_task(10));
    EXPECT_EQ(q.active_size(), 1u);
    EXPECT_EQ(q.inactive().size(), 3u);
    for (uint64_t i = 0; i < 3; ++i) {
        EXPECT_EQ(q.inactive().front().scheduled, i);
        q.inactive().pop_front();
    }
    EXPECT_EQ(q.swap(), 1u);
    EXPECT_EQ(q.inactive().front().scheduled, 10u);
    EXPECT_EQ(q.active_size(), 0u);
}

TEST(MergeQueue, PrependGoesToTheFrontOfTheActiveQueue) {
    MergeQueue q;
    q.push(render_task(1));
    q.prepend(render_task(2));
    q.push(render_task(3));
    ASSERT_EQ(q.swap(), 3u);
    std::vector<uint64_t> order;
    for (const Task& t : q.inactive()) order.push_back(t.scheduled);
    EXPECT_EQ(order, (std::vector<uint64_t>{2, 1, 3}));
}

TEST(MergeQueue, UndrainedTasksAreKeptAheadOfNewOnes) {
    MergeQueue q;
    q.push(render_task(1));
    q.push(render_task(2));
    ASSERT_EQ(q.swap(), 2u);
    q.inactive().pop_front();  // task 2 stays undrained
    q.push(render_task(3));
    EXPECT_EQ(q.swap(), 2u);
    ASSERT_EQ(q.inactive().size(), 2u);
    EXPECT_EQ(q.inactive()[0].scheduled, 2u);
    EXPECT_EQ(q.inactive()[1].scheduled, 3u);
}

TEST(MergeQueue, TrySwapAndSwapForDoNotBlock) {
    MergeQueue q;
    EXPECT_EQ(q.try_swap(), 0u);
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(q.swap_for(20ms), 0u);
    EXPECT_GE(std::chrono::steady_clock::now() - t0, 19ms);
    q.push(render_task(5));
    EXPECT_EQ(q.try_swap(), 1u);
    EXPECT_EQ(q.inactive().front().scheduled, 5u);
}

TEST(MergeQueue, NoTaskLostOrDuplicatedUnderSixteenProducers) {
    constexpr int kProducers = 16;
    constexpr uint64_t kPerProducer = 100000;
    MergeQueue q;
    std::vector<std::thread> producers;
    for (int p = 0; p < kProducers; ++p) {
        producers.emplace_back([&q, p] {
            for (uint64_t i = 0; i < kPerProducer; ++i) {
                Task t;
                t.type = TaskType::kMerge;
                t.tile = p;
                t.scheduled = i;
                q.push(std::move(t));
            }
        });
    }
    // Each producer's tasks must arrive exactly once and in its own order.
    std::vector<uint64_t> next(kProducers, 0);
    uint64_t received = 0, swaps = 0;
    bool in_order = true;
    while (received < kProducers * kPerProducer) {
        q.swap();
        ++swaps;
        auto& in = q.inactive();
        while (!in.empty()) {
            const Task& t = in.front();
            if (t.tile < 0 || t.tile >= kProducers || t.scheduled != next[size_t(t.tile)]) {
                in_order = false;
            } else {
                ++next[size_t(t.tile)];
            }
            ++received;
            in.pop_front();
        }
    }
    for (auto& t : producers) t.join();
    EXPECT_TRUE(in_order);
    EXPECT_EQ(received, kProducers * kPerProducer);
    for (int p = 0; p < kProducers; ++p) EXPECT_EQ(next[size_t(p)], kPerProducer) << p;
    EXPECT_EQ(q.try_swap(), 0u);  // nothing duplicated or left behind
    EXPECT_GE(swaps, 1u);
}

}  // namespace
}  // namespace tessera
