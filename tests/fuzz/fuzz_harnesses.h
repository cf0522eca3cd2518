// The libFuzzer harness bodies, as plain functions: linked into the fuzz executables (one per
// harness, TESSERA_FUZZ builds) and into the unit tests, which replay tests/fuzz/regressions/.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace tessera::fuzz {

/// Each harness takes arbitrary bytes, feeds them to one reader and returns 0. An input the
/// reader refuses the documented way (SceneError, std::runtime_error, nullopt, ...) is fine;
/// anything else (another exception type, a broken invariant of the result) calls fail(),
/// which aborts, so libFuzzer and the unit tests both see it. Crashes, leaks and UB are
/// caught by the sanitizers of the fuzz build.

/// Scene text: tokenizer + parser + scene builder + finish_scene (8×8 camera, BVH commit).
/// The bytes are main.pbrt; a line "#file NAME" starts another file NAME ([A-Za-z0-9._-],
/// at most 40 characters), all written into a private temporary directory, so Include,
/// Import, PLY meshes, spectrum files and image textures resolve there.
int fuzz_scene(const uint8_t* data, size_t size);
/// PLY bytes through parse_ply, then the MeshData invariants (index ranges, array sizes).
int fuzz_ply(const uint8_t* data, size_t size);
/// Partial-file bytes through read_partial (via a temporary file). If the first byte is odd
/// the rest gets its FNV-1a checksum appended, so the fuzzer gets past the checksum test.
int fuzz_partial(const uint8_t* data, size_t size);
/// Control-message bodies through decode_control_message; a decoded message must survive
/// encode → decode unchanged.
int fuzz_control(const uint8_t* data, size_t size);
/// tev endpoint text and encoder inputs (image and channel names, rectangle, pixels); the
/// packets must parse back (length prefix, type, names, sizes) to what was encoded.
int fuzz_tev(const uint8_t* data, size_t size);
/// Image bytes (first byte picks the file extension) through read_rgb_image and an
/// ImageSpectrumTexture built from the result and evaluated. Images declaring more than 2^22
/// values (width × height × channels) are skipped: their cost is the resource checks' matter;
/// so are OpenEXR files (OpenEXR's own header reader has slow paths; see fuzz_image.cpp).
int fuzz_image(const uint8_t* data, size_t size);

/// Checkpoint files through read_checkpoint and apply_option of every option they carry (what
/// --resume does). First byte odd: the rest is the extra blob of a valid 2×2 checkpoint; even:
/// the rest is the file (bit 1 set: with its checksum appended).
int fuzz_checkpoint(const uint8_t* data, size_t size);

/// Prints "fuzz harness failure: <what>" (and current_input() when set) on stderr and aborts.
[[noreturn]] void fail(const std::string& what);
/// The name of the input being replayed (set by the unit tests; empty under libFuzzer).
std::string& current_input();

struct Harness {
    const char* name;
    int (*run)(const uint8_t*, size_t);
};
/// Every harness, by the name used for its corpus/regression directories and fuzz_<name>.
const std::vector<Harness>& harnesses();

}  // namespace tessera::fuzz
