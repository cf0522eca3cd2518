// The render pipeline: scene → settings (flags override the file) → film → image sampler →
// EXR / PNG / partial / stats, with SIGINT/SIGTERM writing what is rendered before exiting.
#include "app/render_command.h"

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include <fmt/format.h>

#include "app/commands.h"
#include "app/render_job.h"
#include "film/exr_io.h"
#include "film/partial_file.h"
#include "film/png_io.h"
#include "film/splatter.h"
#include "ipc/control_queue.h"
#include "ipc/render_registry.h"
#include "ipc/terminal.h"
#include "ipc/tev_client.h"
#include "render/image_sampler.h"
#include "scene/parser.h"
#include "scene/scene_builder.h"

namespace tessera {

namespace {

std::vector<long long> parse_ints(const std::string& flag, const std::string& text, char sep,
                                  size_t count) {
    std::vector<long long> v;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, sep)) {
        try {
            size_t pos = 0;
            const long long x = std::stoll(item, &pos);
            if (pos != item.size()) throw std::invalid_argument(item);
            v.push_back(x);
        } catch (const std::exception&) {
            throw FlagError(flag + ": \"" + text + "\" is not a list of " + std::to_string(count) +
                            " integers separated by '" + sep + "'");
        }
    }
    if (v.size() != count)
        throw FlagError(flag + ": expected " + std::to_string(count) + " integers separated by '" +
                        sep + "', got \"" + text + "\"");
    return v;
}

uint64_t fnv1a(const std::string& bytes, uint64_t h = 1469598103934665603ULL) {
    for (unsigned char c : bytes) {
        h ^= c;
        h *= 1099511628211ULL;
    }
    return h;
}

std::string scene_hash(const SceneDesc& desc) {
    uint64_t h = 1469598103934665603ULL;
    for (const auto& f : desc.files) {
        std::ifstream in(f, std::ios::binary);
        std::stringstream ss;
        ss << in.rdbuf();
        h = fnv1a(ss.str(), h);
    }
    return fmt::format("{:016x}", h);
}

// The stop signal that arrived (0: none yet) and a self-pipe that wakes SignalWatcher. A handler
// rather than sigtimedwait alone: threads that libraries start before main() (e.g. a logging
// thread pool) do not have the signals blocked, and a process-directed signal may land on one
// of them — with a handler it is still seen, whichever thread runs it.
volatile sig_atomic_t g_stop_signal = 0;
int g_signal_pipe[2] = {-1, -1};

void on_stop_signal(int sig) {
    if (g_stop_signal == 0) g_stop_signal = sig;
    const int saved = errno;
    const char b = 1;
    if (g_signal_pipe[1] >= 0) {
        const ssize_t n = write(g_signal_pipe[1], &b, 1);  // full pipe: already woken
        (void)n;
    }
    errno = saved;
}

/// Installs the SIGINT/SIGTERM handler (replacing a SIG_IGN inherited from a non-interactive
/// shell) and blocks both in the calling thread, so every thread created afterwards (Embree's,
/// TBB's and ours) inherits the mask and the handler runs outside the render's hot threads.
void block_stop_signals() {
    if (g_signal_pipe[0] < 0 && pipe2(g_signal_pipe, O_CLOEXEC | O_NONBLOCK) != 0) {
        g_signal_pipe[0] = g_signal_pipe[1] = -1;
    }
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

/// Turns SIGINT/SIGTERM into a write-and-exit request. Its thread is the one of ours that
/// accepts the signals; it polls the self-pipe the handler writes to.
class SignalWatcher {
public:
    explicit SignalWatcher(ImageSampler& sampler) : sampler_(sampler) {
        thread_ = std::thread([this] {
            sigset_t set;
            sigemptyset(&set);
            sigaddset(&set, SIGINT);
            sigaddset(&set, SIGTERM);
            pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
            bool requested = false;
            while (!done_.load()) {
                pollfd pfd{g_signal_pipe[0], POLLIN, 0};
                poll(&pfd, g_signal_pipe[0] >= 0 ? 1 : 0, 100);
                char buf[16];
                if (g_signal_pipe[0] >= 0) {
                    const ssize_t n = read(g_signal_pipe[0], buf, sizeof buf);  // drain wakeups
                    (void)n;
                }
                const int sig = g_stop_signal;
                if (sig != 0 && !requested) {
                    requested = true;
                    signal_.store(sig);
                    sampler_.request(TaskType::kWriteExit);
                }
            }
            pthread_sigmask(SIG_BLOCK, &set, nullptr);
        });
    }
    ~SignalWatcher() {
        done_.store(true);
        thread_.join();
    }
    int signal() const { return signal_.load(); }

private:
    ImageSampler& sampler_;
    std::thread thread_;
    std::atomic<bool> done_{false};
    std::atomic<int> signal_{0};
};

class Progress {
public:
    explicit Progress(bool quiet) : quiet_(quiet), tty_(isatty(STDERR_FILENO)) {}
    void update(uint64_t done, uint64_t total) {
        if (quiet_) return;
        const auto now = std::chrono::steady_clock::now();
        const double since = std::chrono::duration<double>(now - last_).count();
        if (since < (tty_ ? 0.25 : 5.0) && done != total) return;
        last_ = now;
        const double elapsed = std::chrono::duration<double>(now - start_).count();
        const double rate = elapsed > 0 ? double(done) / elapsed : 0;
        std::string line;
        if (total > 0) {
            const double frac = double(done) / double(total);
            const double eta = rate > 0 ? double(total - done) / rate : 0;
            if (tty_) {
                const int w = 30, filled = int(frac * w);
                line = fmt::format("\r[{}{}] {:5.1f}%  {:.3g} samples/s  ETA {:.0f}s ",
                                   std::string(size_t(filled), '#'), std::string(size_t(w - filled), '.'),
                                   100 * frac, rate, eta);
            } else {
                line = fmt::format("progress: {:.1f}% ({} samples, {:.3g} samples/s, ETA {:.0f}s)\n",
                                   100 * frac, done, rate, eta);
            }
        } else {
            line = tty_ ? fmt::format("\r{} samples  {:.3g} samples/s ", done, rate)
                        : fmt::format("progress: {} samples ({:.3g} samples/s)\n", done, rate);
        }
        std::cerr << line << std::flush;
        printed_ = true;
    }
    void finish() {
        if (printed_ && tty_) std::cerr << "\n";
    }

private:
    bool quiet_, tty_;
    bool printed_ = false;
    std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
    std::chrono::steady_clock::time_point last_{};
};

void print_debug_sample(const RenderSource& source, const Splatter& splatter, int x, int y,
                        uint64_t s) {
    PathTrace trace;
    FilmSample fs;
    source.run(x, y, s, fs, &trace);
    for (const auto& l : trace.lines()) std::cout << l << "\n";
    const FilmLayout& layout = splatter.layout();
    std::vector<double> values(size_t(layout.value_channels()));
    layout.sample_values(fs, values.data());
    std::cout << "film values of this sample:";
    for (double v : values) std::cout << fmt::format(" {:.9g}", v);
    std::cout << "\n";
    // The splat: which pixels receive it, with which filter weight (from the same table).
    AccumBuffer probe(IntRect{x - splatter.border() - 1, y - splatter.border() - 1,
                              x + splatter.border() + 2, y + splatter.border() + 2}
                          .intersect(splatter.image()),
                      layout.channels());
    splatter.splat(fs, probe);
    const IntRect& r = probe.rect();
    for (int py = r.y0; py < r.y1; ++py)
        for (int px = r.x0; px < r.x1; ++px) {
            const int64_t w = probe.pixel(px, py)[layout.weight_channel()];
            if (w != 0)
                std::cout << fmt::format("splat to pixel ({}, {}): weight {:.9g}\n", px, py,
                                         from_fixed(w));
        }
}

}  // namespace

