// Shared by the partial-file tests (film_accum_test, app_partial_merge_test): the info of a
// sample-range partial of one test picture.
#pragma once

#include <cstdint>

#include "film/partial_file.h"

namespace tessera {

/// Samples [a, b) of the test picture (scene "abc123", seed 42, gaussian:1.5, path).
inline PartialInfo info_for(uint64_t a, uint64_t b) {
    PartialInfo i;
    i.scene_hash = "abc123";
    i.seed = 42;
    i.filter = "gaussian:1.5";
    i.integrator = "path";
    i.sample_begin = a;
    i.sample_end = b;
    i.spp = b - a;
    return i;
}

}  // namespace tessera
