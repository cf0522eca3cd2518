// `tessera merge`: the exact sum of partial renders of disjoint sample ranges of one picture.
#pragma once

#include <string>
#include <vector>

namespace tessera {

struct MergeCommandOptions {
    std::vector<std::string> parts;
    std::string output;
    std::string png;
};
/// Exit 0 (output written), or 2 (a partial unreadable or not of the same picture; nothing
/// written).
int run_merge_command(const MergeCommandOptions& options);

}  // namespace tessera
