// `tessera slurm submit|status` and the two steps the jobs run (`task`, `finish`): the split
// into units, the job directory and its sbatch scripts, sbatch/squeue/scontrol calls, SIGTERM →
// checkpoint → requeue, and the checked merge or assembly that writes the final image.
#include "app/slurm_command.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "app/commands.h"
#include "app/merge_command.h"
#include "app/partial_merge.h"
#include "app/render_flags.h"
#include "app/render_job.h"
#include "scene/scene_desc.h"

namespace tessera {

namespace fs = std::filesystem;

std::vector<SlurmUnit> split_render(uint64_t spp, int x0, int y0, int x1, int y1, int tasks,
                                    bool split_regions, const std::vector<double>& weights) {
    if (tasks < 1) throw std::invalid_argument("--tasks: must be >= 1");
    const uint64_t n = split_regions ? uint64_t(std::max(0, y1 - y0)) : spp;
    if (uint64_t(tasks) > n)
        throw std::invalid_argument(fmt::format(
            "--tasks: {} tasks but only {} {} to split", tasks, n,
            split_regions ? "rows in the image" : "samples per pixel (--spp)"));
    std::vector<double> w = weights;
    if (w.empty()) w.assign(size_t(tasks), 1.0);
    if (w.size() != size_t(tasks))
        throw std::invalid_argument(
            fmt::format("--weights: {} weights for {} tasks", w.size(), tasks));
    double total = 0;
    for (double x : w) {
        if (!(x > 0) || !std::isfinite(x))
            throw std::invalid_argument("--weights: every weight must be > 0");
        total += x;
    }
    // Boundaries at the rounded cumulative weights, nudged so every unit keeps at least one.
    std::vector<uint64_t> cut(size_t(tasks) + 1, 0);
    double acc = 0;
    for (int k = 1; k < tasks; ++k) {
        acc += w[size_t(k - 1)];
        uint64_t c = uint64_t(std::llround(acc / total * double(n)));
        c = std::max(c, cut[size_t(k - 1)] + 1);
        c = std::min(c, n - uint64_t(tasks - k));
        cut[size_t(k)] = c;
    }
    cut[size_t(tasks)] = n;
    std::vector<SlurmUnit> units;
    for (int k = 0; k < tasks; ++k) {
        SlurmUnit u{0, spp, x0, y0, x1, y1};
        if (split_regions) {
            u.y0 = y0 + int(cut[size_t(k)]);
            u.y1 = y0 + int(cut[size_t(k) + 1]);
        } else {
            u.sample_begin = cut[size_t(k)];
            u.sample_end = cut[size_t(k) + 1];
        }
        units.push_back(u);
    }
    return units;
}

std::string slurm_unit_name(const SlurmUnit& u, bool split_regions) {
    return split_regions ? fmt::format("region-{}-{}-{}-{}.tspart", u.x0, u.y0, u.x1, u.y1)
                         : fmt::format("samples-{}-{}.tspart", u.sample_begin, u.sample_end);
}

std::pair<int, int> slurm_group_units(int tasks, int groups, int g) {
    const auto at = [&](int k) { return int(int64_t(tasks) * k / groups); };
    return {at(g), at(g + 1)};
}

namespace {

constexpr const char* kManifestMagic = "tessera-slurm 1";

struct SlurmError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// The job directory's job.conf: what submit decided, read back by every task and the merge.
struct Manifest {
    std::string dir, scene, output, png, tessera, scene_hash;
    bool regions = false, half = false;
    float exposure = 0;
    std::string tonemap = "clamp";
    uint64_t spp = 0;
    int width = 0, height = 0, groups = 1, merge_jobs = 1;
    double checkpoint_every = 300;
    std::vector<std::string> render_args;  ///< the render flags, one argument each
    std::vector<SlurmUnit> units;

