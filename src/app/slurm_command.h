// `tessera slurm`: a render as one Slurm job array (each task a disjoint sample range or image
// region into a partial) plus a merge job (afterok) that writes the one-machine render's image.
// The job directory (job.conf, the sbatch scripts, parts/, checkpoints/, logs/) lives on the
// filesystem every node shares.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace tessera {

/// One task's share of the render: samples [sample_begin, sample_end) of the region rect.
struct SlurmUnit {
    uint64_t sample_begin = 0, sample_end = 0;
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

/// Splits a render into `tasks` units in proportion to weights (empty: equal). ranges: samples
/// [0, spp) of the region, each unit at least one sample; regions (split_regions): horizontal
/// bands of the region's rows, each at least one row, all samples. Throws std::invalid_argument
/// for tasks < 1, more tasks than samples (rows), a weight count other than tasks, or a weight
/// that is not > 0.
std::vector<SlurmUnit> split_render(uint64_t spp, int x0, int y0, int x1, int y1, int tasks,
                                    bool split_regions, const std::vector<double>& weights);

/// File name of a unit's partial, by its range or region: "samples-A-B.tspart" or
/// "region-x0-y0-x1-y1.tspart" (a rerun writes the same name; the write is atomic).
std::string slurm_unit_name(const SlurmUnit& unit, bool split_regions);

/// The units of merge group g of `groups` over `tasks` units: indices [first, last).
std::pair<int, int> slurm_group_units(int tasks, int groups, int g);

}  // namespace tessera
