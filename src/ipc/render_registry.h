// Registry of this user's running renders for `tessera ctl list`: one small key=value file per
// render in $XDG_RUNTIME_DIR/tessera (or a private per-user directory in the system temp dir),
// rewritten atomically while rendering, removed at exit, and swept when its process is gone.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace tessera {

struct RenderEntry {
    pid_t pid = 0;
    uint64_t start_time = 0;   ///< process_start_time(pid) when registered
    std::string scene;
    std::string output;
    uint64_t spp_done = 0;     ///< samples per pixel every pixel has (minimum over windows)
    uint64_t spp_target = 0;   ///< 0: unlimited
    double samples_per_second = 0;
    double eta_seconds = -1;   ///< < 0: unknown / unlimited
    double elapsed_seconds = 0;
};

/// The registry directory ($TESSERA_RUNTIME_DIR, else $XDG_RUNTIME_DIR/tessera, else
/// <temp>/tessera-<uid>), created with mode 0700. Throws std::runtime_error when it exists but
/// belongs to another user or is open to others.
std::string registry_dir();

/// key=value text of an entry, and back (nullopt-free: unknown keys ignored, bad numbers → 0).
std::string format_entry(const RenderEntry& e);
RenderEntry parse_entry(const std::string& text);

/// Writes <dir>/<pid>.render atomically (temp file + rename). Returns false on I/O failure.
bool write_entry(const RenderEntry& e);
/// Removes the file of pid (no error if absent).
void remove_entry(pid_t pid);
/// Entries whose process still runs with the recorded start time, sorted by pid; files of
/// vanished processes (or unreadable ones) are deleted.
std::vector<RenderEntry> list_entries();
/// The live entry of pid, if any.
bool find_entry(pid_t pid, RenderEntry& out);

}  // namespace tessera
