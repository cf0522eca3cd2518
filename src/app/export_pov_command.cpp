// Placeholder for `tessera export-pov` while it is being written (see its issue); replaced by the
// real command.
#include "app/commands.h"

#include <iostream>

namespace tessera {

Command add_export_pov_command(CLI::App& app) {
    CLI::App* sub = app.add_subcommand("export-pov", "(not available yet)");
    sub->allow_extras();
    return {sub, [] {
                std::cerr << "tessera export-pov: not available yet\n";
                return 2;
            }};
}

}  // namespace tessera
