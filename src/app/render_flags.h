// The render command's flags: their CLI11 definitions, the parse of list-valued flags, the
// options as key=value (what a checkpoint carries) and the check of the -o name.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/render_command.h"

namespace tessera {

/// Defines every `tessera render` flag (and the scene positional) on cmd, bound to r. Used by
/// the render command and by `tessera slurm`, which parses the render flags its tasks get.
void add_render_flags(CLI::App* cmd, RenderCommandOptions& r);

/// Long names (without "--") of the options of cmd given on its command line (for `given`).
std::vector<std::string> given_flags(const CLI::App* cmd);

/// Parses `count` integers separated by `sep` ("640x480", "0,0,8,8", "0:64"). Throws FlagError
/// naming the flag and the text otherwise.
std::vector<long long> parse_ints(const std::string& flag, const std::string& text, char sep,
                                  size_t count);

/// Options as key=value (keys are the long flag names), so a checkpoint can carry them and a
/// resume can let the flags given on its command line override them one by one.
std::map<std::string, std::string> option_map(const RenderCommandOptions& o);

/// Sets option k (a key of option_map) of o from its text v; unknown keys are ignored.
void apply_option(RenderCommandOptions& o, const std::string& k, const std::string& v);

/// path with its extension (from the last '.' of the file name) replaced by ext, or ext added.
std::string replace_extension(const std::string& path, const std::string& ext);

/// Lower-case extension of a path ("" when none).
std::string lower_extension(const std::string& path);

/// -o names what is written: an OpenEXR image, or a sample-range partial. Throws FlagError.
void check_output_flag(const RenderCommandOptions& o);

}  // namespace tessera
