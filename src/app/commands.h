// Subcommand registration: each command file adds its CLI11 subcommand and returns how to run
// it, so commands live in their own files and main.cpp only dispatches.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace tessera {

struct Command {
    CLI::App* app = nullptr;     ///< the subcommand (parsed() tells whether it was chosen)
    std::function<int()> run;    ///< runs it; returns the process exit code
};

Command add_render_command(CLI::App& app);      // app/render_flags.cpp
Command add_merge_command(CLI::App& app);       // app/merge_command.cpp
Command add_hash_command(CLI::App& app);        // app/hash_command.cpp
Command add_compare_command(CLI::App& app);     // app/compare_command.cpp
Command add_export_pov_command(CLI::App& app);  // app/export_pov_command.cpp
Command add_ctl_command(CLI::App& app);         // app/ctl_command.cpp
Command add_slurm_command(CLI::App& app);       // app/slurm_command.cpp

/// `tessera slurm submit ... -- ARGS`: the arguments after "--", passed to sbatch untouched
/// (main() takes them off the command line before CLI11 parses it).
std::vector<std::string>& slurm_passthrough_args();

}  // namespace tessera
