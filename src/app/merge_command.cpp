// `tessera merge`: reads the partial files (a few reader threads, one running sum), checks that
// they are one picture with every range or region once, and writes an EXR (and PNG) or, for a
// .tspart output, a partial again.
#include "app/merge_command.h"

#include <iostream>
#include <memory>

#include "app/commands.h"
#include "app/partial_merge.h"
#include "film/exr_io.h"
#include "film/partial_file.h"
#include "film/png_io.h"

namespace tessera {

void write_merged(const PartialFile& merged, const MergeCommandOptions& o) {
    const std::string& out = o.output;
    if (out.size() > 7 && out.substr(out.size() - 7) == ".tspart") {
        write_partial(out, merged.film, merged.info);
    } else {
        ExrOptions eo;
        eo.half = o.half;
        write_exr(out, merged.film, eo);
    }
    if (!o.png.empty()) {
        TonemapOptions tm;
        tm.exposure = o.exposure;
        tm.op = parse_tonemap_operator(o.tonemap);
        write_png(o.png, merged.film, tm);
    }
    // An assembled adaptive image: the summary its one-machine render prints.
    const PixelStatsBuffer& ps = merged.film.pixel_stats();
    if (!ps.empty()) {
        const AdaptiveSummary a = summarize(ps, merged.film.region(), merged.info.spp);
        std::cerr << summary_line(a.mean_spp, a.stopped_early, merged.info.spp) << "\n";
    }
}

int run_merge_command(const MergeCommandOptions& o) {
    try {
        if (o.regions && o.spp)
            throw std::runtime_error("--spp checks sample ranges; --regions partials all hold "
                                     "the same range");
        PartialMergeOptions mo;
        mo.jobs = o.jobs;
        mo.spp = o.spp;
        const PartialFile merged =
            o.regions ? assemble_region_paths(o.parts, o.jobs) : merge_partial_paths(o.parts, mo);
        write_merged(merged, o);
        return 0;
    } catch (const std::exception& e) {
        std::cerr << "tessera merge: error: " << e.what() << "\n";
        return 2;
    }
}

Command add_merge_command(CLI::App& app) {
    auto opts = std::make_shared<MergeCommandOptions>();
    MergeCommandOptions& m = *opts;
    CLI::App* merge = app.add_subcommand(
        "merge", "Exactly merge partial renders of disjoint sample ranges (or assemble regions)");
    merge->add_option("parts", m.parts,
                      "Partial files (from render --sample-range, or merges of them)")
        ->required();
    merge->add_option("-o,--output", m.output, "Output EXR, or a partial file if it ends in .tspart")
        ->required();
    merge->add_option("--png", m.png, "Also write a tonemapped sRGB PNG");
    merge->add_flag("--regions", m.regions,
                    "Assemble partials of disjoint regions (render --crop --sample-range 0:N) "
                    "into the whole image");
    merge->add_option("--jobs", m.jobs, "Partials read in parallel (default 1)")
        ->check(CLI::PositiveNumber);
    merge->add_option("--spp", m.spp,
                      "Require the sample ranges to cover [0, SPP) exactly (names what is missing)");
    merge->add_flag("--half", m.half, "Write half-float EXR channels");
    merge->add_option("--exposure", m.exposure, "PNG exposure in stops (default 0)");
    merge->add_option("--tonemap", m.tonemap, "PNG tonemap operator: clamp | reinhard | filmic")
        ->check(CLI::IsMember({"clamp", "reinhard", "filmic"}));
    return {merge, [opts] { return run_merge_command(*opts); }};
}

}  // namespace tessera
