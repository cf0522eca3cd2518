// The stochastic baseline (the thesis' point of comparison): every render thread owns a full
// buffer (sample pixels + border) and renders its share of the sample range for every pixel;
// the buffers are merged into the film at the end. Memory grows with the thread count.
#include <atomic>
#include <barrier>
#include <chrono>
#include <deque>
#include <exception>
#include <thread>
#include <vector>

#include "render/image_sampler.h"
#include "render/sampler_detail.h"

namespace tessera {

namespace {

using Clock = std::chrono::steady_clock;

struct Worker {
    AccumBuffer buf;
    DropTracker drops;
    uint64_t passes = 0;
    std::exception_ptr error;
};

/// floor(total·t / n) for 0 <= t <= n without overflow: total·t = (q·n + r)·t with r < n, so
/// it is q·t + floor(r·t / n), and r·t < n² fits easily. Consecutive bounds partition the range
/// exactly, so no sample is lost to integer division (the loss the thesis found in ART).
uint64_t share_bound(uint64_t total, int t, int n) {
    const uint64_t q = total / uint64_t(n), r = total % uint64_t(n);
    return q * uint64_t(t) + r * uint64_t(t) / uint64_t(n);
}

}  // namespace

SamplerStats ImageSampler::run_stochastic(const SampleSource& source, const Splatter& splatter,
                                          Film& film, const SamplerOptions& opt,
                                          const SamplerHooks& hooks) {
    const int border = splatter.border();
    const int channels = film.layout().channels();
    const int n = opt.threads;
    const IntRect area = sample_area(film, splatter);
    const uint64_t pixels = detail::area(area);
    const uint64_t total = opt.unlimited ? 0 : opt.sample_end - opt.sample_begin;
    const uint64_t samples_total = opt.unlimited ? 0 : pixels * total;

    SamplerStats stats;
    stats.sampler = "stochastic";
    stats.tiles = n;
    stats.sample_pixels = area;

    std::vector<Worker> workers(static_cast<size_t>(n));
    if (pixels > 0) {
        for (Worker& w : workers) w.buf.reset(area.expanded(border), channels);
    }
    for (const Worker& w : workers) stats.tile_bytes += w.buf.bytes();

    detail::StopState stop;
    std::vector<Task> deferred;
    auto serve_request = [&](const Task& t) {
        if (!stop.note(t)) deferred.push_back(t);
    };
    // Requests made before run() count from the start; tile tasks left by a failed run do not.
    if (merge_queue_.try_swap() > 0) {
        for (Task& t : merge_queue_.inactive()) {
            if (t.tile < 0) serve_request(t);
        }
        merge_queue_.inactive().clear();
    }

    // Decided before any thread starts, so all of them agree on it.
    const bool skip = stop.stop || pixels == 0;
    std::atomic<bool> stop_flag{skip};
    // Unlimited rounds end together: the barrier's completion samples the flag once per round,
    // before any thread is released, so every thread sees the same decision.
    bool stop_round = false;
    auto on_round = [&]() noexcept { stop_round = stop_flag.load(); };
    std::barrier round_barrier(n, on_round);

    auto body = [&](int t) {
        Worker& w = workers[size_t(t)];
        try {
            if (opt.unlimited) {
                // Only the barrier's decision ends a round loop; a thread that read the flag
                // on its own could leave the others waiting at the barrier for ever.
                try {
                    for (uint64_t r = 0; !skip; ++r) {
                        const uint64_t s = opt.sample_begin + r * uint64_t(n) + uint64_t(t);
                        detail::render_block(source, splatter, area, s, 1, w.buf, w.drops);
                        ++w.passes;
                        merge_queue_.push(Task{TaskType::kMerge, area, t, 1, 0, 0, {}});
                        round_barrier.arrive_and_wait();
                        if (stop_round) break;
                    }
                } catch (...) {
                    stop_flag.store(true);
                    round_barrier.arrive_and_drop();
                    throw;
                }
            } else {
                const uint64_t lo = opt.sample_begin + share_bound(total, t, n);
                const uint64_t hi = opt.sample_begin + share_bound(total, t + 1, n);
                // One sample index per pass, so a stop leaves every pixel with the same set.
                for (uint64_t s = lo; s < hi && !stop_flag.load(); ++s) {
                    detail::render_block(source, splatter, area, s, 1, w.buf, w.drops);
                    ++w.passes;
                    merge_queue_.push(Task{TaskType::kMerge, area, t, 1, 0, 0, {}});
                }
            }
        } catch (...) {
            w.error = std::current_exception();
            stop_flag.store(true);
        }
        merge_queue_.push(Task{TaskType::kPoison, area, t, 0, 0, 0, {}});  // thread t is done
    };

    std::vector<std::thread> threads;
    threads.reserve(size_t(n));
    for (int t = 0; t < n; ++t) threads.emplace_back(body, t);

    uint64_t samples_done = 0;
    int finished = 0;
    double busy = 0;
    try {
        while (finished < n) {
            merge_queue_.swap();
            const auto busy_start = Clock::now();
            ++stats.swaps;
            std::deque<Task>& q = merge_queue_.inactive();
            while (!q.empty()) {
                Task t = std::move(q.front());
                q.pop_front();
                if (t.tile < 0) {
                    serve_request(t);
                    if (stop.stop) stop_flag.store(true);
                } else if (t.type == TaskType::kMerge) {
                    samples_done += pixels * t.batch;
                    if (hooks.on_progress) hooks.on_progress(samples_done, samples_total);
                } else if (t.type == TaskType::kPoison) {
                    ++finished;
                }
            }
            busy += std::chrono::duration<double>(Clock::now() - busy_start).count();
        }
    } catch (...) {
        stop_flag.store(true);
        for (std::thread& th : threads) th.join();
        throw;
    }
    for (std::thread& th : threads) th.join();
    for (const Worker& w : workers) {
        if (w.error) std::rethrow_exception(w.error);
    }

    const auto merge_start = Clock::now();
    for (Worker& w : workers) {
        // Thread order is irrelevant to the sums; it only fixes the overflow count's order.
        w.buf.merge_into(film.accum());  // carries the buffer's overflow count
        ++stats.merges;
    }
    busy += std::chrono::duration<double>(Clock::now() - merge_start).count();
    if (hooks.on_merged) hooks.on_merged(film, area.expanded(border).intersect(film.region()));

    if (merge_queue_.try_swap() > 0) {
        for (Task& t : merge_queue_.inactive()) {
            if (t.tile < 0) serve_request(t);
        }
        merge_queue_.inactive().clear();
    }
    for (const Task& t : deferred) {
        if (hooks.on_write) hooks.on_write(film, t.type, t.payload);
    }
    if (stop.write_exit && hooks.on_write) {
        hooks.on_write(film, TaskType::kWriteExit, stop.exit_payload);
    }

    DropTracker drops;
    uint64_t passes = 0;
    for (const Worker& w : workers) {
        drops.absorb(w.drops);
        passes += w.passes;
    }
    stats.samples = pixels * passes;
    stats.epochs = int(passes);
    stats.largest_batch = passes > 0 ? 1 : 0;
    detail::finish_stats(stats, drops, stop, busy);
    return stats;
}

}  // namespace tessera
