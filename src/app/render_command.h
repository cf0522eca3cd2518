// `tessera render`: the options a user gives on the command line, and the pipeline that loads
// the scene, runs the image sampler and writes the outputs.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>
#include <string>

namespace tessera {

struct RenderCommandOptions {
    std::string scene;
    std::string output;  ///< -o; default: the Film's filename (or the partial for --sample-range)
    std::string png;     ///< --png
    std::optional<uint64_t> spp, seed;
    std::optional<int> threads;
    std::string resolution;  ///< "WxH"
    std::string spectrum;    ///< preset name
    std::string integrator;
    std::optional<int> max_depth;
    std::string sampler = "tiled";
    int tile_size = 32;
    double tile_multiplier = 1.5;
    std::string filter;
    std::optional<float> filter_radius;
    std::string crop, pixel, sample_range, debug_sample;
    std::string stats_json;
    float exposure = 0;
    std::string tonemap = "clamp";
    bool half = false;
    bool lenient = false;
    bool quiet = false;
};

/// Exit codes: 0 done, 2 bad input (scene, flags, files), 130/143 interrupted (image written).
int run_render_command(const RenderCommandOptions& options);

struct MergeCommandOptions {
    std::vector<std::string> parts;
    std::string output;
    std::string png;
};
int run_merge_command(const MergeCommandOptions& options);

struct HashCommandOptions {
    std::string image;
    std::string window;  ///< "x0,y0,x1,y1" in image coordinates; default: the data window
};
/// Prints a 64-bit FNV-1a of the channel names and the float bits of every pixel in the window:
/// two images (or a crop and the same window of a full render) have equal hashes exactly when
/// their pixel data are equal. Exit 0, or 2 for an unreadable image / bad window.
int run_hash_command(const HashCommandOptions& options);

}  // namespace tessera
