// Placeholder for `tessera compare` while it is being written (see its issue); replaced by the
// real command.
#include "app/commands.h"

#include <iostream>

namespace tessera {

Command add_compare_command(CLI::App& app) {
    CLI::App* sub = app.add_subcommand("compare", "(not available yet)");
    sub->allow_extras();
    return {sub, [] {
                std::cerr << "tessera compare: not available yet\n";
                return 2;
            }};
}

}  // namespace tessera
