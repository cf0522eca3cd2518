// Render checkpoints: the extra blob's lines (options, identity, window counts) written and
// read back, and the identity a resume must match.
#include "app/checkpoint_io.h"

#include <charconv>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "app/render_flags.h"

namespace tessera {

std::string checkpoint_extra(const RenderCommandOptions& o,
                             const std::map<std::string, std::string>& identity,
                             const std::vector<uint64_t>& counts) {
    std::string s = std::string(kCheckpointMagic) + "\n";
    for (const auto& [k, v] : option_map(o)) s += "opt." + k + "=" + v + "\n";
    for (const auto& [k, v] : identity) s += "id." + k + "=" + v + "\n";
    s += "windows=";
    for (size_t i = 0; i < counts.size(); ++i) s += (i ? "," : "") + std::to_string(counts[i]);
    return s + "\n";
}

Checkpoint read_checkpoint(const std::string& path) {
    Checkpoint c = [&] {
        try {
            return Checkpoint(read_partial(path));
        } catch (const std::exception& e) {
            throw FlagError(std::string("--resume: ") + e.what());
        }
    }();
    std::istringstream in(c.file.info.extra);
    std::string line;
    if (!std::getline(in, line) || line != kCheckpointMagic)
        throw FlagError("--resume: " + path + " is not a tessera checkpoint (a partial file?)");
    while (std::getline(in, line)) {
        const size_t eq = line.find('=');
        if (eq == std::string::npos) continue;
        const std::string k = line.substr(0, eq), v = line.substr(eq + 1);
        if (k.rfind("opt.", 0) == 0) c.options[k.substr(4)] = v;
        else if (k.rfind("id.", 0) == 0) c.identity[k.substr(3)] = v;
        else if (k == "adaptive") {  // written before partial files carried the statistics
            try {
                c.file.film.pixel_stats() = PixelStatsBuffer::from_hex(v);
            } catch (const std::invalid_argument& e) {
                throw FlagError("--resume: " + path + ": " + e.what() + " (checkpoint corrupted?)");
            }
            c.adaptive = true;
        }
        else if (k == "windows") {
            std::stringstream ss(v);
            std::string item;
            while (std::getline(ss, item, ',')) {
                uint64_t n = 0;
                const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), n);
                if (ec != std::errc() || end != item.data() + item.size())
                    throw FlagError("--resume: " + path + ": malformed window count \"" + item +
                                    "\" (checkpoint corrupted?)");
                c.windows.push_back(n);
            }
        }
    }
    if (!c.file.info.adaptive.empty()) c.adaptive = true;
    // The options are applied on resume; a value that does not parse is refused here, naming
    // it (std::stoi's own exception would say only "stoi").
    RenderCommandOptions scratch;
    for (const auto& [k, v] : c.options) {
        try {
            apply_option(scratch, k, v);
        } catch (const std::logic_error&) {
            throw FlagError("--resume: " + path + ": malformed option " + k + "=" + v +
                            " (checkpoint corrupted?)");
        }
    }
    return c;
}

std::map<std::string, std::string> picture_identity(const RenderJob& job, const Film& film,
                                                    const RenderCommandOptions& o) {
    const IntRect& r = job.region;
    std::map<std::string, std::string> id = {{"scene_hash", job.scene_hash},
            {"seed", std::to_string(job.seed)},
            {"filter", film.metadata().at("filter")},
            {"integrator", film.metadata().at("integrator")},
            {"spectrum", job.layout.preset},
            {"resolution", fmt::format("{}x{}", job.width, job.height)},
            {"region", fmt::format("{},{},{},{}", r.x0, r.y0, r.x1, r.y1)},
            {"tile-size", std::to_string(o.tile_size)},
            {"sample_begin", std::to_string(job.sample_begin)}};
    // Only adaptive renders carry the key, so uniform checkpoints keep their identity.
    if (job.adaptive) {
        const AdaptiveParams& a = job.adaptive_params;
        id["adaptive"] = fmt::format("threshold={:.17g},min_spp={},step={}", a.threshold,
                                     a.min_spp, a.step);
    }
    return id;
}

}  // namespace tessera