    std::string part(size_t i) const { return dir + "/parts/" + slurm_unit_name(units[i], regions); }
    std::string checkpoint(size_t i) const {
        return dir + "/checkpoints/" + slurm_unit_name(units[i], regions) + ".checkpoint";
    }
    std::string group_part(int g) const { return dir + fmt::format("/parts/group-{}.tspart", g); }
    uint64_t unit_samples(size_t i) const {
        const SlurmUnit& u = units[i];
        return (u.sample_end - u.sample_begin) * uint64_t(u.x1 - u.x0) * uint64_t(u.y1 - u.y0);
    }
};

void write_manifest(const Manifest& m) {
    std::ostringstream s;
    s << kManifestMagic << "\n";
    s << "scene=" << m.scene << "\noutput=" << m.output << "\npng=" << m.png
      << "\ntessera=" << m.tessera << "\nscene_hash=" << m.scene_hash
      << "\nsplit=" << (m.regions ? "regions" : "ranges") << "\nspp=" << m.spp
      << "\nwidth=" << m.width << "\nheight=" << m.height << "\ngroups=" << m.groups
      << "\nmerge_jobs=" << m.merge_jobs << "\nhalf=" << (m.half ? 1 : 0)
      << "\nexposure=" << fmt::format("{:.9g}", m.exposure) << "\ntonemap=" << m.tonemap
      << "\ncheckpoint_every=" << fmt::format("{:.17g}", m.checkpoint_every) << "\n";
    for (const std::string& a : m.render_args) s << "arg=" << a << "\n";
    for (const SlurmUnit& u : m.units)
        s << fmt::format("unit={}:{} {},{},{},{}\n", u.sample_begin, u.sample_end, u.x0, u.y0,
                         u.x1, u.y1);
    const std::string path = m.dir + "/job.conf", tmp = path + ".tmp";
    {
        std::ofstream out(tmp);
        out << s.str();
        if (!out) throw SlurmError("cannot write " + tmp);
    }
    fs::rename(tmp, path);
}

Manifest read_manifest(const std::string& dir_arg) {
    Manifest m;
    m.dir = fs::absolute(dir_arg).lexically_normal().string();
    while (m.dir.size() > 1 && m.dir.back() == '/') m.dir.pop_back();
    const std::string path = m.dir + "/job.conf";
    std::ifstream in(path);
    std::string line;
    if (!in || !std::getline(in, line) || line != kManifestMagic)
        throw SlurmError(path + " is missing or not a tessera slurm job file");
    int n = 1;
    while (std::getline(in, line)) {
        ++n;
        const size_t eq = line.find('=');
        if (eq == std::string::npos) throw SlurmError(fmt::format("{}:{}: no '='", path, n));
        const std::string k = line.substr(0, eq), v = line.substr(eq + 1);
        try {
            if (k == "scene") m.scene = v;
            else if (k == "output") m.output = v;
            else if (k == "png") m.png = v;
            else if (k == "tessera") m.tessera = v;
            else if (k == "scene_hash") m.scene_hash = v;
            else if (k == "split") m.regions = v == "regions";
            else if (k == "spp") m.spp = std::stoull(v);
            else if (k == "width") m.width = std::stoi(v);
            else if (k == "height") m.height = std::stoi(v);
            else if (k == "groups") m.groups = std::stoi(v);
            else if (k == "merge_jobs") m.merge_jobs = std::stoi(v);
            else if (k == "half") m.half = v == "1";
            else if (k == "exposure") m.exposure = std::stof(v);
            else if (k == "tonemap") m.tonemap = v;
            else if (k == "checkpoint_every") m.checkpoint_every = std::stod(v);
            else if (k == "arg") m.render_args.push_back(v);
            else if (k == "unit") {
                SlurmUnit u;
                if (std::sscanf(v.c_str(), "%lu:%lu %d,%d,%d,%d", &u.sample_begin, &u.sample_end,
                                &u.x0, &u.y0, &u.x1, &u.y1) != 6)
                    throw std::invalid_argument(v);
                m.units.push_back(u);
            }
        } catch (const std::exception&) {
            throw SlurmError(fmt::format("{}:{}: bad value for {}: \"{}\"", path, n, k, v));
        }
    }
    if (m.units.empty() || m.groups < 1)
        throw SlurmError(path + ": no units (an interrupted submit?)");
    return m;
}

/// Runs argv (no shell) and returns its exit status and standard output.
std::pair<int, std::string> run_capture(const std::vector<std::string>& argv) {
    int out[2];
    if (pipe(out) != 0) throw SlurmError("pipe failed");
    const pid_t pid = fork();
    if (pid < 0) throw SlurmError("fork failed");
    if (pid == 0) {
        dup2(out[1], STDOUT_FILENO);
        dup2(out[1], STDERR_FILENO);  // sbatch's and sacct's complaints are part of the answer
        close(out[0]);
        close(out[1]);
        std::vector<char*> args;
        for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
        args.push_back(nullptr);
        execvp(args[0], args.data());
        std::cerr << "tessera slurm: cannot run " << argv[0] << ": " << std::strerror(errno)
                  << "\n";
        _exit(127);
    }
    close(out[1]);
    std::string text;
    char buf[4096];
    ssize_t k;
    while ((k = read(out[0], buf, sizeof buf)) > 0) text.append(buf, size_t(k));
    close(out[0]);
    int status = 0;
    waitpid(pid, &status, 0);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : 128, text};
}

std::string shell_quote(const std::string& s) {
    if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                          "0123456789_-./=:,+@%") == std::string::npos)
        return s;
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

// ---------------------------------------------------------------------------------------------
// submit

struct SubmitOptions {
    int tasks = 0;
    std::string split = "ranges";
    std::string weights, dir, partition, time, account, qos, mem, job_name, tessera;
    std::optional<int> cpus_per_task;
    int merge_groups = 0;  ///< 0: automatic
    int merge_jobs = 4;
    int signal_lead = 120;
    bool dry_run = false;
    std::vector<std::string> render_args;  ///< everything else: the scene and render flags
};