std::unique_ptr<RenderJob> make_render_job(const RenderCommandOptions& o) {
    auto job = std::make_unique<RenderJob>();
    ParseOptions po;
    job->desc = parse_scene_file(o.scene, po);
    SceneDesc& desc = job->desc;
    BuildOptions bo;
    bo.lenient = o.lenient;
    bo.integrator_override = o.integrator;
    job->built = build_scene(desc, bo);
    BuiltScene& built = job->built;
    RenderSettings& st = built.settings;

    // ---- flags override the scene file ----
    int& width = job->width;
    int& height = job->height;
    width = st.width;
    height = st.height;
    if (!o.resolution.empty()) {
        const auto v = parse_ints("--resolution", o.resolution, 'x', 2);
        if (v[0] <= 0 || v[1] <= 0 || v[0] > 65536 || v[1] > 65536)
            throw FlagError("--resolution: width and height must be in [1, 65536], got \"" +
                            o.resolution + "\"");
        width = int(v[0]);
        height = int(v[1]);
    }
    const uint64_t spp = job->spp = o.spp.value_or(st.spp);
    job->seed = o.seed.value_or(st.seed);
    job->threads = o.threads.value_or(int(std::max(1u, std::thread::hardware_concurrency())));
    IntegratorOptions& io = job->integrator_options;
    io = st.integrator;
    if (!o.integrator.empty()) io.name = o.integrator;
    if (o.max_depth) io.max_depth = *o.max_depth;
    std::unique_ptr<Integrator>& integrator = job->integrator;
    try {
        integrator = make_integrator(io);
    } catch (const std::invalid_argument& e) {
        throw FlagError(std::string("--integrator: ") + e.what());
    }
    FilmLayout& layout = job->layout;
    layout = FilmLayout::from_preset("s18v");
    if (st.spectral_film) layout = st.layout;
    if (!o.spectrum.empty()) {
        try {
            layout = FilmLayout::from_preset(o.spectrum);
        } catch (const std::invalid_argument& e) {
            throw FlagError(std::string("--spectrum: ") + e.what());
        }
    }
    if (integrator->is_aov()) layout = FilmLayout::aov();
    std::string filter_name = o.filter.empty() ? st.filter : (o.filter == "triangle" ? "tent" : o.filter);
    float radius = st.filter_radius;
    if (!o.filter.empty() && o.filter != desc.filter.type) radius = 0;  // that filter's default
    if (o.filter_radius) radius = *o.filter_radius;
    job->filter = make_filter(filter_name, radius, st.filter_sigma);

    // ---- region of the image to produce ----
    IntRect& region = job->region;
    region = IntRect{0, 0, width, height};
    if (st.has_crop) {
        const float* c = st.crop_window;  // pbrt: x0 x1 y0 y1 in NDC, pixel bounds by ceil
        region = IntRect{int(std::ceil(width * c[0])), int(std::ceil(height * c[2])),
                         int(std::ceil(width * c[1])), int(std::ceil(height * c[3]))}
                     .intersect(region);
    }
    if (!o.crop.empty()) {
        const auto v = parse_ints("--crop", o.crop, ',', 4);
        region = IntRect{int(v[0]), int(v[1]), int(v[2]), int(v[3])};
        if (region.empty() || !(IntRect{0, 0, width, height}.intersect(region) == region))
            throw FlagError("--crop: " + o.crop + " is empty or not inside the " +
                            std::to_string(width) + "x" + std::to_string(height) + " image");
    }
    if (!o.pixel.empty()) {
        const auto v = parse_ints("--pixel", o.pixel, ',', 2);
        region = IntRect{int(v[0]), int(v[1]), int(v[0]) + 1, int(v[1]) + 1};
        if (!(IntRect{0, 0, width, height}.intersect(region) == region))
            throw FlagError("--pixel: " + o.pixel + " is not inside the image");
    }
    uint64_t& sample_begin = job->sample_begin;
    uint64_t& sample_end = job->sample_end;
    sample_begin = 0;
    sample_end = spp;
    const bool partial = job->partial = !o.sample_range.empty();
    if (partial) {
        const auto v = parse_ints("--sample-range", o.sample_range, ':', 2);
        if (v[0] < 0 || v[1] <= v[0])
            throw FlagError("--sample-range: need 0 <= A < B, got \"" + o.sample_range + "\"");
        sample_begin = uint64_t(v[0]);
        sample_end = uint64_t(v[1]);
    }
    job->unlimited = spp == 0 && !partial;

    finish_scene(built, width, height);
    job->source = std::make_unique<RenderSource>(*built.scene, *integrator, job->seed,
                                                 st.imaging_ratio);
    job->splatter = std::make_unique<Splatter>(layout, *job->filter, IntRect{0, 0, width, height});
    job->scene_hash = scene_hash(desc);
    return job;
}

