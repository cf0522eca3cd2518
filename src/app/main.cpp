// The `tessera` executable: subcommands and flags (CLI11). Flag errors name the flag and exit 2.
#include <CLI/CLI.hpp>

#include <iostream>
#include <string>
#include <vector>

#include "app/commands.h"

using namespace tessera;

int main(int argc, char** argv) {
    CLI::App app{"Tessera: a spectral research renderer with a bit-reproducible tiled sampler"};
    app.set_version_flag("--version", std::string("tessera ") + TESSERA_VERSION);
    app.require_subcommand(1);
    // `tessera slurm submit SCENE ... -- SBATCH ARGS`: the tail after "--" is sbatch's.
    if (argc > 2 && std::string(argv[1]) == "slurm") {
        for (int i = 2; i < argc; ++i)
            if (std::string(argv[i]) == "--") {
                slurm_passthrough_args().assign(argv + i + 1, argv + argc);
                argc = i;
                break;
            }
    }

    const std::vector<Command> commands = {
        add_render_command(app),  add_merge_command(app),      add_hash_command(app),
        add_compare_command(app), add_export_pov_command(app), add_ctl_command(app),
        add_slurm_command(app),
    };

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
    for (const Command& c : commands)
        if (c.app->parsed()) return c.run();
    return 2;
}
