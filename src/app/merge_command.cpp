// `tessera merge`: reads the partial files, merges their exact sums and writes an EXR (and PNG)
// or, for a .tspart output, a partial again.
#include "app/merge_command.h"

#include <iostream>
#include <memory>

#include "app/commands.h"
#include "film/exr_io.h"
#include "film/partial_file.h"
#include "film/png_io.h"

namespace tessera {

int run_merge_command(const MergeCommandOptions& o) {
    try {
        std::vector<PartialFile> parts;
        for (const auto& p : o.parts) parts.push_back(read_partial(p));
        PartialFile merged = merge_partial_files(parts);
        const std::string& out = o.output;
        if (out.size() > 7 && out.substr(out.size() - 7) == ".tspart")
            write_partial(out, merged.film, merged.info);
        else
            write_exr(out, merged.film);
        if (!o.png.empty()) write_png(o.png, merged.film);
        return 0;
    } catch (const std::exception& e) {
        std::cerr << "tessera merge: error: " << e.what() << "\n";
        return 2;
    }
}

Command add_merge_command(CLI::App& app) {
    auto opts = std::make_shared<MergeCommandOptions>();
    MergeCommandOptions& m = *opts;
    CLI::App* merge = app.add_subcommand("merge", "Exactly merge partial renders of disjoint sample ranges");
    merge->add_option("parts", m.parts, "Partial files (from render --sample-range)")->required();
    merge->add_option("-o,--output", m.output, "Output EXR, or a partial file if it ends in .tspart")
        ->required();
    merge->add_option("--png", m.png, "Also write a tonemapped sRGB PNG");
    return {merge, [opts] { return run_merge_command(*opts); }};
}

}  // namespace tessera
