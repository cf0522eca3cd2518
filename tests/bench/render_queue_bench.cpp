// Render-queue operations per second, shared RenderQueue against PerThreadQueue (thesis 5.2),
// 2-64 threads: (1) every thread pushes and pops in a loop (the lock's worst case), (2) one
// producer, like the merge thread, feeding N render threads. Usage: tessera_render_queue_bench
// [Google Benchmark flags, e.g. --benchmark_filter=Feed --benchmark_min_time=0.2s]
#include <benchmark/benchmark.h>

#include <memory>
#include <thread>
#include <vector>

#include "render/per_thread_queue.h"
#include "render/render_queue.h"

namespace {

using tessera::PerThreadQueue;
using tessera::RenderQueue;
using tessera::Task;
using tessera::TaskType;

constexpr int kMaxThreads = 64;

Task render_task(int tile) {
    Task t;
    t.type = TaskType::kRender;
    t.tile = tile;
    return t;
}

// Shared by the benchmark threads of one run, built before any of them starts and never freed;
// each iteration pushes one task and pops one, so both are empty between runs.
RenderQueue& shared_queue() {
    static RenderQueue* q = new RenderQueue;
    return *q;
}
PerThreadQueue& per_thread_queue() {
    static PerThreadQueue* q = new PerThreadQueue(kMaxThreads);
    return *q;
}

// (1) Each of N threads: push a task, pop a task. With the shared queue all N meet on one mutex;
// per-thread, each pushes to and pops from its own queue (a steal only when another thread took
// its task first). Items = queue operations (2 per iteration).
void BM_PushPopShared(benchmark::State& state) {
    RenderQueue& q = shared_queue();
    for (auto _ : state) {
        q.push(render_task(state.thread_index()));
        benchmark::DoNotOptimize(q.pop());
    }
    state.SetItemsProcessed(state.iterations() * 2);
}
void BM_PushPopPerThread(benchmark::State& state) {
    PerThreadQueue& q = per_thread_queue();
    const int me = state.thread_index();
    for (auto _ : state) {
        q.push(render_task(me), me);
        benchmark::DoNotOptimize(q.pop(me));
    }
    state.SetItemsProcessed(state.iterations() * 2);
}

// (2) The sampler's shape: one producer (the merge thread) pushes `kTasks` tasks, tile i going to
// owner i % N, while N render threads pop them (no work per task: pure queue cost); then the
// poison pill. Items = tasks handed over. Thread start-up is included but amortized.
constexpr int kTasks = 50000;

template <class Queue, class Pop>
void feed(benchmark::State& state, Pop pop_fn) {
    const int n = int(state.range(0));
    for (auto _ : state) {
        auto q = std::make_unique<Queue>(n);
        std::vector<std::thread> th;
        for (int w = 0; w < n; ++w) {
            th.emplace_back([&, w] {
                while (pop_fn(*q, w).type != TaskType::kPoison) {
                }
            });
        }
        for (int i = 0; i < kTasks; ++i) q->push(render_task(i % n), i % n);
        q->push(Task{}, 0);
        for (auto& t : th) t.join();
    }
    state.SetItemsProcessed(state.iterations() * kTasks);
}

struct SharedAdapter {  // RenderQueue with the PerThreadQueue call shape
    explicit SharedAdapter(int) {}
    void push(Task t, int) { q.push(std::move(t)); }
    RenderQueue q;
};

void BM_FeedShared(benchmark::State& state) {
    feed<SharedAdapter>(state, [](SharedAdapter& a, int) { return a.q.pop(); });
}
void BM_FeedPerThread(benchmark::State& state) {
    feed<PerThreadQueue>(state, [](PerThreadQueue& q, int w) { return q.pop(w); });
}

void thread_counts(benchmark::internal::Benchmark* b) {
    for (int n : {2, 4, 8, 16, 32, 64}) b->Threads(n);
}
void thread_args(benchmark::internal::Benchmark* b) {
    for (int n : {2, 4, 8, 16, 32, 64}) b->Arg(n);
}

// Touch both queues before the benchmark threads start, so none of them constructs one.
const bool g_queues_built = (shared_queue(), per_thread_queue(), true);

BENCHMARK(BM_PushPopShared)->Apply(thread_counts)->UseRealTime();
BENCHMARK(BM_PushPopPerThread)->Apply(thread_counts)->UseRealTime();
BENCHMARK(BM_FeedShared)->Apply(thread_args)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FeedPerThread)->Apply(thread_args)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
