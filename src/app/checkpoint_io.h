// Render checkpoints: a partial file whose extra blob carries the options, the picture's
// identity and the per-window sample counts, so `tessera render --resume` continues it exactly.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "app/render_command.h"
#include "app/render_job.h"
#include "film/partial_file.h"

namespace tessera {

inline constexpr const char* kCheckpointMagic = "tessera-checkpoint 1";

/// The checkpoint's extra blob: magic line, `opt.<flag>=value` lines, the picture's identity
/// and the per-window counts ("windows=c0,c1,...").
std::string checkpoint_extra(const RenderCommandOptions& o,
                             const std::map<std::string, std::string>& identity,
                             const std::vector<uint64_t>& counts);

struct Checkpoint {
    explicit Checkpoint(PartialFile f) : file(std::move(f)) {}
    PartialFile file;
    std::map<std::string, std::string> options, identity;
    std::vector<uint64_t> windows;
    /// An adaptive render's checkpoint: its statistics are file.film.pixel_stats() (from the
    /// partial's adaptive section, or the "adaptive=" hex line older checkpoints carry).
    bool adaptive = false;
};

/// Reads a checkpoint written with checkpoint_extra. Throws FlagError ("--resume: ...") for an
/// unreadable file or a partial that is no checkpoint.
Checkpoint read_checkpoint(const std::string& path);

/// What makes two renders the same picture (checked on resume, named in the refusal).
std::map<std::string, std::string> picture_identity(const RenderJob& job, const Film& film,
                                                    const RenderCommandOptions& o);

}  // namespace tessera