/// The render flags given to submit, parsed exactly as `tessera render` parses them.
RenderCommandOptions parse_render_args(const std::vector<std::string>& args) {
    CLI::App app{"tessera render (as run by each Slurm task)"};
    RenderCommandOptions r;
    add_render_flags(&app, r);
    std::vector<std::string> rev(args.rbegin(), args.rend());
    try {
        app.parse(rev);
    } catch (const CLI::ParseError& e) {
        throw FlagError(std::string("render flags: ") + e.what());
    }
    r.given = given_flags(&app);
    return r;
}

std::string sbatch_header(const SubmitOptions& s, const std::string& name) {
    std::string h = "#!/bin/bash\n";
    h += "#SBATCH --job-name=" + name + "\n";
    if (!s.partition.empty()) h += "#SBATCH --partition=" + s.partition + "\n";
    if (!s.account.empty()) h += "#SBATCH --account=" + s.account + "\n";
    if (!s.qos.empty()) h += "#SBATCH --qos=" + s.qos + "\n";
    if (!s.time.empty()) h += "#SBATCH --time=" + s.time + "\n";
    if (!s.mem.empty()) h += "#SBATCH --mem=" + s.mem + "\n";
    return h;
}

int submit(const SubmitOptions& s, const std::vector<std::string>& sbatch_extra) {
    RenderCommandOptions ro = parse_render_args(s.render_args);
    const bool regions = s.split == "regions";
    if (s.split != "ranges" && !regions)
        throw FlagError("--split: ranges (default) or regions, got \"" + s.split + "\"");
    if (ro.scene.empty()) throw FlagError("a scene file is required");
    if (!ro.spp || *ro.spp == 0)
        throw FlagError("--spp: a cluster render needs a sample count > 0");
    for (const auto& [flag, set] :
         std::vector<std::pair<std::string, bool>>{{"--sample-range", !ro.sample_range.empty()},
                                                   {"--crop", !ro.crop.empty()},
                                                   {"--pixel", !ro.pixel.empty()},
                                                   {"--resume", !ro.resume.empty()},
                                                   {"--checkpoint", !ro.checkpoint.empty()},
                                                   {"--debug-sample", !ro.debug_sample.empty()},
                                                   {"--stats-json", !ro.stats_json.empty()},
                                                   {"--tev", bool(ro.tev)}})
        if (set)
            throw FlagError(flag + ": not for tessera slurm submit (each task chooses its own)");
    if (ro.sampler == "stochastic")
        throw FlagError("--sampler stochastic: Slurm tasks need the tiled sampler (checkpoints)");
    if (s.merge_jobs < 1) throw FlagError("--merge-jobs: must be >= 1");
    if (!(s.signal_lead >= 0)) throw FlagError("--signal-lead: must be >= 0 seconds");
    std::vector<double> weights;
    if (!s.weights.empty()) {
        std::stringstream ss(s.weights);
        std::string item;
        while (std::getline(ss, item, ',')) {
            try {
                size_t pos = 0;
                weights.push_back(std::stod(item, &pos));
                if (pos != item.size()) throw std::invalid_argument(item);
            } catch (const std::exception&) {
                throw FlagError("--weights: \"" + s.weights + "\" is not a list of numbers");
            }
        }
    }

    // Every node reads the same paths: make them absolute now.
    ro.scene = fs::absolute(ro.scene).lexically_normal().string();
    if (!fs::exists(ro.scene)) throw FlagError("scene file " + ro.scene + " does not exist");
    // Load the scene once here, so bad flags or a broken scene fail now, not in K tasks.
    std::unique_ptr<RenderJob> job = make_render_job(ro);
    if (job->adaptive && !regions)
        throw FlagError(std::string(ro.adaptive ? "--adaptive" : "the Sampler's \"bool adaptive\"") +
                        " needs --split regions: an adaptive render cannot be split by sample "
                        "range (a pixel's later samples depend on the decisions taken on its "
                        "earlier ones), but its regions assemble exactly");
    std::string output = ro.output, png = ro.png;
    if (output.empty()) {
        const std::string& f = job->built.settings.filename;
        const std::string e = lower_extension(f);
        output = e == ".exr" ? f : replace_extension(f, ".exr");
        if (e == ".png" && png.empty()) png = f;
    }
    if (lower_extension(output) != ".exr")
        throw FlagError("-o/--output: " + output + ": the merged image is an OpenEXR (.exr)");
    output = fs::absolute(output).lexically_normal().string();
    if (!png.empty()) png = fs::absolute(png).lexically_normal().string();

    Manifest m;
    m.dir = fs::absolute(s.dir.empty() ? replace_extension(output, ".slurm") : s.dir)
                .lexically_normal()
                .string();
    while (m.dir.size() > 1 && m.dir.back() == '/') m.dir.pop_back();
    if (fs::exists(m.dir + "/job.conf"))
        throw FlagError("--dir: " + m.dir + " holds an earlier submission (job.conf); remove it "
                        "or name another --dir");
    m.scene = ro.scene;
    m.output = output;
    m.png = png;
    m.tessera = s.tessera.empty() ? fs::read_symlink("/proc/self/exe").string()
                                  : fs::absolute(s.tessera).string();
    m.scene_hash = job->scene_hash;
    m.regions = regions;
    m.spp = *ro.spp;
    m.width = job->width;
    m.height = job->height;
    m.half = ro.half;
    m.exposure = ro.exposure;
    m.tonemap = ro.tonemap;
    m.checkpoint_every = ro.checkpoint_every;
    m.merge_jobs = s.merge_jobs;
    const IntRect& r = job->region;
    try {
        m.units = split_render(m.spp, r.x0, r.y0, r.x1, r.y1, s.tasks, regions, weights);
    } catch (const std::invalid_argument& e) {
        throw FlagError(e.what());
    }
    const int tasks = int(m.units.size());
    // A flat merge up to 64 partials; beyond, about sqrt(tasks) group merges run in parallel.
    m.groups = s.merge_groups > 0 ? std::min(s.merge_groups, tasks)
                                  : (tasks <= 64 ? 1 : int(std::ceil(std::sqrt(double(tasks)))));
    // The task's render flags: those given, minus the ones each task sets itself.
    for (size_t i = 0; i < s.render_args.size(); ++i) {
        const std::string& a = s.render_args[i];
        if (a.find('\n') != std::string::npos) throw FlagError("render flags: newline in \"" + a + "\"");
        const bool is_scene = !a.empty() && a[0] != '-' &&
                               fs::absolute(a).lexically_normal().string() == ro.scene;
        m.render_args.push_back(is_scene ? ro.scene : a);
    }
    // Output flags are the merge's business: tasks write partials.
    std::vector<std::string> task_args;
    for (size_t i = 0; i < m.render_args.size(); ++i) {
        const std::string& a = m.render_args[i];
        const bool with_value = a == "-o" || a == "--output" || a == "--png";
        if (with_value) {
            ++i;
            continue;
        }
        if (a.rfind("--output=", 0) == 0 || a.rfind("--png=", 0) == 0 || a == "--half") continue;
        task_args.push_back(a);
    }
    m.render_args = task_args;

    for (const char* sub : {"parts", "checkpoints", "logs"}) fs::create_directories(m.dir + "/" + sub);
    write_manifest(m);

    const std::string name = s.job_name.empty()
                                 ? "tessera-" + fs::path(output).stem().string()
                                 : s.job_name;
    const std::string exe = shell_quote(m.tessera), dirq = shell_quote(m.dir);
    std::string render_sh = sbatch_header(s, name);
    render_sh += fmt::format("#SBATCH --array=0-{}\n", tasks - 1);
    if (s.cpus_per_task) render_sh += fmt::format("#SBATCH --cpus-per-task={}\n", *s.cpus_per_task);
    render_sh += "#SBATCH --output=" + m.dir + "/logs/task-%a.log\n";
    render_sh += "#SBATCH --open-mode=append\n#SBATCH --requeue\n";
    render_sh += fmt::format("#SBATCH --signal=TERM@{}\n", s.signal_lead);
    render_sh += "#SBATCH --comment=" + m.dir + "\n";
    render_sh +=
        "# One task of the job array: unit $SLURM_ARRAY_TASK_ID of job.conf into parts/. Run as\n"
        "# a job step (srun), so scancel --signal=TERM and the time limit's --signal reach it; on\n"
        "# SIGTERM it checkpoints and requeues itself (scontrol requeue).\n";
    render_sh += "exec srun --ntasks=1 --cpus-per-task=\"${SLURM_CPUS_PER_TASK:-$SLURM_CPUS_ON_NODE}\" " +
                 exe + " slurm task " + dirq + " \"$SLURM_ARRAY_TASK_ID\"\n";
    std::string group_sh;
    if (m.groups > 1) {
        group_sh = sbatch_header(s, name + "-group");
        group_sh += fmt::format("#SBATCH --array=0-{}\n", m.groups - 1);
        group_sh += "#SBATCH --output=" + m.dir + "/logs/group-%a.log\n";
        group_sh += "#SBATCH --comment=" + m.dir + "\n";
        group_sh += "exec " + exe + " slurm finish " + dirq + " --group \"$SLURM_ARRAY_TASK_ID\"\n";
    }
    std::string merge_sh = sbatch_header(s, name + "-merge");
    merge_sh += "#SBATCH --output=" + m.dir + "/logs/merge.log\n";
    merge_sh += "#SBATCH --comment=" + m.dir + "\n";
    merge_sh += "exec " + exe + " slurm finish " + dirq + "\n";
    auto write_script = [&](const std::string& file, const std::string& text) {
        std::ofstream out(m.dir + "/" + file);
        out << text;
        if (!out) throw SlurmError("cannot write " + m.dir + "/" + file);
    };
    write_script("render.sbatch", render_sh);
    if (m.groups > 1) write_script("group.sbatch", group_sh);
    write_script("merge.sbatch", merge_sh);

    auto sbatch = [&](const std::vector<std::string>& args, const std::string& script) {
        std::vector<std::string> argv = {"sbatch", "--parsable"};
        argv.insert(argv.end(), args.begin(), args.end());
        argv.insert(argv.end(), sbatch_extra.begin(), sbatch_extra.end());
        argv.push_back(m.dir + "/" + script);
        if (s.dry_run) {
            std::string line;
            for (const auto& a : argv) line += (line.empty() ? "" : " ") + shell_quote(a);
            std::cout << line << "\n";
            return std::string("DRYRUN");
        }
        const auto [rc, out] = run_capture(argv);
        const std::string id = out.substr(0, out.find_first_of(";\n"));
        if (rc != 0 || id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
            throw SlurmError(fmt::format("sbatch {} failed (exit {}){}", script, rc,
                                         out.empty() ? "" : ": " + out));
        return id;
    };
    const std::string array_id = sbatch({}, "render.sbatch");
    std::string after = array_id, group_id;
    if (m.groups > 1) {
        group_id = sbatch({"--dependency=afterok:" + array_id}, "group.sbatch");
        after = group_id;
    }
    const std::string merge_id = sbatch({"--dependency=afterok:" + after}, "merge.sbatch");
    if (s.dry_run) return 0;
    {
        std::ofstream ids(m.dir + "/jobs");
        ids << "array=" << array_id << "\n";
        if (!group_id.empty()) ids << "group=" << group_id << "\n";
        ids << "merge=" << merge_id << "\n";
    }
    std::cout << fmt::format("job array {} ({} tasks, {} split){}, merge job {} (afterok)\n",
                             array_id, tasks, regions ? "region" : "sample-range",
                             group_id.empty() ? "" : fmt::format(", {} group merges in job {}",
                                                                  m.groups, group_id),
                             merge_id);
    std::cout << "output: " << output << (png.empty() ? "" : " and " + png) << "\n";
    std::cout << "job directory: " << m.dir << "\n";
    std::cout << "status: tessera slurm status " << m.dir << "\n";
    return 0;
}

// ---------------------------------------------------------------------------------------------
// task

int task(const std::string& dir, int index) {
    const Manifest m = read_manifest(dir);
    if (index < 0 || size_t(index) >= m.units.size())
        throw SlurmError(fmt::format("task {}: the job has tasks 0..{}", index, m.units.size() - 1));
    const SlurmUnit& u = m.units[size_t(index)];
    const std::string part = m.part(size_t(index)), ckpt = m.checkpoint(size_t(index));
    if (fs::exists(part)) {
        // Partials appear only complete (temp file + rename): a rerun has nothing to do.
        std::cerr << "tessera slurm task " << index << ": " << part << " exists; nothing to do\n";
        return 0;
    }
    RenderCommandOptions o = parse_render_args(m.render_args);
    // A region is every sample of its pixels: the .tspart output makes it the partial 0:spp
    // without a --sample-range, which adaptive renders refuse.
    if (m.regions) o.crop = fmt::format("{},{},{},{}", u.x0, u.y0, u.x1, u.y1);
    else o.sample_range = fmt::format("{}:{}", u.sample_begin, u.sample_end);
    o.output = part;
    o.checkpoint = ckpt;
    o.checkpoint_every = m.checkpoint_every;
    if (!o.threads) {
        for (const char* var : {"SLURM_CPUS_PER_TASK", "SLURM_CPUS_ON_NODE"}) {
            const char* v = std::getenv(var);
            if (v && std::atoi(v) > 0) {
                o.threads = std::atoi(v);
                break;
            }
        }
    }
    for (const char* k : {"sample-range", "crop", "output", "checkpoint", "checkpoint-every",
                          "threads"})
        o.given.push_back(k);
    if (fs::exists(ckpt)) {
        std::cerr << "tessera slurm task " << index << ": resuming " << ckpt << "\n";
        o.resume = ckpt;
    }
    const int rc = run_render_command(o);
    if (rc == 0 && fs::exists(part)) {
        std::error_code ec;
        fs::remove(ckpt, ec);
        return 0;
    }
    if (rc == 143) {  // SIGTERM: checkpoint written; run again from it
        // The array task's own id: SLURM_JOB_ID of one task may be the array's id, and
        // requeueing that would requeue every task of the array.
        const char* array_job = std::getenv("SLURM_ARRAY_JOB_ID");
        const char* array_task = std::getenv("SLURM_ARRAY_TASK_ID");
        const char* job_id = std::getenv("SLURM_JOB_ID");
        const std::string job = array_job && array_task
                                    ? std::string(array_job) + "_" + array_task
                                    : std::string(job_id ? job_id : "");
        if (job.empty()) {
            std::cerr << "tessera slurm task: stopped outside Slurm; rerun to continue\n";
            return rc;
        }
        std::cerr << "tessera slurm task " << index << ": checkpointed " << ckpt
                  << "; requeueing job " << job << "\n";
        const auto [qrc, out] = run_capture({"scontrol", "requeue", job});
        if (qrc != 0)
            std::cerr << "tessera slurm task " << index << ": scontrol requeue " << job
                      << " failed (exit " << qrc << "); resubmit this task with: sbatch --array="
                      << index << " " << m.dir << "/render.sbatch\n";
    }
    return rc;
}

// ---------------------------------------------------------------------------------------------
// finish: the group merges and the final merge / assembly

int finish(const std::string& dir, std::optional<int> group) {
    const Manifest m = read_manifest(dir);
    const int tasks = int(m.units.size());
    if (group && (*group < 0 || *group >= m.groups))
        throw SlurmError(fmt::format("--group {}: the job has groups 0..{}", *group, m.groups - 1));
    std::vector<std::string> inputs;
    auto add_units = [&](int first, int last) {
        for (int i = first; i < last; ++i) {
            const SlurmUnit& u = m.units[size_t(i)];
            if (!fs::exists(m.part(size_t(i))))
                throw SlurmError(fmt::format(
                    "missing partial of task {} ({}): {} (rerun it with: sbatch --array={} {}/"
                    "render.sbatch)",
                    i,
                    m.regions ? fmt::format("region [{},{})x[{},{})", u.x0, u.x1, u.y0, u.y1)
                              : fmt::format("samples {}:{}", u.sample_begin, u.sample_end),
                    m.part(size_t(i)), i, m.dir));
            inputs.push_back(m.part(size_t(i)));
        }
    };
    if (group) {
        const auto [first, last] = slurm_group_units(tasks, m.groups, *group);
        add_units(first, last);
    } else if (m.groups > 1) {
        add_units(0, tasks);  // name a missing task's partial, not just its group's
        inputs.clear();
        for (int g = 0; g < m.groups; ++g) {
            if (!fs::exists(m.group_part(g)))
                throw SlurmError(fmt::format("missing group merge {}: {}", g, m.group_part(g)));
            inputs.push_back(m.group_part(g));
        }
    } else {
        add_units(0, tasks);
    }
    // Anything else in parts/ is not this job's: a stray file would mean a duplicate or an
    // overlapping range, so refuse rather than guess.
    std::vector<std::string> known;
    for (int i = 0; i < tasks; ++i) known.push_back(m.part(size_t(i)));
    for (int g = 0; g < m.groups; ++g) known.push_back(m.group_part(g));
    for (const auto& e : fs::directory_iterator(m.dir + "/parts")) {
        const std::string p = e.path().string();
        if (e.path().extension() != ".tspart") continue;
        if (std::find(known.begin(), known.end(), p) == known.end())
            throw SlurmError("unexpected partial " + p + ": not one of this job's " +
                             std::to_string(tasks) + " " + (m.regions ? "regions" : "ranges") +
                             " (a duplicate or overlapping one?); remove it and rerun the merge");
    }
    PartialMergeOptions po;
    po.jobs = m.merge_jobs;
    const bool final_ranges = !group && !m.regions;
    if (final_ranges) po.spp = m.spp;
    const PartialFile merged =
        m.regions ? assemble_region_paths(inputs, m.merge_jobs) : merge_partial_paths(inputs, po);
    if (merged.info.scene_hash != m.scene_hash)
        throw SlurmError("the partials' scene hash " + merged.info.scene_hash + " is not the " +
                         m.scene_hash + " of the submitted scene (the scene file changed?)");
    if (m.regions && !group &&
        (merged.info.sample_begin != 0 || merged.info.sample_end != m.spp ||
         !(merged.film.region() == IntRect{m.units.front().x0, m.units.front().y0,
                                           m.units.back().x1, m.units.back().y1})))
        throw SlurmError("the assembled regions are not the submitted image and samples");
    MergeCommandOptions mo;
    if (group) {
        mo.output = m.group_part(*group);
    } else {
        mo.output = m.output;
        mo.png = m.png;
        mo.half = m.half;
        mo.exposure = m.exposure;
        mo.tonemap = m.tonemap;
    }
    write_merged(merged, mo);
    std::cerr << "tessera slurm: merged " << inputs.size() << " partials into " << mo.output
              << (mo.png.empty() ? "" : " and " + mo.png) << "\n";
    return 0;
}

// ---------------------------------------------------------------------------------------------
// status

std::map<std::string, std::string> read_ids(const std::string& dir) {
    std::map<std::string, std::string> ids;
    std::ifstream in(dir + "/jobs");
    std::string line;
    while (std::getline(in, line)) {
        const size_t eq = line.find('=');
        if (eq != std::string::npos) ids[line.substr(0, eq)] = line.substr(eq + 1);
    }
    return ids;
}

/// Slurm's state of each job (array tasks as "<array>_<i>"), from sacct, or from squeue where
/// accounting is off (squeue keeps finished jobs for MinJobAge, 300 s by default).
std::map<std::string, std::string> job_states(const std::vector<std::string>& ids) {
    std::string list;
    for (const auto& id : ids) list += (list.empty() ? "" : ",") + id;
    std::map<std::string, std::string> st;
    auto [rc, out] = run_capture({"sacct", "-n", "-P", "-X", "-j", list, "-o", "JobID,State"});
    if (rc != 0) {
        std::tie(rc, out) =
            run_capture({"squeue", "-h", "-r", "--states=all", "-j", list, "-o", "%i|%T"});
        if (rc != 0) return st;
    }
    std::istringstream in(out);
    std::string line;
    while (std::getline(in, line)) {
        const size_t bar = line.find('|');
        if (bar == std::string::npos) continue;
        std::string state = line.substr(bar + 1);
        state = state.substr(0, state.find(' '));  // "CANCELLED by 0"
        st[line.substr(0, bar)] = state;
    }
    return st;
}

/// The last "progress:" line of a task log: fraction done and samples/s (non-TTY progress).
std::optional<std::pair<double, double>> last_progress(const std::string& log) {
    std::ifstream in(log);
    std::string line, last;
    while (std::getline(in, line))
        if (line.rfind("progress: ", 0) == 0) last = line;
    double pct = 0, rate = 0;
    unsigned long long samples = 0;
    if (last.empty() ||
        std::sscanf(last.c_str(), "progress: %lf%% (%llu samples, %lf samples/s", &pct, &samples,
                    &rate) != 3)
        return std::nullopt;
    return std::make_pair(pct / 100, rate);
}

int status(const std::string& what) {
    std::string dir = what;
    if (!fs::exists(dir + "/job.conf")) {
        // A job id: its comment is the job directory.
        const auto [rc, out] = run_capture({"squeue", "-h", "--states=all", "-j", what, "-o", "%k"});
        std::string c = out.substr(0, out.find('\n'));
        if (rc != 0 || c.empty() || !fs::exists(c + "/job.conf"))
            throw SlurmError(what + " is neither a job directory nor a job Slurm still knows "
                             "(give the job directory)");
        dir = c;
    }
    const Manifest m = read_manifest(dir);
    const auto ids = read_ids(m.dir);
    std::vector<std::string> query;
    for (const char* k : {"array", "group", "merge"})
        if (ids.count(k)) query.push_back(ids.at(k));
    const auto states = query.empty() ? std::map<std::string, std::string>{} : job_states(query);
    const std::string array = ids.count("array") ? ids.at("array") : "";
    int done = 0, running = 0, pending = 0, failed = 0, unknown = 0;
    uint64_t total = 0;
    double samples_done = 0, rate = 0;
    for (size_t i = 0; i < m.units.size(); ++i) {
        const uint64_t n = m.unit_samples(i);
        total += n;
        if (fs::exists(m.part(i))) {
            ++done;
            samples_done += double(n);
            continue;
        }
        std::string st;
        const auto it = states.find(array + "_" + std::to_string(i));
        if (it != states.end()) st = it->second;
        else if (states.count(array)) st = states.at(array);  // squeue folds pending tasks
        if (st == "RUNNING" || st == "COMPLETING") {
            ++running;
            if (const auto p = last_progress(m.dir + fmt::format("/logs/task-{}.log", i))) {
                samples_done += p->first * double(n);
                rate += p->second;
            }
        } else if (st == "PENDING" || st == "REQUEUED" || st == "REQUEUE_HOLD" ||
                   st == "CONFIGURING" || st == "RESIZING" || st == "SUSPENDED") {
            ++pending;
        } else if (st.empty()) {
            ++unknown;
        } else {
            ++failed;  // FAILED, TIMEOUT, CANCELLED, NODE_FAIL, OUT_OF_MEMORY, or done w/o partial
        }
    }
    std::cout << fmt::format("job directory: {}\n", m.dir);
    std::cout << fmt::format("tasks: {} done, {} running, {} pending, {} failed{} (of {})\n", done,
                             running, pending, failed,
                             unknown ? fmt::format(", {} unknown to Slurm", unknown) : "",
                             m.units.size());
    std::cout << fmt::format("samples: {:.0f} / {} ({:.1f}%)\n", samples_done, total,
                             total ? 100 * samples_done / double(total) : 0.0);
    if (rate > 0)
        std::cout << fmt::format("rate: {:.4g} samples/s (running tasks)  ETA {:.0f} s\n", rate,
                                 (double(total) - samples_done) / rate);
    else
        std::cout << "rate: - (no running task reports progress yet)\n";
    if (ids.count("merge")) {
        const auto it = states.find(ids.at("merge"));
        std::cout << "merge job " << ids.at("merge") << ": "
                  << (it == states.end() ? std::string("unknown") : it->second) << "\n";
    }
    std::cout << "output: " << m.output << (fs::exists(m.output) ? " (written)" : " (not yet)")
              << "\n";
    return 0;
}

int guarded(const char* what, const std::function<int()>& f) {
    try {
        return f();
    } catch (const SceneError& e) {
        std::cerr << e.what() << "\n";
    } catch (const std::exception& e) {
        std::cerr << "tessera slurm " << what << ": error: " << e.what() << "\n";
    }
    return 2;
}

}  // namespace

