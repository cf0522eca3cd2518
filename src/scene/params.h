// Parameter lists of pbrt-v4 directives ("type name" value|[values]) with typed, use-tracking
// lookups, plus the source locations and the error/warning formats every scene stage shares.
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "core/math.h"
#include "spectral/spectrum.h"

namespace tessera {

class RgbColorSpace;

/// A position in a scene file. line and column are 1-based; line 0 means "the file as a whole"
/// (e.g. a file that cannot be opened).
struct FileLoc {
    std::string file;
    int line = 0;
    int column = 0;
    /// "file:line:col", or just "file" when line is 0.
    std::string to_string() const;
};

/// Every scene-input problem (syntax, semantics, missing files, bad parameters). what() reads
/// "file:line:col: error: <message>"; the message names the directive and/or parameter.
class SceneError : public std::runtime_error {
  public:
    SceneError(FileLoc loc, const std::string& message);
    const FileLoc& loc() const { return loc_; }
    /// The message without the location prefix.
    const std::string& message() const { return message_; }

  private:
    FileLoc loc_;
    std::string message_;
};

/// Receives complete warning lines ("file:line:col: warning: <message>"). An empty sink means
/// "write to std::cerr". Called from the parsing/building thread only.
using WarningSink = std::function<void(const std::string& line)>;

/// Formats "file:line:col: warning: <message>".
std::string format_warning(const FileLoc& loc, const std::string& message);
/// Formats the warning and hands it to `sink` (std::cerr when the sink is empty).
void emit_warning(const WarningSink& sink, const FileLoc& loc, const std::string& message);
/// A sink that appends each line to `out` (which must outlive the sink).
WarningSink collect_warnings(std::vector<std::string>& out);

/// One parameter as written in the file. The parser validates values against the type when it
/// builds the Param (numbers for numeric types, integral numbers for "integer", strings for
/// "string"/"texture", true/false for "bool", counts that are multiples of the tuple size).
struct Param {
    /// Canonical type: "float", "integer", "bool", "string", "texture", "point2", "vector2",
    /// "point3", "vector3", "normal3", "rgb", "spectrum", "blackbody". The pbrt aliases
    /// "point", "vector", "normal", "color" are mapped to point3, vector3, normal3, rgb.
    std::string type;
    std::string declared_type;  ///< the type word as written (for messages)
    std::string name;
    std::vector<double> numbers;       ///< numeric types, and spectrum [λ v ...]
    std::vector<std::string> strings;  ///< string, texture, and spectrum "file-or-name"
    std::vector<bool> bools;           ///< bool
    FileLoc loc;                       ///< where the "type name" string starts
    bool from_attribute = false;       ///< copied from an `Attribute` directive's defaults
    /// Colour space of an rgb value: the ColorSpace in effect where the parameter was written
    /// (for Attribute defaults, at the Attribute directive, as pbrt-v4); nullptr = the dict's.
    const RgbColorSpace* color_space = nullptr;
    mutable bool used = false;         ///< set by every lookup that finds this parameter

    /// `"<declared_type> <name>"` — how the file spells the declaration.
    std::string declaration() const { return declared_type + " " + name; }
    /// Number of values of whatever kind the parameter holds.
    size_t size() const { return numbers.size() + strings.size() + bools.size(); }
};

/// How an `rgb` value becomes a spectrum (pbrt-v4's SpectrumType).
enum class SpectrumType {
    kAlbedo,      ///< reflectance-like, components must lie in [0, 1] (RGBAlbedoSpectrum)
    kUnbounded,   ///< e.g. eta, k: components ≥ 0 (RGBUnboundedSpectrum)
    kIlluminant,  ///< emission: rgb times the colour space illuminant (RGBIlluminantSpectrum)
};

/// The parameter list of one directive. Lookups are by name; a parameter that exists under the
/// name with a different type is a SceneError naming the parameter. Every successful lookup
/// marks the parameter used, so report_unused() can flag what the renderer ignored.
/// Not thread-safe (lookups write the `used` flags); scenes are parsed and built on one thread.
class ParamDict {
  public:
    ParamDict() = default;
    /// `context` names the owner in messages, e.g. `Shape "sphere"`.
    explicit ParamDict(std::vector<Param> params, std::string context = {});