namespace {

/// Options as key=value (keys are the long flag names), so a checkpoint can carry them and a
/// resume can let the flags given on its command line override them one by one.
std::map<std::string, std::string> option_map(const RenderCommandOptions& o) {
    std::map<std::string, std::string> m;
    auto opt_u64 = [](const std::optional<uint64_t>& v) { return v ? std::to_string(*v) : ""; };
    m["scene"] = o.scene;
    m["output"] = o.output;
    m["png"] = o.png;
    m["spp"] = opt_u64(o.spp);
    m["seed"] = opt_u64(o.seed);
    m["threads"] = o.threads ? std::to_string(*o.threads) : "";
    m["resolution"] = o.resolution;
    m["spectrum"] = o.spectrum;
    m["integrator"] = o.integrator;
    m["maxdepth"] = o.max_depth ? std::to_string(*o.max_depth) : "";
    m["sampler"] = o.sampler;
    m["tile-size"] = std::to_string(o.tile_size);
    m["tile-multiplier"] = fmt::format("{:.17g}", o.tile_multiplier);
    m["filter"] = o.filter;
    m["filter-radius"] = o.filter_radius ? fmt::format("{:.9g}", *o.filter_radius) : "";
    m["crop"] = o.crop;
    m["pixel"] = o.pixel;
    m["sample-range"] = o.sample_range;
    m["exposure"] = fmt::format("{:.9g}", o.exposure);
    m["tonemap"] = o.tonemap;
    m["half"] = o.half ? "1" : "0";
    m["lenient"] = o.lenient ? "1" : "0";
    m["checkpoint"] = o.checkpoint;
    m["checkpoint-every"] = fmt::format("{:.17g}", o.checkpoint_every);
    return m;
}

void apply_option(RenderCommandOptions& o, const std::string& k, const std::string& v) {
    auto u64 = [&]() -> std::optional<uint64_t> {
        if (v.empty()) return std::nullopt;
        return std::stoull(v);
    };
    if (k == "scene") o.scene = v;
    else if (k == "output") o.output = v;
    else if (k == "png") o.png = v;
    else if (k == "spp") o.spp = u64();
    else if (k == "seed") o.seed = u64();
    else if (k == "threads")
        o.threads = v.empty() ? std::nullopt : std::optional<int>(std::stoi(v));
    else if (k == "resolution") o.resolution = v;
    else if (k == "spectrum") o.spectrum = v;
    else if (k == "integrator") o.integrator = v;
    else if (k == "maxdepth")
        o.max_depth = v.empty() ? std::nullopt : std::optional<int>(std::stoi(v));
    else if (k == "sampler") o.sampler = v;
    else if (k == "tile-size") o.tile_size = std::stoi(v);
    else if (k == "tile-multiplier") o.tile_multiplier = std::stod(v);
    else if (k == "filter") o.filter = v;
    else if (k == "filter-radius")
        o.filter_radius = v.empty() ? std::nullopt : std::optional<float>(std::stof(v));
    else if (k == "crop") o.crop = v;
    else if (k == "pixel") o.pixel = v;
    else if (k == "sample-range") o.sample_range = v;
    else if (k == "exposure") o.exposure = std::stof(v);
    else if (k == "tonemap") o.tonemap = v;
    else if (k == "half") o.half = v == "1";
    else if (k == "lenient") o.lenient = v == "1";
    else if (k == "checkpoint") o.checkpoint = v;
    else if (k == "checkpoint-every") o.checkpoint_every = std::stod(v);
}

constexpr const char* kCheckpointMagic = "tessera-checkpoint 1";

/// The checkpoint's extra blob: magic line, `opt.<flag>=value` lines, the picture's identity
/// and the per-window counts ("windows=c0,c1,...").
std::string checkpoint_extra(const RenderCommandOptions& o, const std::map<std::string,
                             std::string>& identity, const std::vector<uint64_t>& counts) {
    std::string s = std::string(kCheckpointMagic) + "\n";
    for (const auto& [k, v] : option_map(o)) s += "opt." + k + "=" + v + "\n";
    for (const auto& [k, v] : identity) s += "id." + k + "=" + v + "\n";
    s += "windows=";
    for (size_t i = 0; i < counts.size(); ++i) s += (i ? "," : "") + std::to_string(counts[i]);
    return s + "\n";
}

struct Checkpoint {
    explicit Checkpoint(PartialFile f) : file(std::move(f)) {}
    PartialFile file;
    std::map<std::string, std::string> options, identity;
    std::vector<uint64_t> windows;
};

Checkpoint read_checkpoint(const std::string& path) {
    Checkpoint c = [&] {
        try {
            return Checkpoint(read_partial(path));
        } catch (const std::exception& e) {
            throw FlagError(std::string("--resume: ") + e.what());
        }
    }();
    std::istringstream in(c.file.info.extra);
    std::string line;
    if (!std::getline(in, line) || line != kCheckpointMagic)
        throw FlagError("--resume: " + path + " is not a tessera checkpoint (a partial file?)");
    while (std::getline(in, line)) {
        const size_t eq = line.find('=');
        if (eq == std::string::npos) continue;
        const std::string k = line.substr(0, eq), v = line.substr(eq + 1);
        if (k.rfind("opt.", 0) == 0) c.options[k.substr(4)] = v;
        else if (k.rfind("id.", 0) == 0) c.identity[k.substr(3)] = v;
        else if (k == "windows") {
            std::stringstream ss(v);
            std::string item;
            while (std::getline(ss, item, ',')) c.windows.push_back(std::stoull(item));
        }
    }
    return c;
}

/// What makes two renders the same picture (checked on resume, named in the refusal).
std::map<std::string, std::string> picture_identity(const RenderJob& job, const Film& film,
                                                    const RenderCommandOptions& o) {
    const IntRect& r = job.region;
    return {{"scene_hash", job.scene_hash},
            {"seed", std::to_string(job.seed)},
            {"filter", film.metadata().at("filter")},
            {"integrator", film.metadata().at("integrator")},
            {"spectrum", job.layout.preset},
            {"resolution", fmt::format("{}x{}", job.width, job.height)},
            {"region", fmt::format("{},{},{},{}", r.x0, r.y0, r.x1, r.y1)},
            {"tile-size", std::to_string(o.tile_size)},
            {"sample_begin", std::to_string(job.sample_begin)}};
}

// Control requests from `tessera ctl` carry a reply token ahead of their path, so the merge
// thread can answer once the write is done: "\x01<token>\x02<path>".
std::string tokened(uint64_t token, const std::string& path) {
    return "\x01" + std::to_string(token) + "\x02" + path;
}
std::pair<uint64_t, std::string> untoken(const std::string& payload) {
    if (payload.size() < 2 || payload[0] != '\x01') return {0, payload};
    const size_t end = payload.find('\x02');
    if (end == std::string::npos) return {0, payload};
    return {std::strtoull(payload.c_str() + 1, nullptr, 10), payload.substr(end + 1)};
}

/// Live numbers for `ctl status` / `ctl list`, written by the merge thread, read by others.
struct LiveStatus {
    std::atomic<uint64_t> samples_done{0}, samples_total{0}, spp_done{0};
    std::atomic<double> rate{0}, eta{-1}, elapsed{0};
};

/// The control thread: polls this process's messages on the user's queue (never blocking the
/// render), answers `status` itself and turns the other commands into sampler requests whose
/// replies the merge thread sends after the write (reply()).
class ControlServer {
public:
    ControlServer(ImageSampler& sampler, std::function<std::string()> status)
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
    ~ControlServer() {
        done_.store(true);
        if (thread_.joinable()) thread_.join();
        if (queue_) queue_->purge_stale(pid_, 0);  // nothing addressed to us outlives us
    }
    uint64_t start_time() const { return start_; }

