// The control thread of a render: `tessera ctl` messages on the user's queue answered or turned
// into sampler requests, with replies sent once the merge thread has done the write.
#include "app/control_server.h"

#include <pthread.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <iostream>

#include <fmt/format.h>

#include "ipc/render_registry.h"

namespace tessera {

namespace {

// Control requests from `tessera ctl` carry a reply token ahead of their path, so the merge
// thread can answer once the write is done: "\x01<token>\x02<path>".
std::string tokened(uint64_t token, const std::string& path) {
    return "\x01" + std::to_string(token) + "\x02" + path;
}

}  // namespace

std::pair<uint64_t, std::string> untoken(const std::string& payload) {
    if (payload.size() < 2 || payload[0] != '\x01') return {0, payload};
    const size_t end = payload.find('\x02');
    if (end == std::string::npos) return {0, payload};
    return {std::strtoull(payload.c_str() + 1, nullptr, 10), payload.substr(end + 1)};
}

ControlServer::ControlServer(ImageSampler& sampler, std::function<std::string()> status)
    : sampler_(sampler), status_(std::move(status)), pid_(getpid()),
      start_(process_start_time(pid_)) {
    try {
        queue_ = std::make_unique<ControlQueue>();
    } catch (const std::exception& e) {
        std::cerr << ("tessera: warning: " + std::string(e.what()) +
                      "; `tessera ctl` cannot reach this render\n");
        return;
    }
    const int purged = queue_->purge_stale(pid_, start_) + queue_->sweep_dead();
    if (purged > 0)
        std::cerr << fmt::format("tessera: purged {} stale control message(s)\n", purged);
    thread_ = std::thread([this] { loop(); });
}

ControlServer::~ControlServer() {
    {
        std::lock_guard<std::mutex> lock(wake_mutex_);
        done_.store(true);
    }
    wake_.notify_all();  // end the idle wait now, not after its 50 ms
    if (thread_.joinable()) thread_.join();
    if (!queue_) return;
    // The last replies (a `ctl stop`'s "stopped; wrote ...") still go out: up to 2 s for room.
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    for (;;) {
        flush_replies();
        {
            std::lock_guard<std::mutex> lock(mutex_);
            if (outbox_.empty()) break;
        }
        if (std::chrono::steady_clock::now() > until) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    if (warnings_ > 10)
        std::cerr << fmt::format("tessera: {} control-message warnings in all\n", warnings_);
    if (dropped_ > 0 || !outbox_.empty())
        std::cerr << fmt::format("tessera: warning: {} tessera ctl replies were not delivered "
                                 "(their senders had exited or never read them)\n",
                                 dropped_ + outbox_.size());
    queue_->purge_stale(pid_, 0);  // nothing addressed to us outlives us
}

void ControlServer::reply(uint64_t token, bool ok, const std::string& text) {
    if (token == 0 || !queue_) return;
    ControlMessage req;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        auto it = pending_.find(token);
        if (it == pending_.end()) return;
        req = it->second;
        pending_.erase(it);
    }
    send_reply(req, ok, text);
}

void ControlServer::send_reply(const ControlMessage& req, bool ok, const std::string& text) {
    ControlMessage r;
    r.reply = true;
    r.to_pid = req.from_pid;
    r.to_start = req.from_start;
    r.from_pid = pid_;
    r.from_start = start_;
    r.seq = req.seq;
    r.ok = ok;
    r.command = req.command;
    r.argument = text;
    std::lock_guard<std::mutex> lock(mutex_);
    outbox_.push_back({std::move(r), std::chrono::steady_clock::now()});
}

void ControlServer::flush_replies() {
    for (;;) {
        Outgoing out;
        {
            std::lock_guard<std::mutex> lock(mutex_);
            if (outbox_.empty()) return;
            out = outbox_.front();
        }
        if (!queue_->send(out.reply)) {
            const int err = errno;
            // No room (EAGAIN): keep it, unless nobody is left to read it or it waited 60 s.
            const bool gone = process_start_time(out.reply.to_pid) != out.reply.to_start;
            const bool stale = std::chrono::steady_clock::now() - out.queued > std::chrono::seconds(60);
            if (err == EAGAIN && !gone && !stale) {
                // The reply queue is full: of replies to exited processes, perhaps (once a s).
                const auto now = std::chrono::steady_clock::now();
                if (now - last_sweep_ > std::chrono::seconds(1)) {
                    last_sweep_ = now;
                    queue_->sweep_dead();
                }
                return;
            }
            ++dropped_;
            if (err != EAGAIN)
                warn("tessera: warning: could not reply to tessera ctl (PID " +
                     std::to_string(out.reply.to_pid) + "): " + std::strerror(err) + "\n");
        }
        std::lock_guard<std::mutex> lock(mutex_);
        outbox_.pop_front();
    }
}

void ControlServer::warn(const std::string& line) {
    ++warnings_;
    if (warnings_ <= 10) std::cerr << line;
    if (warnings_ == 10)
        std::cerr << "tessera: further control-message warnings are only counted (a flood?)\n";
}

void ControlServer::loop() {
    // Named so its CPU time can be told apart (/proc/PID/task/*/comm; the flood test reads it).
    pthread_setname_np(pthread_self(), "tessera-ctl");
    // CPU budget: this thread uses at most kCpuShare of one core on average (bursts up to
    // kCpuBurst seconds), so a flood of requests (10^5 in a few seconds) is served at the rate
    // the budget allows and costs the render threads ~1 % of a core; the surplus waits in the
    // request queue, whose senders see it full.
    auto thread_cpu = [] {
        timespec ts{};
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
        return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
    };
    double credit = kCpuBurst, last_cpu = thread_cpu();
    auto last_wall = std::chrono::steady_clock::now();
    while (!done_.load()) {
        const double cpu = thread_cpu();
        const auto wall = std::chrono::steady_clock::now();
        credit = std::min(kCpuBurst,
                          credit + kCpuShare * std::chrono::duration<double>(wall - last_wall).count() -
                              (cpu - last_cpu));
        last_cpu = cpu;
        last_wall = wall;
        if (credit < 0) {
            std::unique_lock<std::mutex> lock(wake_mutex_);
            wake_.wait_for(lock, std::chrono::duration<double>(std::min(0.1, -credit / kCpuShare)),
                           [this] { return done_.load(); });
            continue;
        }
        flush_replies();
        size_t waiting;
        {
            std::lock_guard<std::mutex> lock(mutex_);
            waiting = outbox_.size();
        }
        int handled = 0;
        // Backpressure: while replies wait for room, requests wait in their queue (senders then
        // see it full) instead of piling up here.
        if (waiting < kMaxOutbox) {
            while (handled < kBurst) {
                std::optional<ControlMessage> m = queue_->receive(pid_);
                if (!m) break;
                handle(*m);
                ++handled;
            }
        }
        if (handled == kBurst) continue;
        // Idle, or replies waiting for room: poll again soon (1 ms), else in 50 ms.
        std::unique_lock<std::mutex> lock(wake_mutex_);
        wake_.wait_for(lock, std::chrono::milliseconds(waiting > 0 ? 1 : 50),
                       [this] { return done_.load(); });
    }
}

void ControlServer::handle(const ControlMessage& m) {
    if (m.command.empty()) {
        warn("tessera: warning: ignored a " + m.argument + "\n");
        return;
    }
    if (m.reply) {
        warn("tessera: warning: ignored a stray control reply\n");
        return;
    }
    if (m.to_start != start_) {
        warn(fmt::format("tessera: ignored a control message for an earlier process "
                         "with PID {} (start time {}, this one {})\n",
                         pid_, m.to_start, start_));
        return;
    }
    TaskType type;
    if (m.command == "status") {
        send_reply(m, true, status_());
        return;
    } else if (m.command == "save") {
        type = TaskType::kWriteSnapshot;
    } else if (m.command == "preview") {
        type = TaskType::kWritePreview;
    } else if (m.command == "tev") {
        type = TaskType::kTevConnect;
    } else if (m.command == "stop") {
        type = TaskType::kWriteExit;
    } else {
        warn("tessera: warning: ignored unknown control command \"" + m.command + "\"\n");
        send_reply(m, false, "unknown command \"" + m.command + "\"");
        return;
    }
    uint64_t token;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        token = ++next_token_;
        pending_[token] = m;
    }
    sampler_.request(type, tokened(token, m.argument));
}

}  // namespace tessera
