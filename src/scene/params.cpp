// Typed lookups of pbrt-v4 parameter lists, spectrum construction from parameters, and the
// shared error/warning formatting (see params.h).
#include "scene/params.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "spectral/rgb_spectrum.h"

namespace tessera {

std::string FileLoc::to_string() const {
    if (line <= 0) return file;
    return file + ":" + std::to_string(line) + ":" + std::to_string(column);
}

SceneError::SceneError(FileLoc loc, const std::string& message)
    : std::runtime_error(loc.to_string() + ": error: " + message),
      loc_(std::move(loc)),
      message_(message) {}

std::string format_warning(const FileLoc& loc, const std::string& message) {
    return loc.to_string() + ": warning: " + message;
}

void emit_warning(const WarningSink& sink, const FileLoc& loc, const std::string& message) {
    const std::string line = format_warning(loc, message);
    if (sink)
        sink(line);
    else
        std::cerr << line << '\n';
}

WarningSink collect_warnings(std::vector<std::string>& out) {
    return [&out](const std::string& line) { out.push_back(line); };
}

ParamDict::ParamDict(std::vector<Param> params, std::string context)
    : params_(std::move(params)), context_(std::move(context)) {}

const RgbColorSpace& ParamDict::color_space() const {
    return color_space_ ? *color_space_ : RgbColorSpace::srgb();
}

void ParamDict::append_defaults(const std::vector<Param>& defaults) {
    for (const Param& d : defaults) {
        if (find(d.name)) continue;
        Param p = d;
        p.from_attribute = true;
        p.used = false;
        params_.push_back(std::move(p));
    }
}

const Param* ParamDict::find(std::string_view name) const {
    for (const Param& p : params_)
        if (p.name == name) return &p;
    return nullptr;
}

std::string ParamDict::type_of(std::string_view name) const {
    const Param* p = find(name);
    return p ? p->type : std::string();
}

void ParamDict::fail(const Param& p, const std::string& message) const {
    std::string msg;
    if (!context_.empty()) msg = context_ + ": ";
    msg += "parameter \"" + p.declaration() + "\": " + message;
    throw SceneError(p.loc, msg);
}

const Param* ParamDict::lookup(std::string_view name, std::string_view type) const {
    const Param* p = find(name);
    if (!p) return nullptr;
    if (p->type != type) fail(*p, "expected type \"" + std::string(type) + "\"");
    p->used = true;
    return p;
}

const Param* ParamDict::lookup_single(std::string_view name, std::string_view type,
                                      size_t n) const {
    const Param* p = lookup(name, type);
    if (p && p->size() != n) {
        fail(*p, "expected " + std::to_string(n) + (n == 1 ? " value" : " values") + ", got " +
                     std::to_string(p->size()));
    }
    return p;
}

float ParamDict::get_float(std::string_view name, float def) const {
    const Param* p = lookup_single(name, "float", 1);
    return p ? float(p->numbers[0]) : def;
}

int ParamDict::get_int(std::string_view name, int def) const {
    const Param* p = lookup_single(name, "integer", 1);
    return p ? int(p->numbers[0]) : def;
}

bool ParamDict::get_bool(std::string_view name, bool def) const {
    const Param* p = lookup_single(name, "bool", 1);
    return p ? bool(p->bools[0]) : def;
}

std::string ParamDict::get_string(std::string_view name, const std::string& def) const {
    const Param* p = lookup_single(name, "string", 1);
    return p ? p->strings[0] : def;
}

std::string ParamDict::get_texture(std::string_view name) const {
    const Param* p = lookup_single(name, "texture", 1);
    return p ? p->strings[0] : std::string();
}

namespace {

Vec3f vec3_at(const Param& p, size_t i) {
    return {float(p.numbers[3 * i]), float(p.numbers[3 * i + 1]), float(p.numbers[3 * i + 2])};
}

}  // namespace

Vec3f ParamDict::get_point3(std::string_view name, const Vec3f& def) const {
    const Param* p = lookup_single(name, "point3", 3);
    return p ? vec3_at(*p, 0) : def;
}

Vec3f ParamDict::get_vector3(std::string_view name, const Vec3f& def) const {
    const Param* p = lookup_single(name, "vector3", 3);
    return p ? vec3_at(*p, 0) : def;
}

Vec3f ParamDict::get_normal(std::string_view name, const Vec3f& def) const {
    const Param* p = lookup_single(name, "normal3", 3);
    return p ? vec3_at(*p, 0) : def;
}

Vec3f ParamDict::get_rgb(std::string_view name, const Vec3f& def) const {
    const Param* p = lookup_single(name, "rgb", 3);
    return p ? vec3_at(*p, 0) : def;
}

Vec2f ParamDict::get_point2(std::string_view name, const Vec2f& def) const {
    const Param* p = lookup_single(name, "point2", 2);
    return p ? Vec2f{float(p->numbers[0]), float(p->numbers[1])} : def;
}

Vec2f ParamDict::get_vector2(std::string_view name, const Vec2f& def) const {
    const Param* p = lookup_single(name, "vector2", 2);
    return p ? Vec2f{float(p->numbers[0]), float(p->numbers[1])} : def;
}

std::vector<float> ParamDict::get_floats(std::string_view name) const {
    std::vector<float> r;
    if (const Param* p = lookup(name, "float"))
        for (double v : p->numbers) r.push_back(float(v));
    return r;
}

std::vector<int> ParamDict::get_ints(std::string_view name) const {
    std::vector<int> r;
    if (const Param* p = lookup(name, "integer"))
        for (double v : p->numbers) r.push_back(int(v));
    return r;
}

std::vector<std::string> ParamDict::get_strings(std::string_view name) const {
    const Param* p = lookup(name, "string");
    return p ? p->strings : std::vector<std::string>();
}

namespace {

std::vector<Vec3f> vec3s(const Param* p) {
    std::vector<Vec3f> r;
    if (!p) return r;
    r.reserve(p->numbers.size() / 3);
    for (size_t i = 0; i + 2 < p->numbers.size(); i += 3)
        r.push_back({float(p->numbers[i]), float(p->numbers[i + 1]), float(p->numbers[i + 2])});
    return r;
}

}  // namespace

std::vector<Vec3f> ParamDict::get_point3s(std::string_view name) const {
    return vec3s(lookup(name, "point3"));
}

std::vector<Vec3f> ParamDict::get_vector3s(std::string_view name) const {
    return vec3s(lookup(name, "vector3"));
}

std::vector<Vec3f> ParamDict::get_normals(std::string_view name) const {
    return vec3s(lookup(name, "normal3"));
}

std::vector<Vec2f> ParamDict::get_point2s(std::string_view name) const {
    std::vector<Vec2f> r;
    if (const Param* p = lookup(name, "point2"))
        for (size_t i = 0; i + 1 < p->numbers.size(); i += 2)
            r.push_back({float(p->numbers[i]), float(p->numbers[i + 1])});
    return r;
}

namespace {

/// Builds a PiecewiseLinearSpectrum from interleaved λ v values; `what` names the source.
SpectrumPtr piecewise_from_pairs(const ParamDict& dict, const Param& p,
                                 const std::vector<double>& lv, const std::string& what) {
    if (lv.size() < 2 || lv.size() % 2 != 0)
        dict.fail(p, what + ": expected (wavelength, value) pairs, got " +
                         std::to_string(lv.size()) + " numbers");
    std::vector<float> lambdas, values;
    for (size_t i = 0; i < lv.size(); i += 2) {
        if (i > 0 && !(lv[i] > lv[i - 2]))
            dict.fail(p, what + ": wavelengths must increase (" + std::to_string(lv[i - 2]) +
                             " then " + std::to_string(lv[i]) + ")");
        lambdas.push_back(float(lv[i]));
        values.push_back(float(lv[i + 1]));
    }
    return std::make_shared<PiecewiseLinearSpectrum>(std::move(lambdas), std::move(values));
}

/// Reads whitespace-separated numbers with '#' comments from an .spd file.
std::vector<double> read_spd(const ParamDict& dict, const Param& p, const std::string& path) {
    std::ifstream in(path);
    if (!in) dict.fail(p, "cannot open spectrum file \"" + path + "\"");
    std::vector<double> out;
    std::string line;
    int lineno = 0;
    while (std::getline(in, line)) {
        ++lineno;
        if (const size_t h = line.find('#'); h != std::string::npos) line.resize(h);
        std::istringstream ls(line);
        std::string word;
        while (ls >> word) {
            const char* b = word.data();
            const char* e = b + word.size();
            if (*b == '+') ++b;
            double v = 0;
            const auto r = std::from_chars(b, e, v);
            if (r.ec != std::errc() || r.ptr != e)
                dict.fail(p, "spectrum file \"" + path + "\" line " + std::to_string(lineno) +
                                 ": \"" + word + "\" is not a number");
            out.push_back(v);
        }
    }
    return out;
}

}  // namespace

SpectrumPtr ParamDict::get_spectrum(std::string_view name, SpectrumType type,
                                    SpectrumPtr def) const {
    const Param* p = find(name);
    if (!p) return def;
    if (p->type != "spectrum" && p->type != "rgb" && p->type != "blackbody")
        fail(*p, "expected a spectrum (\"spectrum\", \"rgb\" or \"blackbody\")");
    p->used = true;

    if (p->type == "blackbody") {
        if (p->numbers.size() != 1)
            fail(*p, "expected 1 value (temperature in K), got " + std::to_string(p->size()));
        if (!(p->numbers[0] > 0)) fail(*p, "temperature must be positive");
        return std::make_shared<BlackbodySpectrum>(float(p->numbers[0]));
    }

    if (p->type == "rgb") {
        if (p->numbers.size() != 3) fail(*p, "expected 3 values, got " + std::to_string(p->size()));
        const Vec3d rgb{p->numbers[0], p->numbers[1], p->numbers[2]};
        if (rgb.x < 0 || rgb.y < 0 || rgb.z < 0) fail(*p, "RGB components must not be negative");
        const RgbColorSpace& cs = p->color_space ? *p->color_space : color_space();
        switch (type) {
            case SpectrumType::kAlbedo:
                if (rgb.x > 1 || rgb.y > 1 || rgb.z > 1)
                    fail(*p, "RGB reflectance components must not exceed 1");
                return rgb_albedo_spectrum(rgb, cs);
            case SpectrumType::kUnbounded:
                return rgb_unbounded_spectrum(rgb, cs);
            case SpectrumType::kIlluminant:
                return rgb_illuminant_spectrum(rgb, cs);
        }
    }

    // "spectrum": inline pairs, a named spectrum or a file.
    if (!p->numbers.empty()) return piecewise_from_pairs(*this, *p, p->numbers, "spectrum");
    if (p->strings.size() != 1)
        fail(*p, "expected [wavelength value ...] or one file or spectrum name");
    const std::string& s = p->strings[0];
    if (SpectrumPtr named = named_spectrum(s)) return named;

    namespace fs = std::filesystem;
    fs::path path(s);
    if (path.is_relative()) path = fs::path(p->loc.file).parent_path() / path;
    std::error_code ec;
    const bool looks_like_file = fs::exists(path, ec) || s.find('/') != std::string::npos ||
                                 s.find('.') != std::string::npos;
    if (!looks_like_file) {
        std::string known;
        for (const std::string& n : named_spectrum_names())
            known += (known.empty() ? "" : ", ") + n;
        fail(*p, "unknown named spectrum \"" + s + "\" (known: " + known + ")");
    }
    const std::string file = path.string();
    return piecewise_from_pairs(*this, *p, read_spd(*this, *p, file),
                                "spectrum file \"" + file + "\"");
}

std::vector<const Param*> ParamDict::unused() const {
    std::vector<const Param*> r;
    for (const Param& p : params_)
        if (!p.used) r.push_back(&p);
    return r;
}

int ParamDict::report_unused(const WarningSink& sink) const {
    int n = 0;
    for (const Param* p : unused()) {
        std::string msg = context_.empty() ? std::string() : context_ + ": ";
        msg += "parameter \"" + p->declaration() + "\" is not used";
        if (p->from_attribute) msg += " (from an Attribute directive)";
        emit_warning(sink, p->loc, msg);
        ++n;
    }
    return n;
}

}  // namespace tessera
