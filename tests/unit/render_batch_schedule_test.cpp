// Adaptive batch schedule as a pure function: exact per-window totals, the doubling rule driven
// by simulated merge-queue lengths, the cut of the last epoch, unlimited renders and stop.
#include <gtest/gtest.h>

#include <functional>
#include <vector>

#include "core/rng.h"
#include "render/batch_schedule.h"

namespace tessera {
namespace {

/// Runs a schedule to the end. Before each next(), `queue_len(step)` is reported as the
/// inactive size after a swap. Checks that every window's items are contiguous (each starts
/// where the previous ended) and returns the per-window totals.
std::vector<uint64_t> run_schedule(BatchSchedule& sched,
                                   const std::function<size_t(int)>& queue_len,
                                   std::vector<BatchItem>* items = nullptr) {
    std::vector<uint64_t> got(size_t(sched.windows()), 0);
    for (int step = 0; step < 10000000; ++step) {
        sched.note_swap(queue_len(step));
        const auto item = sched.next();
        if (!item) break;
        EXPECT_GE(item->window, 0);
        EXPECT_LT(item->window, sched.windows());
        EXPECT_GT(item->batch, 0u);
        EXPECT_EQ(item->scheduled, got[size_t(item->window)]) << "window " << item->window;
        got[size_t(item->window)] += item->batch;
        if (items) items->push_back(*item);
    }
    return got;
}

TEST(BatchSchedule, ExactTotalForManySppAndWindowCounts) {
    const std::vector<int> window_counts = {1, 2, 3, 5, 7, 16, 17, 64, 101};
    const std::vector<uint64_t> totals = {1,  2,   3,   4,   5,   7,    8,   9,
                                          31, 100, 255, 256, 257, 1000, 4097};
    // Growth patterns: never, always, and a pseudo-random mix of queue lengths 0..5.
    const std::vector<std::function<size_t(int)>> patterns = {
        [](int) { return size_t(0); },
        [](int) { return size_t(3); },
        [](int step) { return size_t(mix64(uint64_t(step)) % 6); },
    };
    for (int w : window_counts) {
        for (uint64_t total : totals) {
            for (size_t p = 0; p < patterns.size(); ++p) {
                BatchSchedule sched(w, total);
                const auto got = run_schedule(sched, patterns[p]);
                for (int i = 0; i < w; ++i) {
                    ASSERT_EQ(got[size_t(i)], total) << "windows " << w << " total " << total
                                                     << " pattern " << p << " window " << i;
                }
                EXPECT_TRUE(sched.finished());
                EXPECT_FALSE(sched.next().has_value());
            }
        }
    }
}

TEST(BatchSchedule, WithoutGrowthEveryEpochIsOneSamplePerPixel) {
    BatchSchedule sched(3, 5);
    std::vector<BatchItem> items;
    run_schedule(
        sched, [](int) { return size_t(2); }, &items);  // 2 is not "more than 2"
    ASSERT_EQ(items.size(), 15u);
    for (size_t i = 0; i < items.size(); ++i) {
        EXPECT_EQ(items[i].window, int(i % 3));  // scan order within each epoch
        EXPECT_EQ(items[i].epoch, int(i / 3));
        EXPECT_EQ(items[i].batch, 1u);
        EXPECT_EQ(items[i].scheduled, uint64_t(i / 3));
    }
    EXPECT_EQ(sched.epochs(), 5);
    EXPECT_EQ(sched.largest_batch(), 1u);
    EXPECT_EQ(sched.growth_signals(), 0u);
}

TEST(BatchSchedule, DoublesAtNextEpochOnlyWhenInactiveQueueHeldMoreThanTwo) {
    BatchSchedule sched(2, 1000);
    auto next_batch = [&] { return sched.next().value().batch; };
    // Epoch 0 starts at 1 spp.
    EXPECT_EQ(next_batch(), 1u);
    sched.note_swap(3);           // growth signal raised during epoch 0 ...
    EXPECT_EQ(next_batch(), 1u);  // ... does not change epoch 0 itself
    EXPECT_EQ(next_batch(), 2u);  // epoch 1 doubles
    sched.note_swap(2);           // not more than two: no signal
    sched.note_swap(1);
    EXPECT_EQ(next_batch(), 2u);
    EXPECT_EQ(next_batch(), 2u);  // epoch 2 keeps the batch
    EXPECT_EQ(next_batch(), 2u);
    sched.note_swap(7);
    sched.note_swap(9);           // several signals in one epoch still double once
    EXPECT_EQ(next_batch(), 4u);  // epoch 3
    EXPECT_EQ(next_batch(), 4u);
    EXPECT_EQ(next_batch(), 4u);  // epoch 4: the flag was cleared at epoch 3's start
    EXPECT_EQ(sched.epochs(), 5);
    EXPECT_EQ(sched.growth_signals(), 3u);
    EXPECT_EQ(sched.largest_batch(), 4u);
}

TEST(BatchSchedule, LastEpochIsCutToTheTarget) {
    BatchSchedule sched(3, 10);
    std::vector<BatchItem> items;
    run_schedule(
        sched, [](int) { return size_t(5); }, &items);  // grow at every epoch
    // 1 + 2 + 4 = 7, then 8 would overshoot: the fourth epoch gets 10 − 7 = 3.
    ASSERT_EQ(items.size(), 12u);
    const uint64_t expected[] = {1, 2, 4, 3};
    for (size_t i = 0; i < items.size(); ++i) {
        EXPECT_EQ(items[i].batch, expected[i / 3]) << i;
    }
    EXPECT_EQ(sched.epochs(), 4);
    EXPECT_EQ(sched.largest_batch(), 4u);
}

TEST(BatchSchedule, ScheduledCountsPerWindowDuringAnEpoch) {
    BatchSchedule sched(3, 10);
    EXPECT_EQ(sched.epochs(), 0);
    sched.next();  // epoch 0, window 0
    sched.next();  // window 1
    EXPECT_EQ(sched.scheduled(0), 1u);
    EXPECT_EQ(sched.scheduled(1), 1u);
    EXPECT_EQ(sched.scheduled(2), 0u);
    EXPECT_EQ(sched.scheduled(3), 0u);  // out of range
}

TEST(BatchSchedule, StopEndsTheScheduleForGood) {
    BatchSchedule sched(4, 100);
    for (int i = 0; i < 6; ++i) ASSERT_TRUE(sched.next().has_value());
    sched.stop();
    EXPECT_TRUE(sched.finished());
    EXPECT_FALSE(sched.next().has_value());
    EXPECT_FALSE(sched.next().has_value());
    // What was handed out stays: windows 0, 1 have two epochs, windows 2, 3 one.
    EXPECT_EQ(sched.scheduled(0), 2u);
    EXPECT_EQ(sched.scheduled(1), 2u);
    EXPECT_EQ(sched.scheduled(2), 1u);
    EXPECT_EQ(sched.scheduled(3), 1u);
}

TEST(BatchSchedule, UnlimitedRunsUntilStopped) {
    BatchSchedule sched(4, 0, /*unlimited=*/true);
    EXPECT_TRUE(sched.unlimited());
    uint64_t per_window = 0;
    for (int i = 0; i < 4000; ++i) {
        sched.note_swap(i % 40 == 0 ? 3 : 0);
        const auto item = sched.next();
        ASSERT_TRUE(item.has_value()) << i;
        if (item->window == 0) per_window += item->batch;
    }
    EXPECT_FALSE(sched.finished());
    EXPECT_EQ(sched.epochs(), 1000);
    EXPECT_GT(sched.largest_batch(), 1u);
    EXPECT_EQ(sched.scheduled(0), per_window);
    sched.stop();
    EXPECT_FALSE(sched.next().has_value());
}

TEST(BatchSchedule, UnlimitedBatchIsCapped) {
    BatchSchedule sched(1, 0, true);
    for (int i = 0; i < 100; ++i) {
        sched.note_swap(100);
        ASSERT_TRUE(sched.next().has_value());
    }
    EXPECT_EQ(sched.largest_batch(), BatchSchedule::kMaxBatch);
}

TEST(BatchSchedule, EmptyScheduleIsFinishedAtOnce) {
    BatchSchedule no_windows(0, 10);
    EXPECT_TRUE(no_windows.finished());
    EXPECT_FALSE(no_windows.next().has_value());
    BatchSchedule no_samples(5, 0);
    EXPECT_TRUE(no_samples.finished());
    EXPECT_FALSE(no_samples.next().has_value());
    EXPECT_EQ(no_samples.largest_batch(), 0u);
}

}  // namespace
}  // namespace tessera
