// Registry files: plain key=value lines, atomic replace, staleness decided by PID + start time
// (a reused PID with another start time is a different process).
#include "ipc/render_registry.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "ipc/control_queue.h"

namespace tessera {

namespace fs = std::filesystem;

std::string registry_dir() {
    std::string dir;
    if (const char* t = std::getenv("TESSERA_RUNTIME_DIR"); t && *t) {
        dir = t;
    } else if (const char* x = std::getenv("XDG_RUNTIME_DIR"); x && *x) {
        dir = std::string(x) + "/tessera";
    } else {
        std::error_code ec;
        const fs::path tmp = fs::temp_directory_path(ec);
        dir = (ec ? fs::path("/tmp") : tmp).string() + "/tessera-" + std::to_string(getuid());
    }
    if (mkdir(dir.c_str(), 0700) != 0 && errno != EEXIST) {
        throw std::runtime_error("cannot create " + dir + ": " + std::strerror(errno));
    }
    struct stat st {};
    if (lstat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode) || st.st_uid != getuid() ||
        (st.st_mode & 0077) != 0) {
        throw std::runtime_error(dir + " is not a private directory of this user (mode 0700)");
    }
    return dir;
}

std::string format_entry(const RenderEntry& e) {
    std::ostringstream s;
    s.precision(17);
    s << "pid=" << e.pid << "\nstart_time=" << e.start_time << "\nscene=" << e.scene
      << "\noutput=" << e.output << "\nspp_done=" << e.spp_done << "\nspp_target=" << e.spp_target
      << "\nsamples_per_second=" << e.samples_per_second << "\neta_seconds=" << e.eta_seconds
      << "\nelapsed_seconds=" << e.elapsed_seconds << "\n";
    return s.str();
}

RenderEntry parse_entry(const std::string& text) {
    RenderEntry e;
    std::istringstream in(text);
    std::string line;
    auto u64 = [](const std::string& v) { return uint64_t(std::strtoull(v.c_str(), nullptr, 10)); };
    auto f64 = [](const std::string& v) { return std::strtod(v.c_str(), nullptr); };
    while (std::getline(in, line)) {
        const size_t eq = line.find('=');
        if (eq == std::string::npos) continue;
        const std::string k = line.substr(0, eq), v = line.substr(eq + 1);
        if (k == "pid") e.pid = pid_t(u64(v));
        else if (k == "start_time") e.start_time = u64(v);
        else if (k == "scene") e.scene = v;
        else if (k == "output") e.output = v;
        else if (k == "spp_done") e.spp_done = u64(v);
        else if (k == "spp_target") e.spp_target = u64(v);
        else if (k == "samples_per_second") e.samples_per_second = f64(v);
        else if (k == "eta_seconds") e.eta_seconds = f64(v);
        else if (k == "elapsed_seconds") e.elapsed_seconds = f64(v);
    }
    return e;
}

namespace {

std::string entry_path(const std::string& dir, pid_t pid) {
    return dir + "/" + std::to_string(pid) + ".render";
}

}  // namespace

bool write_entry(const RenderEntry& e) {
    try {
        const std::string dir = registry_dir();
        const std::string path = entry_path(dir, e.pid);
        const std::string tmp = path + ".tmp";
        {
            std::ofstream out(tmp, std::ios::trunc);
            out << format_entry(e);
            if (!out) return false;
        }
        return std::rename(tmp.c_str(), path.c_str()) == 0;
    } catch (const std::exception&) {
        return false;
    }
}

void remove_entry(pid_t pid) {
    try {
        std::error_code ec;
        fs::remove(entry_path(registry_dir(), pid), ec);
    } catch (const std::exception&) {
    }
}

std::vector<RenderEntry> list_entries() {
    std::vector<RenderEntry> live;
    const std::string dir = registry_dir();
    std::error_code ec;
    for (const auto& f : fs::directory_iterator(dir, ec)) {
        const std::string name = f.path().filename().string();
        if (name.size() < 8 || name.substr(name.size() - 7) != ".render") continue;
        std::ifstream in(f.path());
        std::stringstream ss;
        ss << in.rdbuf();
        const RenderEntry e = parse_entry(ss.str());
        if (e.pid > 0 && e.start_time != 0 && process_start_time(e.pid) == e.start_time) {
            live.push_back(e);
        } else {
            fs::remove(f.path(), ec);  // its process is gone (or the file is not ours to trust)
        }
    }
    std::sort(live.begin(), live.end(),
              [](const RenderEntry& a, const RenderEntry& b) { return a.pid < b.pid; });
    return live;
}

bool find_entry(pid_t pid, RenderEntry& out) {
    for (const auto& e : list_entries()) {
        if (e.pid == pid) {
            out = e;
            return true;
        }
    }
    return false;
}

}  // namespace tessera
