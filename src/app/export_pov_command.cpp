// `tessera export-pov SCENE -o scene.pov`: writes the scene as POV-Ray 3.7 SDL (see
// scene/pov_export.h for what is matched exactly and what is approximated).
#include <fstream>
#include <iostream>
#include <memory>

#include "app/commands.h"
#include "scene/parser.h"
#include "scene/pov_export.h"

namespace tessera {

namespace {

struct ExportPovOptions {
    std::string scene, output;
    int width = 0, height = 0;
    bool quiet = false;
};

int run_export_pov(const ExportPovOptions& o) {
    try {
        const SceneDesc desc = parse_scene_file(o.scene);
        std::vector<std::string> warnings;
        PovExportOptions po;
        po.width = o.width;
        po.height = o.height;
        po.warnings = &warnings;
        const std::string sdl = export_pov(desc, po);
        std::ofstream out(o.output);
        out << sdl;
        out.close();
        if (!out) {
            std::cerr << "tessera export-pov: error: cannot write " << o.output << "\n";
            return 2;
        }
        if (!o.quiet)
            for (const auto& w : warnings)
                std::cerr << "tessera export-pov: warning: " << w << "\n";
        return 0;
    } catch (const SceneError& e) {
        std::cerr << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "tessera export-pov: error: " << e.what() << "\n";
        return 2;
    }
}

}  // namespace

Command add_export_pov_command(CLI::App& app) {
    auto opts = std::make_shared<ExportPovOptions>();
    ExportPovOptions& o = *opts;
    CLI::App* sub = app.add_subcommand("export-pov", "Write a pbrt-v4 scene as POV-Ray 3.7 SDL");
    sub->add_option("scene", o.scene, "Scene file (pbrt-v4 format)")->required();
    sub->add_option("-o,--output", o.output, "Output .pov file")->required();
    sub->add_option("--width", o.width, "Image width for the aspect ratio (default: the Film's)");
    sub->add_option("--height", o.height, "Image height (default: the Film's)");
    sub->add_flag("--quiet", o.quiet, "Do not print approximation warnings");
    return {sub, [opts] { return run_export_pov(*opts); }};
}

}  // namespace tessera
