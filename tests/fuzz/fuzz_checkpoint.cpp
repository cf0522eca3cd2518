// Fuzz harness: checkpoint files through read_checkpoint and the options a resume applies
// (apply_option). First byte even: the rest is the file, with its FNV-1a checksum appended when
// bit 1 is set; odd: the rest is the extra blob of an otherwise valid 2×2 checkpoint.
#include <stdexcept>
#include <string>
#include <typeinfo>

#include "app/checkpoint_io.h"
#include "app/render_flags.h"
#include "film/partial_file.h"
#include "fuzz_harnesses.h"
#include "fuzz_util.h"

namespace tessera::fuzz {

int fuzz_checkpoint(const uint8_t* data, size_t size) {
    if (size == 0) return 0;
    std::string rest(reinterpret_cast<const char*>(data + 1), size - 1);
    std::string path;
    if (data[0] & 1) {
        path = (temp_dir() / "checkpoint.tspart").string();
        Film film(FilmLayout::from_preset("s8v"), 2, 2, IntRect{0, 0, 2, 2});
        PartialInfo info;
        info.scene_hash = "fuzz";
        info.filter = "gaussian:1.5";
        info.integrator = "path";
        info.sample_end = info.spp = 1;
        info.extra = rest;
        write_partial(path, film, info);
    } else {
        if (data[0] & 2) {
            uint64_t h = 14695981039346656037ull;  // FNV-1a, as the writer's checksum
            for (unsigned char c : rest) {
                h ^= c;
                h *= 1099511628211ull;
            }
            for (int i = 0; i < 8; ++i) rest.push_back(char(uint8_t(h >> (8 * i))));
        }
        path = write_temp_file("checkpoint.tspart", rest.data(), rest.size());
    }
    try {
        const Checkpoint c = read_checkpoint(path);
        RenderCommandOptions o;
        for (const auto& [k, v] : c.options) apply_option(o, k, v);
    } catch (const FlagError&) {
        // the documented refusal: "--resume: ..."
    } catch (const std::exception& e) {
        fail(std::string("checkpoint: ") + typeid(e).name() + ": " + e.what());
    }
    return 0;
}

}  // namespace tessera::fuzz
