// Test tool: floods a running render with COUNT `tessera ctl status` requests on the user's
// control queue, each tried once (a full queue refuses it), spread evenly over SECONDS (0: as fast
// as possible), reads every reply and reports what arrived. Usage: tessera_ctl_flood PID COUNT
// [SECONDS (0)]; prints one line of counts; exit 0 when every request the queue took got exactly
// its reply.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "ipc/control_queue.h"

int main(int argc, char** argv) {
    using namespace tessera;
    using Clock = std::chrono::steady_clock;
    if (argc < 3) {
        std::fprintf(stderr, "usage: %s PID COUNT [SECONDS]\n", argv[0]);
        return 2;
    }
    const pid_t target = pid_t(std::atol(argv[1]));
    const uint64_t count = std::strtoull(argv[2], nullptr, 10);
    const double spread = argc > 3 ? std::atof(argv[3]) : 0.0;
    const uint64_t target_start = process_start_time(target);
    if (target <= 0 || target_start == 0 || count == 0) {
        std::fprintf(stderr, "ctl_flood: no process %s or no count\n", argv[1]);
        return 2;
    }
    ControlQueue queue;
    const pid_t self = getpid();
    const uint64_t self_start = process_start_time(self);
    queue.purge_stale(self, self_start);

    std::atomic<uint64_t> sent{0};
    std::atomic<bool> sending{true};
    uint64_t full = 0;  // requests the full queue refused
    const auto t0 = Clock::now();
    double send_seconds = 0;
    std::thread sender([&] {
        ControlMessage m;
        m.to_pid = target;
        m.to_start = target_start;
        m.from_pid = self;
        m.from_start = self_start;
        m.command = "status";
        for (uint64_t i = 0; i < count; ++i) {
            // Attempt i is due at i/count of the spread (checked every 64 attempts).
            if (spread > 0 && i % 64 == 0) {
                const auto due = t0 + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(spread * double(i) /
                                                                        double(count)));
                std::this_thread::sleep_until(due);
            }
            m.seq = i + 1;
            if (queue.send(m)) {
                sent.fetch_add(1);
            } else {
                ++full;  // and on at once, as a flood would
            }
        }
        send_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
        sending.store(false);
    });
    std::vector<bool> got(count + 1, false);
    uint64_t replies = 0, duplicates = 0;
    auto last = Clock::now();
    for (;;) {
        bool any = false;
        while (auto r = queue.receive(self)) {
            any = true;
            if (!r->reply || r->seq == 0 || r->seq > count) continue;
            if (got[r->seq]) ++duplicates;
            got[r->seq] = true;
            ++replies;
        }
        if (any) last = Clock::now();
        if (!sending.load() && replies >= sent.load()) break;
        // Replies still missing 5 s after the last one arrived (and sending is over): lost.
        if (!sending.load() && Clock::now() - last > std::chrono::seconds(5)) break;
        if (!any) std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    sender.join();
    const double total = std::chrono::duration<double>(Clock::now() - t0).count();
    std::printf("ctl_flood: %llu of %llu requests taken by the queue in %.2f s (%llu refused: "
                "queue full), %llu replies (%llu duplicates) after %.2f s, %llu lost\n",
                (unsigned long long)sent.load(), (unsigned long long)count, send_seconds,
                (unsigned long long)full, (unsigned long long)replies,
                (unsigned long long)duplicates, total,
                (unsigned long long)(sent.load() - (replies - duplicates)));
    queue.purge_stale(self, 0);
    return replies - duplicates == sent.load() ? 0 : 1;
}
