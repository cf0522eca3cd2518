// Helpers for the golden and statistical suites: render a scene in-process with given options
// and sampler settings, read film channels.
#pragma once

#include <string>
#include <vector>

#include "app/render_job.h"
#include "film/film.h"
#include "render/image_sampler.h"

namespace tessera::testing {

/// Path of a file in the source tree.
std::string source_path(const std::string& relative);

struct RenderRun {
    std::unique_ptr<RenderJob> job;
    std::unique_ptr<Film> film;
    SamplerStats stats;
};

/// Renders with the CLI's option resolution (make_render_job) and the given sampler settings
/// (options.sampler / tile_size / tile_multiplier / threads are honoured).
RenderRun render(const RenderCommandOptions& options);

/// Runs a shell command (stderr merged into stdout); returns its exit status (-1 if it did not
/// exit normally) and, if asked, its output.
int run_command(const std::string& cmd, std::string* output = nullptr);

/// Mean over the film region of value channel c (Σw·v/Σw per pixel, then averaged).
double channel_mean(const Film& film, int c);

}  // namespace tessera::testing