    /// Appends a parameter (the parser checks for duplicates; a later duplicate shadows nothing:
    /// lookups return the first match).
    void add(Param p) { params_.push_back(std::move(p)); }
    /// Appends each parameter of `defaults` whose name is not already present, flagged
    /// from_attribute (pbrt's `Attribute "shape" ...` semantics).
    void append_defaults(const std::vector<Param>& defaults);
    void set_context(std::string context) { context_ = std::move(context); }
    /// The colour space in effect at the directive (pbrt-v4's ParameterDictionary colour space):
    /// rgb parameters without their own use it, and so do defaults such as a light's L (its
    /// illuminant). sRGB unless set.
    void set_color_space(const RgbColorSpace* cs) { color_space_ = cs; }
    const RgbColorSpace& color_space() const;
    const std::string& context() const { return context_; }
    const std::vector<Param>& params() const { return params_; }
    bool empty() const { return params_.empty(); }

    /// The parameter called `name` or nullptr; does NOT mark it used.
    const Param* find(std::string_view name) const;
    /// Type of the parameter called `name` ("" when absent); does not mark it used.
    std::string type_of(std::string_view name) const;
    bool has(std::string_view name) const { return find(name) != nullptr; }

    /// Single values: `def` when absent; SceneError when present with another type or with
    /// more than one value.
    float get_float(std::string_view name, float def) const;
    int get_int(std::string_view name, int def) const;
    bool get_bool(std::string_view name, bool def) const;
    std::string get_string(std::string_view name, const std::string& def) const;
    Vec3f get_point3(std::string_view name, const Vec3f& def) const;
    Vec3f get_vector3(std::string_view name, const Vec3f& def) const;
    Vec3f get_normal(std::string_view name, const Vec3f& def) const;
    Vec2f get_point2(std::string_view name, const Vec2f& def) const;
    Vec2f get_vector2(std::string_view name, const Vec2f& def) const;
    /// Linear RGB triple of an "rgb" parameter (no conversion to a spectrum).
    Vec3f get_rgb(std::string_view name, const Vec3f& def) const;
    /// Name of the texture a "texture" parameter refers to; "" when absent.
    std::string get_texture(std::string_view name) const;

    /// Arrays: empty when absent; SceneError when present with another type.
    std::vector<float> get_floats(std::string_view name) const;
    std::vector<int> get_ints(std::string_view name) const;
    std::vector<std::string> get_strings(std::string_view name) const;
    std::vector<Vec3f> get_point3s(std::string_view name) const;
    std::vector<Vec3f> get_vector3s(std::string_view name) const;
    std::vector<Vec3f> get_normals(std::string_view name) const;
    std::vector<Vec2f> get_point2s(std::string_view name) const;

    /// A spectrum from a "spectrum", "blackbody" or "rgb" parameter (pbrt-v4 semantics):
    ///  - spectrum [λ v ...]: PiecewiseLinearSpectrum, 0 outside its range (λ in nm, increasing);
    ///  - spectrum "name": named_spectrum(name) (extended to 360–830 nm);
    ///  - spectrum "file.spd": λ v pairs ('#' comments) read from a file relative to the
    ///    directory of the file that holds the parameter; PiecewiseLinear;
    ///  - blackbody [T]: BlackbodySpectrum(T), T in kelvin, peak-normalised;
    ///  - rgb [r g b]: by `type` rgb_albedo/unbounded/illuminant_spectrum in the parameter's
    ///    colour space (else color_space()); negative → error, albedo > 1 → error.
    /// Returns `def` when absent. Errors (SceneError) name the parameter; an unknown name lists
    /// the known ones. A "texture" parameter of that name is a type error: callers that accept
    /// textures test type_of(name) == "texture" first.
    SpectrumPtr get_spectrum(std::string_view name, SpectrumType type, SpectrumPtr def) const;

    /// Parameters no lookup has touched (pbrt's ReportUnused), in order of appearance.
    std::vector<const Param*> unused() const;
    /// One warning per unused parameter: `file:line:col: warning: <context>: parameter
    /// "<type> <name>" is not used`. Returns the number of warnings.
    int report_unused(const WarningSink& sink) const;

    /// Throws SceneError at p.loc: `<context>: parameter "<type> <name>": <message>`.
    [[noreturn]] void fail(const Param& p, const std::string& message) const;

  private:
    const Param* lookup(std::string_view name, std::string_view type) const;
    const Param* lookup_single(std::string_view name, std::string_view type, size_t n) const;

    std::vector<Param> params_;
    std::string context_;
    const RgbColorSpace* color_space_ = nullptr;
};

}  // namespace tessera
