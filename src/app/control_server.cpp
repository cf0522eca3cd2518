// The control thread of a render: `tessera ctl` messages on the user's queue answered or turned
// into sampler requests, with replies sent once the merge thread has done the write.
#include "app/control_server.h"

#include <unistd.h>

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
    const int purged = queue_->purge_stale(pid_, start_);
    if (purged > 0)
        std::cerr << fmt::format("tessera: purged {} stale control message(s)\n", purged);
    thread_ = std::thread([this] { loop(); });
}

ControlServer::~ControlServer() {
    done_.store(true);
    if (thread_.joinable()) thread_.join();
    if (queue_) queue_->purge_stale(pid_, 0);  // nothing addressed to us outlives us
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
    if (!queue_->send(r))  // a full queue loses the reply, never stalls the render
        std::cerr << ("tessera: warning: could not reply to tessera ctl (PID " +
                      std::to_string(req.from_pid) + "): " + std::strerror(errno) + "\n");
}

void ControlServer::loop() {
    while (!done_.load()) {
        std::optional<ControlMessage> m = queue_->receive(pid_);
        if (!m) {
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
            continue;
        }
        handle(*m);
    }
}

void ControlServer::handle(const ControlMessage& m) {
    if (m.command.empty()) {
        std::cerr << ("tessera: warning: ignored a " + m.argument + "\n");
        return;
    }
    if (m.reply) {
        std::cerr << "tessera: warning: ignored a stray control reply\n";
        return;
    }
    if (m.to_start != start_) {
        std::cerr << fmt::format("tessera: ignored a control message for an earlier process "
                                 "with PID {} (start time {}, this one {})\n",
                                 pid_, m.to_start, start_);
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
        std::cerr << ("tessera: warning: ignored unknown control command \"" + m.command +
                      "\"\n");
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
