// `tessera hash`: FNV-1a of an image's channel names and the float bits of every pixel of a
// window (tests and CI compare renders by it).
#include "app/hash_command.h"

#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "app/commands.h"
#include "app/content_hash.h"
#include "app/render_flags.h"
#include "app/render_job.h"
#include "film/exr_io.h"

namespace tessera {

int run_hash_command(const HashCommandOptions& o) {
    try {
        const ImageData img = read_image(o.image);
        IntRect w{img.x0, img.y0, img.x0 + img.width, img.y0 + img.height};
        if (!o.window.empty()) {
            const auto v = parse_ints("--window", o.window, ',', 4);
            const IntRect want{int(v[0]), int(v[1]), int(v[2]), int(v[3])};
            if (want.empty() || !(w.intersect(want) == want))
                throw FlagError("--window: " + o.window + " is not inside the data window of " +
                                o.image);
            w = want;
        }
        uint64_t h = 1469598103934665603ULL;
        for (const auto& c : img.channels) h = fnv1a(c + '\0', h);
        for (int y = w.y0; y < w.y1; ++y)
            for (int x = w.x0; x < w.x1; ++x)
                for (size_t c = 0; c < img.channels.size(); ++c) {
                    const float f = img.value(x, y, int(c));
                    h = fnv1a(std::string(reinterpret_cast<const char*>(&f), sizeof f), h);
                }
        std::cout << fmt::format("{:016x}", h) << "\n";
        return 0;
    } catch (const std::exception& e) {
        std::cerr << "tessera hash: error: " << e.what() << "\n";
        return 2;
    }
}

Command add_hash_command(CLI::App& app) {
    auto opts = std::make_shared<HashCommandOptions>();
    HashCommandOptions& h = *opts;
    CLI::App* hash = app.add_subcommand("hash", "Print a hash of an image's pixel data (for tests and CI)");
    hash->add_option("image", h.image, "Image file (EXR, PNG, ...)")->required();
    hash->add_option("--window", h.window, "Only pixels [x0,x1) x [y0,y1): x0,y0,x1,y1");
    return {hash, [opts] { return run_hash_command(*opts); }};
}

}  // namespace tessera
