// Per-thread render queues: own-queue order, stealing, both poison semantics, blocking, and no
// task lost or duplicated under many producers and stealing consumers (run under TSan in CI).
#include "render/per_thread_queue.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <stdexcept>
#include <thread>
#include <vector>

namespace tessera {
namespace {

using namespace std::chrono_literals;

Task render_task(uint64_t id) {
    Task t;
    t.type = TaskType::kRender;
    t.scheduled = id;
    return t;
}

TEST(PerThreadQueue, RejectsZeroWorkers) {
    EXPECT_THROW(PerThreadQueue(0), std::invalid_argument);
    EXPECT_EQ(PerThreadQueue(3).workers(), 3);
}

TEST(PerThreadQueue, OwnQueueIsFifoAndNotAStealAndOwnerWrapsModuloWorkers) {
    PerThreadQueue q(2);
    q.push(render_task(1), 0);
    q.push(render_task(2), 2);  // 2 % 2 = worker 0
    q.push(render_task(3), 0);
    EXPECT_EQ(q.size(), 3u);
    EXPECT_EQ(q.pop(0).scheduled, 1u);
    EXPECT_EQ(q.pop(0).scheduled, 2u);
    EXPECT_EQ(q.pop(0).scheduled, 3u);
    EXPECT_EQ(q.steals(), 0u);
    EXPECT_EQ(q.size(), 0u);
}

TEST(PerThreadQueue, IdleWorkerStealsTheOldestTaskOfTheNextQueue) {
    PerThreadQueue q(3);
    q.push(render_task(10), 2);
    q.push(render_task(11), 2);
    q.push(render_task(20), 1);
    // Worker 0's queue is empty: it tries worker 1 first, then 2, oldest task first.
    EXPECT_EQ(q.pop(0).scheduled, 20u);
    EXPECT_EQ(q.pop(0).scheduled, 10u);
    EXPECT_EQ(q.steals(), 2u);
    EXPECT_EQ(q.pop(2).scheduled, 11u);
    EXPECT_EQ(q.steals(), 2u);
}

TEST(PerThreadQueue, PrependJumpsTheOwnQueue) {
    PerThreadQueue q(2);
    q.push(render_task(1), 1);
    q.prepend(render_task(0), 1);
    EXPECT_EQ(q.pop(1).scheduled, 0u);
    EXPECT_EQ(q.pop(1).scheduled, 1u);
}

TEST(PerThreadQueue, PushedPoisonComesAfterEveryQueuedTaskAndStays) {
    PerThreadQueue q(2);
    q.push(render_task(1), 0);
    q.push(render_task(2), 1);
    q.push(Task{}, 0);          // poison
    q.push(render_task(3), 1);  // behind the pill: dropped
    EXPECT_EQ(q.size(), 2u);
    std::vector<uint64_t> got;
    got.push_back(q.pop(1).scheduled);
    got.push_back(q.pop(1).scheduled);
    EXPECT_EQ(got, (std::vector<uint64_t>{2, 1}));
    for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(q.pop(0).type, TaskType::kPoison);
        EXPECT_EQ(q.pop(1).type, TaskType::kPoison);
    }
}

TEST(PerThreadQueue, PrependedPoisonStopsAtOnce) {
    PerThreadQueue q(2);
    q.push(render_task(1), 0);
    q.push(render_task(2), 1);
    q.prepend(Task{}, 0);
    EXPECT_EQ(q.pop(0).type, TaskType::kPoison);
    EXPECT_EQ(q.pop(1).type, TaskType::kPoison);
}

TEST(PerThreadQueue, PopBlocksUntilATaskComesToAnyQueue) {
    PerThreadQueue q(4);
    auto f = std::async(std::launch::async, [&] { return q.pop(0).scheduled; });
    EXPECT_EQ(f.wait_for(50ms), std::future_status::timeout);
    q.push(render_task(42), 3);  // another worker's queue: popped by stealing
    EXPECT_EQ(f.get(), 42u);
    EXPECT_EQ(q.steals(), 1u);
}

TEST(PerThreadQueue, PoisonWakesEverySleepingPopper) {
    constexpr int kThreads = 8;
    PerThreadQueue q(kThreads);
    std::atomic<int> exited{0};
    std::vector<std::thread> th;
    for (int i = 0; i < kThreads; ++i) {
        th.emplace_back([&, i] {
            if (q.pop(i).type == TaskType::kPoison) ++exited;
        });
    }
    std::this_thread::sleep_for(30ms);  // let them sleep
    q.push(Task{}, 0);
    for (auto& t : th) t.join();
    EXPECT_EQ(exited.load(), kThreads);
}

// The sampler's pattern under stress: producers push to random owners while every worker pops
// (own queue, then steals) until the pill; each id must come out exactly once.
TEST(PerThreadQueue, NoTaskLostOrDuplicatedUnderManyProducersAndStealingWorkers) {
    constexpr int kWorkers = 16, kProducers = 4, kPerProducer = 5000;
    constexpr int kTotal = kProducers * kPerProducer;
    PerThreadQueue q(kWorkers);
    std::vector<std::atomic<int>> seen(kTotal);
    for (auto& s : seen) s.store(0);
    std::atomic<int> popped{0};
    std::vector<std::thread> workers;
    for (int w = 0; w < kWorkers; ++w) {
        workers.emplace_back([&, w] {
            for (;;) {
                const Task t = q.pop(w);
                if (t.type == TaskType::kPoison) return;
                seen[size_t(t.scheduled)].fetch_add(1);
                ++popped;
            }
        });
    }
    std::vector<std::thread> producers;
    for (int p = 0; p < kProducers; ++p) {
        producers.emplace_back([&, p] {
            uint64_t x = 0x9e3779b97f4a7c15ull * uint64_t(p + 1);
            for (int i = 0; i < kPerProducer; ++i) {
                x ^= x << 13, x ^= x >> 7, x ^= x << 17;
                // Skewed owners (half of all tasks to worker 0) so that stealing must happen.
                const int owner = (x & 1) ? 0 : int((x >> 1) % kWorkers);
                q.push(render_task(uint64_t(p * kPerProducer + i)), owner);
            }
        });
    }
    for (auto& t : producers) t.join();
    q.push(Task{}, 0);  // after every task: drained first, then everyone exits
    for (auto& t : workers) t.join();
    EXPECT_EQ(popped.load(), kTotal);
    for (int i = 0; i < kTotal; ++i) ASSERT_EQ(seen[size_t(i)].load(), 1) << "task " << i;
    EXPECT_EQ(q.size(), 0u);
}

// Closed loop like the tiled sampler: a fixed set of tokens circulates; each pop hands the
// token back to a random owner, so queues drain and refill while workers sleep and steal.
TEST(PerThreadQueue, CirculatingTokensAreNeverLostOrDuplicated) {
    constexpr int kWorkers = 8, kTokens = 12, kRounds = 2000;
    PerThreadQueue q(kWorkers);
    std::atomic<int> handled{0};
    std::vector<std::atomic<int>> holder(kTokens);
    for (auto& h : holder) h.store(0);
    for (int i = 0; i < kTokens; ++i) q.push(render_task(uint64_t(i)), i);
    std::vector<std::thread> workers;
    for (int w = 0; w < kWorkers; ++w) {
        workers.emplace_back([&, w] {
            unsigned r = unsigned(w) * 2654435761u + 1;
            for (;;) {
                Task t = q.pop(w);
                if (t.type == TaskType::kPoison) return;
                // Nobody else may hold this token now.
                EXPECT_EQ(holder[size_t(t.scheduled)].fetch_add(1), 0);
                holder[size_t(t.scheduled)].fetch_sub(1);
                r = r * 1103515245u + 12345u;
                if (handled.fetch_add(1) + 1 >= kTokens * kRounds) {
                    q.push(Task{}, 0);
                } else {
                    q.push(std::move(t), int(r >> 16));
                }
            }
        });
    }
    for (auto& t : workers) t.join();
    // Every handled token was pushed back until the pill; the ones behind it were dropped.
    EXPECT_GE(handled.load(), kTokens * kRounds);
    EXPECT_LE(handled.load(), kTokens * kRounds + kTokens);
}

}  // namespace
}  // namespace tessera
