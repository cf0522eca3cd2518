// The table of every harness, for the unit tests that replay the corpora (the fuzz executables
// each link only their own harness).
#include "fuzz_harnesses.h"

namespace tessera::fuzz {

const std::vector<Harness>& harnesses() {
    static const std::vector<Harness> all = {
        {"scene", fuzz_scene},     {"ply", fuzz_ply}, {"partial", fuzz_partial},
        {"control", fuzz_control}, {"tev", fuzz_tev}, {"image", fuzz_image},
        {"checkpoint", fuzz_checkpoint},
    };
    return all;
}

}  // namespace tessera::fuzz
