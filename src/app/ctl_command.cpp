// `tessera ctl`: lists this user's running renders (registry files) and sends one command to a
// render over the user's control message queue, waiting (bounded) for its reply.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "app/commands.h"
#include "ipc/control_queue.h"
#include "ipc/render_registry.h"

namespace tessera {

namespace {

struct CtlOptions {
    std::vector<std::string> args;
    double timeout = 10;
    uint64_t target_start = 0;  // hidden, for tests: address an earlier process of this PID
};

std::string eta_text(double eta) {
    if (eta < 0) return "-";
    const long s = long(eta + 0.5);
    if (s >= 3600) return fmt::format("{}h{:02}m", s / 3600, (s / 60) % 60);
    if (s >= 60) return fmt::format("{}m{:02}s", s / 60, s % 60);
    return fmt::format("{}s", s);
}

int list_renders() {
    const std::vector<RenderEntry> entries = list_entries();
    if (entries.empty()) {
        std::cout << "no running renders\n";
        return 0;
    }
    std::cout << fmt::format("{:>8}  {:>15}  {:>12}  {:>8}  {}\n", "PID", "SPP", "SAMPLES/S",
                             "ETA", "SCENE");
    for (const RenderEntry& e : entries) {
        const std::string spp = std::to_string(e.spp_done) + "/" +
                                (e.spp_target ? std::to_string(e.spp_target) : "inf");
        std::cout << fmt::format("{:>8}  {:>15}  {:>12.4g}  {:>8}  {}\n", e.pid, spp,
                                 e.samples_per_second, eta_text(e.eta_seconds), e.scene);
    }
    return 0;
}

int send_command(const CtlOptions& o) {
    const std::string& pid_text = o.args[0];
    char* end = nullptr;
    const long pid = std::strtol(pid_text.c_str(), &end, 10);
    if (pid_text.empty() || *end != '\0' || pid <= 0) {
        std::cerr << "tessera ctl: error: \"" << pid_text << "\" is neither `list` nor a PID\n";
        return 2;
    }
    if (o.args.size() < 2) {
        std::cerr << "tessera ctl: error: missing command: status | save [PATH] | preview [PATH] "
                     "| tev [HOST:PORT] | stop\n";
        return 2;
    }
    const std::string& command = o.args[1];
    static const std::vector<std::string> known = {"status", "save", "preview", "tev", "stop"};
    if (std::find(known.begin(), known.end(), command) == known.end()) {
        std::cerr << "tessera ctl: error: unknown command \"" << command
                  << "\" (status, save, preview, tev, stop)\n";
        return 2;
    }
    const bool takes_argument = command == "save" || command == "preview" || command == "tev";
    if (o.args.size() > (takes_argument ? 3u : 2u)) {
        std::cerr << "tessera ctl: error: too many arguments for " << command << "\n";
        return 2;
    }
    uint64_t target_start = o.target_start;
    if (target_start == 0) {
        RenderEntry e;
        target_start = find_entry(pid_t(pid), e) ? e.start_time : 0;
        if (target_start == 0) {
            std::cerr << "tessera ctl: error: no render of yours with PID " << pid
                      << " is running (see `tessera ctl list`)\n";
            return 2;
        }
    }
    std::unique_ptr<ControlQueue> queue;
    try {
        queue = std::make_unique<ControlQueue>();
    } catch (const std::exception& e) {
        std::cerr << "tessera ctl: error: " << e.what() << "\n";
        return 2;
    }
    const pid_t self = getpid();
    const uint64_t self_start = process_start_time(self);
    queue->purge_stale(self, self_start);  // replies meant for an earlier ctl with our PID

    ControlMessage m;
    m.to_pid = pid_t(pid);
    m.to_start = target_start;
    m.from_pid = self;
    m.from_start = self_start;
    m.seq = uint64_t(std::chrono::steady_clock::now().time_since_epoch().count()) ^
            (uint64_t(self) << 40);
    m.command = command;
    m.argument = o.args.size() > 2 ? o.args[2] : "";
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(o.timeout);
    // A full request queue (a flood of requests) empties as the render reads it: retry until
    // the deadline rather than give up at once.
    bool swept = false;
    while (!queue->send(m)) {
        if (errno == EAGAIN && !swept) {
            queue->sweep_dead();  // a full queue may hold messages for exited processes
            swept = true;
            continue;
        }
        if (errno != EAGAIN || std::chrono::steady_clock::now() >= deadline) {
            std::cerr << "tessera ctl: error: could not queue the message: "
                      << std::strerror(errno) << "\n";
            return 2;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    while (std::chrono::steady_clock::now() < deadline) {
        while (auto r = queue->receive(self)) {
            if (!r->reply || r->seq != m.seq || r->to_start != self_start) continue;
            (r->ok ? std::cout : std::cerr) << r->argument << "\n";
            return r->ok ? 0 : 1;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    std::cerr << fmt::format("tessera ctl: error: render {} did not answer within {:g} s (is it "
                             "still running? it may be loading its scene)\n",
                             pid, o.timeout);
    return 3;
}

}  // namespace

Command add_ctl_command(CLI::App& app) {
    auto opts = std::make_shared<CtlOptions>();
    CLI::App* sub = app.add_subcommand(
        "ctl", "Control running renders: list | PID status|save [PATH]|preview [PATH]|"
               "tev [HOST:PORT]|stop");
    sub->add_option("args", opts->args, "list, or PID COMMAND [ARGUMENT]")->required();
    sub->add_option("--timeout", opts->timeout, "Seconds to wait for the reply (default 10)")
        ->check(CLI::PositiveNumber);
    sub->add_option("--target-start-time", opts->target_start,
                    "Address this process start time instead of the registered one (tests)")
        ->group("");
    return {sub, [opts] {
                try {
                    if (opts->args.size() == 1 && opts->args[0] == "list") return list_renders();
                    return send_command(*opts);
                } catch (const std::exception& e) {
                    std::cerr << "tessera ctl: error: " << e.what() << "\n";
                    return 2;
                }
            }};
}

}  // namespace tessera
