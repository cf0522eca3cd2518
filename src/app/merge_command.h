// `tessera merge`: the exact sum of partial renders of disjoint sample ranges of one picture, or
// (--regions) the assembly of partials of disjoint regions into the whole image.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace tessera {

struct PartialFile;

struct MergeCommandOptions {
    std::vector<std::string> parts;
    std::string output;            ///< .exr, or .tspart for a partial again (a merge of merges)
    std::string png;
    bool regions = false;          ///< --regions: assemble region partials
    int jobs = 1;                  ///< --jobs: reader threads
    std::optional<uint64_t> spp;   ///< --spp: the ranges must cover [0, spp) exactly
    bool half = false;             ///< --half EXR channels
    float exposure = 0;            ///< --exposure of the PNG (stops)
    std::string tonemap = "clamp"; ///< --tonemap of the PNG
};
/// Exit 0 (output written), or 2 (a partial missing, unreadable, incomplete, duplicated,
/// overlapping or of another picture, named in the message; nothing written).
int run_merge_command(const MergeCommandOptions& options);

/// Writes a merged or assembled partial's film as o.output (EXR, or a partial for .tspart) and
/// o.png. Throws std::runtime_error naming the path.
void write_merged(const PartialFile& merged, const MergeCommandOptions& o);

}  // namespace tessera
