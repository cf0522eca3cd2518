// Exact merges of partial files by path, for `tessera merge` and the Slurm merge job: every
// file's header is checked first (one picture, every sample range or region once, named by file),
// then the files are read once each, in `jobs` groups, each group added row by row into the
// single sum while that row is in the cache (memory: the sum plus a row buffer per thread).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "film/partial_file.h"

namespace tessera {

struct PartialMergeOptions {
    int jobs = 1;                 ///< reader threads (>= 1), each adding a group of the files
    std::optional<uint64_t> spp;  ///< ranges only: the ranges must cover [0, spp) exactly
};

/// Sum of sample-range partials of one picture (a merge of merges included). Refuses, with a
/// std::runtime_error naming the file(s): a missing, unreadable or corrupt file; a path given
/// twice; a render checkpoint; a partial holding fewer samples than its range (an interrupted
/// render); an adaptive render's partial (those split by region only); a partial of another
/// picture than the first (spectral layout, image size, region, scene hash, seed, filter,
/// integrator, adaptive rule); two partials of the same range (duplicate) or of
/// overlapping ranges; with options.spp, samples of [0, spp) in no partial (missing) or beyond
/// it. Nothing is returned on error, so callers write nothing. The result's info and metadata
/// are those merge_partial_files gives.
PartialFile merge_partial_paths(const std::vector<std::string>& paths,
                                const PartialMergeOptions& options = {});

/// Assembly of a region split: partials of disjoint regions of one picture, each holding the
/// same sample range, placed into one film of the whole image. Refuses, naming the file(s),
/// what merge_partial_paths refuses except a different region, and also: a different sample
/// range, overlapping regions, and pixels of the image in no region (the first one named).
/// Regions of an adaptive render (all of one rule; a uniform region among them, or another
/// rule, is another picture) also give each pixel's statistics, so the assembled film writes
/// the spp and error channels of the one-machine render.
PartialFile assemble_region_paths(const std::vector<std::string>& paths, int jobs = 1);

}  // namespace tessera