std::vector<std::string>& slurm_passthrough_args() {
    static std::vector<std::string> args;
    return args;
}

Command add_slurm_command(CLI::App& app) {
    CLI::App* slurm = app.add_subcommand(
        "slurm", "Render on a Slurm cluster: a job array of partials and an exact merge job");
    slurm->require_subcommand(1);

    auto so = std::make_shared<SubmitOptions>();
    CLI::App* sub = slurm->add_subcommand(
        "submit", "Submit SCENE [render flags] as a job array + merge job (-- SBATCH ARGS after)");
    sub->allow_extras();
    sub->add_option("--tasks", so->tasks, "Array tasks (partials)")->required();
    sub->add_option("--split", so->split, "ranges (sample ranges, default) | regions (row bands)")
        ->check(CLI::IsMember({"ranges", "regions"}));
    sub->add_option("--weights", so->weights,
                    "Relative share of each task, w0,w1,... (default: equal)");
    sub->add_option("--dir", so->dir, "Job directory on the shared filesystem (default: OUTPUT "
                                      "with .slurm for .exr)");
    sub->add_option("--partition", so->partition, "sbatch --partition");
    sub->add_option("--time", so->time, "sbatch --time of each task (e.g. 02:00:00)");
    sub->add_option("--account", so->account, "sbatch --account");
    sub->add_option("--qos", so->qos, "sbatch --qos");
    sub->add_option("--mem", so->mem, "sbatch --mem of each task (e.g. 16G)");
    sub->add_option("--cpus-per-task", so->cpus_per_task, "sbatch --cpus-per-task (render threads)")
        ->check(CLI::PositiveNumber);
    sub->add_option("--job-name", so->job_name, "sbatch --job-name (default tessera-<output stem>)");
    sub->add_option("--merge-groups", so->merge_groups,
                    "Group merges before the final one (default: 1 up to 64 tasks, else "
                    "ceil(sqrt(tasks)))");
    sub->add_option("--merge-jobs", so->merge_jobs, "Partials each merge reads in parallel (4)")
        ->check(CLI::PositiveNumber);
    sub->add_option("--signal-lead", so->signal_lead,
                    "Seconds before the time limit that SIGTERM asks a task to checkpoint (120)");
    sub->add_option("--tessera", so->tessera,
                    "The tessera executable the nodes run (default: this one)");
    sub->add_flag("--dry-run", so->dry_run, "Write the job directory, print the sbatch calls");

    auto task_dir = std::make_shared<std::string>();
    auto task_index = std::make_shared<int>(-1);
    CLI::App* tk = slurm->add_subcommand("task", "(run by the job array) render one unit");
    tk->add_option("dir", *task_dir, "Job directory")->required();
    tk->add_option("index", *task_index, "Unit index ($SLURM_ARRAY_TASK_ID)")->required();

    auto fin_dir = std::make_shared<std::string>();
    auto fin_group = std::make_shared<std::optional<int>>();
    CLI::App* fin = slurm->add_subcommand("finish", "(run by the merge job) check and merge");
    fin->add_option("dir", *fin_dir, "Job directory")->required();
    fin->add_option("--group", *fin_group, "Only merge group G into parts/group-G.tspart");

    auto st_what = std::make_shared<std::string>();
    CLI::App* st = slurm->add_subcommand("status", "Tasks, samples, rate and ETA of a submission");
    st->add_option("job", *st_what, "Job directory, or a job id Slurm still knows")->required();

    return {slurm, [=] {
                if (sub->parsed())
                    return guarded("submit", [&] {
                        so->render_args = sub->remaining();
                        return submit(*so, slurm_passthrough_args());
                    });
                if (tk->parsed())
                    return guarded("task", [&] { return task(*task_dir, *task_index); });
                if (fin->parsed())
                    return guarded("finish", [&] { return finish(*fin_dir, *fin_group); });
                return guarded("status", [&] { return status(*st_what); });
            }};
}

}  // namespace tessera
