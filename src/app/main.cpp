// The `tessera` executable: subcommands and flags (CLI11). Flag errors name the flag and exit 2.
#include <CLI/CLI.hpp>

#include <iostream>

#include "app/render_command.h"

using namespace tessera;

int main(int argc, char** argv) {
    CLI::App app{"Tessera: a spectral research renderer with a bit-reproducible tiled sampler"};
    app.set_version_flag("--version", std::string("tessera ") + TESSERA_VERSION);
    app.require_subcommand(1);

    RenderCommandOptions r;
    CLI::App* render = app.add_subcommand("render", "Render a pbrt-v4 scene to a spectral EXR");
    render->add_option("scene", r.scene, "Scene file (pbrt-v4 format)")->required();
    render->add_option("-o,--output", r.output,
                       "Output EXR (default: the Film's filename); with --sample-range, the partial file");
    render->add_option("--png", r.png, "Also write a tonemapped sRGB PNG");
    render->add_option("--spp", r.spp, "Samples per pixel (0 = until stopped)");
    render->add_option("--seed", r.seed, "Seed of the counter-based random stream (overrides the file)");
    render->add_option("--threads", r.threads, "Render threads (default: hardware threads)")
        ->check(CLI::PositiveNumber);
    render->add_option("--resolution", r.resolution, "Image size WxH (overrides the Film)");
    render->add_option("--spectrum", r.spectrum,
                       "Film bands: s8v (380-700/40nm), s11e (340-780/40nm), s18v (380-740/20nm, "
                       "default), s46e (360-820/10nm)");
    render->add_option("--integrator", r.integrator, "path | direct | albedo | normal | depth");
    render->add_option("--maxdepth", r.max_depth, "Maximum path depth (overrides the Integrator)");
    render->add_option("--sampler", r.sampler, "tiled (default) | stochastic")
        ->check(CLI::IsMember({"tiled", "stochastic"}));
    render->add_option("--tile-size", r.tile_size, "Render window edge in pixels (default 32)")
        ->check(CLI::PositiveNumber);
    render->add_option("--tile-multiplier", r.tile_multiplier,
                       "Tiles = ceil(threads x multiplier) (default 1.5)")
        ->check(CLI::PositiveNumber);
    render->add_option("--filter", r.filter, "box | tent | gaussian | mitchell (default: the scene's)")
        ->check(CLI::IsMember({"box", "tent", "triangle", "gaussian", "mitchell"}));
    render->add_option("--filter-radius", r.filter_radius, "Filter radius in pixels")
        ->check(CLI::PositiveNumber);
    render->add_option("--crop", r.crop, "Render only pixels [x0,x1) x [y0,y1): x0,y0,x1,y1");
    render->add_option("--pixel", r.pixel, "Render only pixel x,y");
    render->add_option("--sample-range", r.sample_range,
                       "Render samples [A,B) of every pixel into a partial file (merge with `tessera merge`)");
    render->add_option("--debug-sample", r.debug_sample,
                       "Re-run sample s of pixel (x,y) and print its path: x,y,s");
    render->add_option("--stats-json", r.stats_json, "Write render statistics as JSON");
    render->add_option("--exposure", r.exposure, "PNG exposure in stops (default 0)");
    render->add_option("--tonemap", r.tonemap, "PNG tonemap operator: clamp | reinhard | filmic")
        ->check(CLI::IsMember({"clamp", "reinhard", "filmic"}));
    render->add_flag("--half", r.half, "Write half-float EXR channels");
    render->add_flag("--lenient", r.lenient, "Unsupported scene parameters are warnings, not errors");
    render->add_flag("-q,--quiet", r.quiet, "No progress or summary output");

    MergeCommandOptions m;
    CLI::App* merge = app.add_subcommand("merge", "Exactly merge partial renders of disjoint sample ranges");
    merge->add_option("parts", m.parts, "Partial files (from render --sample-range)")->required();
    merge->add_option("-o,--output", m.output, "Output EXR, or a partial file if it ends in .tspart")
        ->required();
    merge->add_option("--png", m.png, "Also write a tonemapped sRGB PNG");

    HashCommandOptions h;
    CLI::App* hash = app.add_subcommand("hash", "Print a hash of an image's pixel data (for tests and CI)");
    hash->add_option("image", h.image, "Image file (EXR, PNG, ...)")->required();
    hash->add_option("--window", h.window, "Only pixels [x0,x1) x [y0,y1): x0,y0,x1,y1");

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::cerr << "tessera: error: " << e.what() << "\n";
        std::cerr << "Run with --help for usage.\n";
        return 2;
    }
    if (render->parsed()) return run_render_command(r);
    if (merge->parsed()) return run_merge_command(m);
    if (hash->parsed()) return run_hash_command(h);
    return 2;
}