    /// Merge thread: answers the request behind `token` (0: none, e.g. a key or a signal).
    void reply(uint64_t token, bool ok, const std::string& text) {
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

private:
    void send_reply(const ControlMessage& req, bool ok, const std::string& text) {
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
    void loop() {
        while (!done_.load()) {
            std::optional<ControlMessage> m = queue_->receive(pid_);
            if (!m) {
                std::this_thread::sleep_for(std::chrono::milliseconds(50));
                continue;
            }
            handle(*m);
        }
    }
    void handle(const ControlMessage& m) {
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

    ImageSampler& sampler_;
    std::function<std::string()> status_;
    const pid_t pid_;
    const uint64_t start_;
    std::unique_ptr<ControlQueue> queue_;
    std::mutex mutex_;
    std::map<uint64_t, ControlMessage> pending_;
    uint64_t next_token_ = 0;
    std::atomic<bool> done_{false};
    std::thread thread_;
};

std::string replace_extension(const std::string& path, const std::string& ext) {
    const size_t slash = path.find_last_of('/');
    const size_t dot = path.find_last_of('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return path + ext;
    return path.substr(0, dot) + ext;
}

/// Lower-case extension of a path ("" when none).
std::string lower_extension(const std::string& path) {
    std::string e = std::filesystem::path(path).extension().string();
    for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
    return e;
}

/// -o names what is written: an OpenEXR image, or a sample-range partial.
void check_output_flag(const RenderCommandOptions& o) {
    if (o.output.empty()) return;
    const std::string e = lower_extension(o.output);
    if (e == ".exr" || e == ".tspart") return;
    throw FlagError("-o/--output: " + o.output + ": Tessera writes spectral OpenEXR images, so the "
                    "name must end in .exr (or .tspart for a --sample-range partial)" +
                    (e == ".png" ? "; use --png " + o.output + " for a tonemapped PNG" : ""));
}

int render(const RenderCommandOptions& cmdline) {
    // ---- resume: the checkpoint's options, overridden by the flags given now ----
    RenderCommandOptions o = cmdline;
    std::optional<Checkpoint> ck;
    if (!cmdline.resume.empty()) {
        ck = read_checkpoint(cmdline.resume);
        RenderCommandOptions merged;
        for (const auto& [k, v] : ck->options) apply_option(merged, k, v);
        const auto now = option_map(cmdline);
        for (const std::string& k : cmdline.given)
            if (now.count(k)) apply_option(merged, k, now.at(k));
        if (!cmdline.scene.empty()) merged.scene = cmdline.scene;
        merged.quiet = cmdline.quiet;
        merged.tev = cmdline.tev;
        merged.stats_json = cmdline.stats_json;
        merged.resume = cmdline.resume;
        if (merged.checkpoint.empty()) merged.checkpoint = cmdline.resume;
        o = merged;
    }
    if (o.scene.empty()) throw FlagError("a scene file is required (or --resume CHECKPOINT)");
    check_output_flag(o);
    if (!(o.checkpoint_every > 0))
        throw FlagError("--checkpoint-every: must be > 0 seconds");
    if ((!o.checkpoint.empty() || ck) && o.sampler == "stochastic")
        throw FlagError("--checkpoint/--resume need the tiled sampler: the stochastic sampler "
                        "keeps no per-window sample counts");

    std::unique_ptr<RenderJob> job = make_render_job(o);
    const RenderSource& source = *job->source;
    const Splatter& splatter = *job->splatter;
    const FilmLayout& layout = job->layout;
    const int width = job->width, height = job->height, threads = job->threads;
    const uint64_t seed = job->seed, sample_begin = job->sample_begin, sample_end = job->sample_end;
    const bool partial = job->partial, unlimited = job->unlimited;
    const Filter* filter = job->filter.get();
    const Integrator* integrator = job->integrator.get();
    const IntegratorOptions& io = job->integrator_options;
    const RenderSettings& st = job->built.settings;

    if (!o.debug_sample.empty()) {
        const auto v = parse_ints("--debug-sample", o.debug_sample, ',', 3);
        // Pixels up to the filter border outside the image are sampled too (their splats reach
        // the edge pixels), so their samples can be re-run as well.
        const IntRect sampled = IntRect{0, 0, width, height}.expanded(splatter.border());
        if (!sampled.contains(int(v[0]), int(v[1])) || v[2] < 0)
            throw FlagError(fmt::format("--debug-sample: {} is not a sampled pixel (x in [{}, {}), "
                                        "y in [{}, {}): the image and its filter border) and a "
                                        "sample index >= 0",
                                        o.debug_sample, sampled.x0, sampled.x1, sampled.y0,
                                        sampled.y1));
        print_debug_sample(source, splatter, int(v[0]), int(v[1]), uint64_t(v[2]));
        return 0;
    }

    Film film(layout, width, height, job->region);
    const std::string& shash = job->scene_hash;
    auto& md = film.metadata();
    md["seed"] = std::to_string(seed);
    md["spp"] = unlimited ? "unlimited" : std::to_string(sample_end - sample_begin);
    md["sample_range"] = std::to_string(sample_begin) + ":" + (unlimited ? "" : std::to_string(sample_end));
    md["sampler"] = o.sampler;
    md["threads"] = std::to_string(threads);
    md["filter"] = fmt::format("{}:{}", filter->name(), filter->radius());
    md["integrator"] = fmt::format("{}:maxdepth={}", integrator->name(), io.max_depth);
    if (!st.integrator_substituted_from.empty())
        md["integrator_substituted"] = st.integrator_substituted_from + " -> " + integrator->name();
    md["spectrum"] = layout.preset;
    md["scene"] = o.scene;
    md["scene_hash"] = shash;
    md["version"] = TESSERA_VERSION;
    const std::map<std::string, std::string> identity = picture_identity(*job, film, o);

    // The Film's filename, when -o is not given: pbrt-v4 picks the format by extension. Tessera's
    // image is always the spectral EXR, so a non-EXR name gets the EXR beside it (same stem), and
    // a .png name also gets the tonemapped PNG pbrt would write there.
    std::string output = o.output;
    if (output.empty()) {
        const std::string e = lower_extension(st.filename);
        output = e == ".exr" ? st.filename : replace_extension(st.filename, ".exr");
        if (e == ".png" && o.png.empty() && !partial) o.png = st.filename;
        if (e != ".exr" && e != ".png" && !o.quiet)
            std::cerr << "tessera: warning: Film \"filename\" " << st.filename
                      << " is not an EXR; writing " << output << "\n";
        if (partial) output += ".tspart";
    }
    TonemapOptions tm;
    tm.exposure = o.exposure;
    tm.op = parse_tonemap_operator(o.tonemap);
    ExrOptions eo;
    eo.half = o.half;

    SamplerOptions so;
    so.kind = o.sampler == "stochastic" ? SamplerOptions::Kind::kStochastic : SamplerOptions::Kind::kTiled;
    so.threads = threads;
    so.tile_size = o.tile_size;
    so.tile_multiplier = o.tile_multiplier;
    so.sample_begin = sample_begin;
    so.sample_end = unlimited ? sample_begin + 1 : sample_end;
    so.unlimited = unlimited;

    if (ck) {
        // Refuse anything that would make the continued sums a different picture.
        std::vector<std::pair<std::string, std::string>> checks(identity.begin(), identity.end());
        std::stable_partition(checks.begin(), checks.end(),
                              [](const auto& kv) { return kv.first == "scene_hash"; });
        for (const auto& [k, v] : checks) {
            const auto it = ck->identity.find(k);
            const std::string was = it == ck->identity.end() ? "(none)" : it->second;
            if (was != v)
                throw FlagError(fmt::format(
                    "--resume: {} does not belong to this render: its {} is {}, this render's "
                    "is {}{}",
                    o.resume, k, was, v,
                    k == "scene_hash" ? " (another scene, or the scene file changed)" : ""));
        }
        const std::vector<IntRect> windows = make_windows(sample_area(film, splatter), o.tile_size);
        if (ck->windows.size() != windows.size() || !(ck->file.film.region() == film.region()) ||
            ck->file.film.layout().channels() != layout.channels())
            throw FlagError("--resume: " + o.resume + " has another window or channel layout");
        const uint64_t have = *std::max_element(ck->windows.begin(), ck->windows.end());
        if (!unlimited && have > sample_end - sample_begin)
            throw FlagError(fmt::format("--resume: {} already holds {} spp in some windows, more "
                                        "than the {} asked for",
                                        o.resume, have, sample_end - sample_begin));
        film.accum() = ck->file.film.accum();
        so.window_start = ck->windows;
    }

    ImageSampler sampler;
    LiveStatus live;
    const pid_t pid = getpid();
    const std::string checkpoint_on_stop =
        so.kind == SamplerOptions::Kind::kTiled
            ? (o.checkpoint.empty() ? output + ".checkpoint" : o.checkpoint)
            : "";

    auto write_outputs = [&](const Film& f, double seconds, const std::string& exr_path,
                             const std::string& png_path) {
        // f is always `film` (the sampler's hooks hand it back): set this write's metadata on it
        // in place, so writing never copies the master image (3.3 GB at 4K with s46e).
        Film& copy = film;
        (void)f;
        copy.metadata()["render_seconds"] = fmt::format("{:.3f}", seconds);
        // Samples per pixel this image actually holds (a snapshot of a running render holds
        // fewer than the target): the least any render window has merged.
        const std::vector<uint64_t>& held = sampler.window_samples();
        copy.metadata()["spp_done"] =
            held.empty() ? copy.metadata()["spp"]
                         : std::to_string(*std::min_element(held.begin(), held.end()));
        copy.metadata()["overflows"] = std::to_string(f.accum().overflows());
        if (partial) {
            PartialInfo pi;
            pi.scene_hash = shash;
            pi.seed = seed;
            pi.filter = copy.metadata()["filter"];
            pi.integrator = copy.metadata()["integrator"];
            pi.sample_begin = sample_begin;
            pi.sample_end = sample_end;
            pi.spp = sample_end - sample_begin;
            write_partial(exr_path, copy, pi);
        } else {
            write_exr(exr_path, copy, eo);
        }
        if (!png_path.empty()) write_png(png_path, copy, tm);
    };
    // Merge thread (or after run()): the raw sums with the per-window counts they hold.
    auto write_checkpoint = [&](const Film& f, const std::string& path) {
        if (path.empty() || so.kind != SamplerOptions::Kind::kTiled) return;
        const std::vector<uint64_t>& counts = sampler.window_samples();
        PartialInfo pi;
        pi.scene_hash = shash;
        pi.seed = seed;
        pi.filter = f.metadata().at("filter");
        pi.integrator = f.metadata().at("integrator");
        pi.sample_begin = sample_begin;
        pi.sample_end = unlimited ? 0 : sample_end;
        pi.spp = counts.empty() ? 0 : *std::min_element(counts.begin(), counts.end());
        pi.extra = checkpoint_extra(o, identity, counts);
        write_partial(path, f, pi);  // temp file + rename: a crash keeps the previous one
    };

    const uint64_t target_spp = unlimited ? 0 : sample_end - sample_begin;
    auto status_text = [&] {
        return fmt::format(
            "pid {} scene {} spp {}/{} samples/s {:.4g} eta {} elapsed {:.1f}s output {}", pid,
            o.scene, live.spp_done.load(), unlimited ? "unlimited" : std::to_string(target_spp),
            live.rate.load(), live.eta.load() < 0 ? "-" : fmt::format("{:.0f}s", live.eta.load()),
            live.elapsed.load(), output);
    };
    ControlServer control(sampler, status_text);
    SignalWatcher signals(sampler);
    RenderEntry entry;
    entry.pid = pid;
    entry.start_time = control.start_time();
    entry.scene = o.scene;
    entry.output = output;
    entry.spp_target = target_spp;
    write_entry(entry);
    struct EntryGuard {
        pid_t pid;
        ~EntryGuard() { remove_entry(pid); }
    } entry_guard{pid};

    // ---- live view ----
    std::unique_ptr<TevClient> tev;
    TevEndpoint tev_endpoint;
    auto tev_connect = [&](const Film& f, const std::string& where) {
        tev_endpoint = parse_tev_endpoint(where.empty() ? tev_endpoint.str() : where);
        if (!tev) {
            const std::string name = std::filesystem::path(output).filename().string();
            tev = std::make_unique<TevClient>(name, f.region().width(), f.region().height(),
                                              std::vector<std::string>{"R", "G", "B"});
        }
        tev->connect(tev_endpoint);
    };
    auto tev_send = [&](const Film& f, const IntRect& w) {
        if (!tev || w.empty()) return;
        std::vector<float> px;
        px.reserve(size_t(w.width()) * size_t(w.height()) * 3);
        for (int y = w.y0; y < w.y1; ++y)
            for (int x = w.x0; x < w.x1; ++x) {
                const Vec3d rgb = f.pixel_rgb(x, y);  // what film_readout writes as R, G, B
                px.push_back(float(rgb.x));
                px.push_back(float(rgb.y));
                px.push_back(float(rgb.z));
            }
        const IntRect& r = f.region();
        tev->update(w.x0 - r.x0, w.y0 - r.y0, w.width(), w.height(), std::move(px));
    };
    if (o.tev) {
        try {
            tev_endpoint = parse_tev_endpoint(*o.tev);
        } catch (const std::invalid_argument& e) {
            throw FlagError(std::string("--tev: ") + e.what());
        }
    }

    Progress progress(o.quiet);
    const auto t0 = std::chrono::steady_clock::now();
    auto seconds = [&] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    auto last_checkpoint = std::chrono::steady_clock::now();
    auto last_registry = last_checkpoint;
    const uint64_t area_pixels = [&] {
        uint64_t a = 0;
        for (const IntRect& w : make_windows(sample_area(film, splatter), o.tile_size))
            a += uint64_t(w.width()) * uint64_t(w.height());
        return a;
    }();
    uint64_t samples_first = UINT64_MAX;  // progress count when this run started reporting
    std::atomic<bool> stop_by_user{false};

    SamplerHooks hooks;
    hooks.on_progress = [&](uint64_t done, uint64_t total) {
        progress.update(done, total);
        const double el = seconds();
        if (samples_first == UINT64_MAX) samples_first = done;
        const double rate = el > 0 ? double(done - std::min(done, samples_first)) / el : 0;
        live.samples_done.store(done);
        live.samples_total.store(total);
        live.rate.store(rate);
        live.elapsed.store(el);
        live.eta.store(total > 0 && rate > 0 ? double(total - std::min(total, done)) / rate : -1);
        const auto now = std::chrono::steady_clock::now();
        if (now - last_registry > std::chrono::milliseconds(500) || done == total) {
            last_registry = now;
            const auto& counts = sampler.window_samples();
            const uint64_t spp_done =
                counts.empty() ? (area_pixels ? done / area_pixels : 0)
                               : *std::min_element(counts.begin(), counts.end());
            live.spp_done.store(spp_done);
            entry.spp_done = spp_done;
            entry.samples_per_second = rate;
            entry.eta_seconds = live.eta.load();
            entry.elapsed_seconds = el;
            write_entry(entry);
        }
    };
    hooks.on_merged = [&](const Film& f, const IntRect& window) {
        tev_send(f, window);
        if (!o.checkpoint.empty() &&
            std::chrono::steady_clock::now() - last_checkpoint >
                std::chrono::duration<double>(o.checkpoint_every)) {
            write_checkpoint(f, o.checkpoint);
            last_checkpoint = std::chrono::steady_clock::now();
        }
    };
    const std::string default_png =
        o.png.empty() ? replace_extension(output, ".png") : o.png;
    hooks.on_write = [&](const Film& f, TaskType type, const std::string& payload) {
        const auto [token, path] = untoken(payload);
        try {
            switch (type) {
                case TaskType::kWriteSnapshot: {
                    const std::string out = path.empty() ? output : path;
                    write_outputs(f, seconds(), out, path.empty() ? o.png : "");
                    if (!o.quiet) std::cerr << ("\ntessera: wrote " + out + "\n");
                    control.reply(token, true, "wrote " + out);
                    break;
                }
                case TaskType::kWritePreview: {
                    const std::string png = path.empty() ? default_png : path;
                    write_outputs(f, seconds(), output, png);
                    if (!o.quiet)
                        std::cerr << ("\ntessera: wrote " + output + " and " + png + "\n");
                    control.reply(token, true, "wrote " + output + " and " + png);
                    break;
                }
                case TaskType::kTevConnect:
                    tev_connect(f, path);
                    tev_send(f, f.region());  // a (re)connect repaints the whole image
                    control.reply(token, true, "connecting to tev at " + tev_endpoint.str());
                    break;
                case TaskType::kWriteExit: {
                    if (signals.signal() == 0) stop_by_user.store(true);
                    write_outputs(f, seconds(), output, o.png);
                    write_checkpoint(f, checkpoint_on_stop);
                    if (!o.quiet && !checkpoint_on_stop.empty())
                        std::cerr << ("\ntessera: stopped; wrote " + output + " and checkpoint " +
                                      checkpoint_on_stop + " (continue with: tessera render "
                                      "--resume " + checkpoint_on_stop + ")\n");
                    control.reply(token, true, "stopped; wrote " + output);
                    break;
                }
                default:
                    break;
            }
        } catch (const std::exception& e) {
            // A failed write (bad path from ctl) must not end the render.
            std::cerr << ("tessera: warning: " + std::string(e.what()) + "\n");
            control.reply(token, false, e.what());
        }
    };
    if (o.tev) sampler.request(TaskType::kTevConnect, *o.tev);

    // Reads keys only when stdin is a TTY; its destructor (or a crash handler) restores the mode.
    auto keys = std::make_unique<TerminalKeys>([&](char c) {
            switch (c) {
                case 's': sampler.request(TaskType::kWriteSnapshot); break;
                case 'p': sampler.request(TaskType::kWritePreview); break;
                case 't': sampler.request(TaskType::kTevConnect); break;
                case 'q': sampler.request(TaskType::kWriteExit); break;
                case 'h':
                    std::cerr << "\nkeys: s save  p preview (EXR + PNG)  t connect tev  "
                                 "q write and quit  h help\n";
                    break;
                default: break;
            }
        });
    SamplerStats stats = sampler.run(source, splatter, film, so, hooks);
    keys.reset();  // terminal mode back before the summary is printed
    progress.finish();
    if (!stats.stopped_early) {
        write_outputs(film, stats.wall_seconds, output, o.png);
        if (!o.checkpoint.empty()) write_checkpoint(film, o.checkpoint);
    }
    if (tev) {
        tev_send(film, film.region());
        tev->flush(5.0);
    }

    if (stats.dropped > 0)
        std::cerr << fmt::format(
            "tessera: warning: {} non-finite sample(s) were dropped; the first: "
            "tessera render {} --debug-sample {},{},{}\n",
            stats.dropped, o.scene, stats.first_dropped.x, stats.first_dropped.y,
            stats.first_dropped.s);
    if (stats.overflows > 0)
        std::cerr << fmt::format("tessera: warning: {} fixed-point overflow(s) were clamped\n",
                                 stats.overflows);
    if (!o.stats_json.empty()) {
        std::ofstream js(o.stats_json);
        js << to_json(stats, {{"peak_rss_bytes", std::to_string(peak_rss_bytes())},
                              {"master_image_bytes", std::to_string(film.accum().bytes())},
                              {"width", std::to_string(width)},
                              {"height", std::to_string(height)},
                              {"channels", std::to_string(layout.channels())},
                              {"spp", std::to_string(sample_end - sample_begin)},
                              {"scene", json_quote(o.scene)}})
           << "\n";
        if (!js) throw std::runtime_error("cannot write " + o.stats_json);
    }
    if (!o.quiet) {
        std::cerr << fmt::format("rendered {} samples in {:.2f} s ({:.4g} samples/s, {} threads, {})\n",
                                 stats.samples, stats.wall_seconds, stats.samples_per_second,
                                 threads, o.sampler);
        std::cerr << "wrote " << output << (o.png.empty() ? "" : " and " + o.png) << "\n";
    }
    if (stop_by_user.load()) return 0;
    if (signals.signal() == SIGINT) return 130;
    if (signals.signal() == SIGTERM) return 143;
    return 0;
}

}  // namespace

int run_render_command(const RenderCommandOptions& o) {
    block_stop_signals();
    try {
        return render(o);
    } catch (const SceneError& e) {
        std::cerr << e.what() << "\n";
        return 2;
    } catch (const FlagError& e) {
        std::cerr << "tessera render: error: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "tessera render: error: " << e.what() << "\n";
        return 2;
    }
}

int run_merge_command(const MergeCommandOptions& o) {
    try {
        std::vector<PartialFile> parts;
        for (const auto& p : o.parts) parts.push_back(read_partial(p));
        PartialFile merged = merge_partial_files(parts);
        const std::string& out = o.output;
        if (out.size() > 7 && out.substr(out.size() - 7) == ".tspart")
            write_partial(out, merged.film, merged.info);
        else
            write_exr(out, merged.film);
        if (!o.png.empty()) write_png(o.png, merged.film);
        return 0;
    } catch (const std::exception& e) {
        std::cerr << "tessera merge: error: " << e.what() << "\n";
        return 2;
    }
}

int run_hash_command(const HashCommandOptions& o) {
    try {
        const ImageData img = read_image(o.image);
        IntRect w{img.x0, img.y0, img.x0 + img.width, img.y0 + img.height};
        if (!o.window.empty()) {
            const auto v = parse_ints("--window", o.window, ',', 4);
            const IntRect want{int(v[0]), int(v[1]), int(v[2]), int(v[3])};
            if (want.empty() || !(w.intersect(want) == want))
                throw FlagError("--window: " + o.window + " is not inside the data window of " +
                                o.image);
            w = want;
        }
        uint64_t h = 1469598103934665603ULL;
        for (const auto& c : img.channels) h = fnv1a(c + '\0', h);
        for (int y = w.y0; y < w.y1; ++y)
            for (int x = w.x0; x < w.x1; ++x)
                for (size_t c = 0; c < img.channels.size(); ++c) {
                    const float f = img.value(x, y, int(c));
                    h = fnv1a(std::string(reinterpret_cast<const char*>(&f), sizeof f), h);
                }
        std::cout << fmt::format("{:016x}", h) << "\n";
        return 0;
    } catch (const std::exception& e) {
        std::cerr << "tessera hash: error: " << e.what() << "\n";
        return 2;
    }
}

Command add_render_command(CLI::App& app) {
    auto opts = std::make_shared<RenderCommandOptions>();
    RenderCommandOptions& r = *opts;
    CLI::App* render = app.add_subcommand("render", "Render a pbrt-v4 scene to a spectral EXR");
    render->add_option("scene", r.scene, "Scene file (pbrt-v4 format; optional with --resume)");
    render->add_option("-o,--output", r.output,
                       "Output EXR (default: the Film's filename); with --sample-range, the partial file");
    render->add_option("--png", r.png, "Also write a tonemapped sRGB PNG");
    render->add_option("--spp", r.spp, "Samples per pixel (0 = until stopped)");
    render->add_option("--seed", r.seed, "Seed of the counter-based random stream (overrides the file)");
    render->add_option("--threads", r.threads, "Render threads (default: hardware threads)")
        ->check(CLI::PositiveNumber);
    render->add_option("--resolution", r.resolution, "Image size WxH (overrides the Film)");
    render->add_option("--spectrum", r.spectrum,
                       "Film bands: s8v (380-700/40nm), s11e (340-780/40nm), s18v (380-740/20nm, "
                       "default), s46e (360-820/10nm)");
    render->add_option("--integrator", r.integrator, "path | direct | albedo | normal | depth");
    render->add_option("--maxdepth", r.max_depth, "Maximum path depth (overrides the Integrator)");
    render->add_option("--sampler", r.sampler, "tiled (default) | stochastic")
        ->check(CLI::IsMember({"tiled", "stochastic"}));
    render->add_option("--tile-size", r.tile_size, "Render window edge in pixels (default 32)")
        ->check(CLI::PositiveNumber);
    render->add_option("--tile-multiplier", r.tile_multiplier,
                       "Tiles = ceil(threads x multiplier) (default 1.5)")
        ->check(CLI::PositiveNumber);
    render->add_option("--filter", r.filter, "box | tent | gaussian | mitchell (default: the scene's)")
        ->check(CLI::IsMember({"box", "tent", "triangle", "gaussian", "mitchell"}));
    render->add_option("--filter-radius", r.filter_radius, "Filter radius in pixels")
        ->check(CLI::PositiveNumber);
    render->add_option("--crop", r.crop, "Render only pixels [x0,x1) x [y0,y1): x0,y0,x1,y1");
    render->add_option("--pixel", r.pixel, "Render only pixel x,y");
    render->add_option("--sample-range", r.sample_range,
                       "Render samples [A,B) of every pixel into a partial file (merge with `tessera merge`)");
    render->add_option("--debug-sample", r.debug_sample,
                       "Re-run sample s of pixel (x,y) and print its path: x,y,s");
    render->add_option("--stats-json", r.stats_json, "Write render statistics as JSON");
    render->add_option("--exposure", r.exposure, "PNG exposure in stops (default 0)");
    render->add_option("--tonemap", r.tonemap, "PNG tonemap operator: clamp | reinhard | filmic")
        ->check(CLI::IsMember({"clamp", "reinhard", "filmic"}));
    render->add_flag("--half", r.half, "Write half-float EXR channels");
    render->add_flag("--lenient", r.lenient, "Unsupported scene parameters are warnings, not errors");
    render->add_flag("-q,--quiet", r.quiet, "No progress or summary output");
    render->add_option("--checkpoint", r.checkpoint,
                       "Write the exact render state here periodically and on every stop");
    render->add_option("--checkpoint-every", r.checkpoint_every,
                       "Seconds between checkpoints (default 300)");
    render->add_option("--resume", r.resume,
                       "Continue a checkpoint (its options; flags given here override them)");
    render->add_option("--tev", r.tev, "Live view in tev at HOST:PORT (default 127.0.0.1:14158)")
        ->expected(0, 1)
        ->default_str("");
    return {render, [opts, render] {
                opts->given.clear();
                for (const CLI::Option* opt : render->get_options()) {
                    if (opt->count() > 0 && !opt->get_lnames().empty())
                        opts->given.push_back(opt->get_lnames().front());
                }
                return run_render_command(*opts);
            }};
}

Command add_merge_command(CLI::App& app) {
    auto opts = std::make_shared<MergeCommandOptions>();
    MergeCommandOptions& m = *opts;
    CLI::App* merge = app.add_subcommand("merge", "Exactly merge partial renders of disjoint sample ranges");
    merge->add_option("parts", m.parts, "Partial files (from render --sample-range)")->required();
    merge->add_option("-o,--output", m.output, "Output EXR, or a partial file if it ends in .tspart")
        ->required();
    merge->add_option("--png", m.png, "Also write a tonemapped sRGB PNG");
    return {merge, [opts] { return run_merge_command(*opts); }};
}

Command add_hash_command(CLI::App& app) {
    auto opts = std::make_shared<HashCommandOptions>();
    HashCommandOptions& h = *opts;
    CLI::App* hash = app.add_subcommand("hash", "Print a hash of an image's pixel data (for tests and CI)");
    hash->add_option("image", h.image, "Image file (EXR, PNG, ...)")->required();
    hash->add_option("--window", h.window, "Only pixels [x0,x1) x [y0,y1): x0,y0,x1,y1");
    return {hash, [opts] { return run_hash_command(*opts); }};
}

}  // namespace tessera
