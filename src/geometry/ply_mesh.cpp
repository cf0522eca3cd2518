// The PLY reader: the header becomes elements of typed properties, then the data (ASCII tokens,
// or binary values in either byte order) is walked entry by entry from one in-memory copy of
// the file, keeping what a mesh needs and skipping everything else by its size.
#include "geometry/ply_mesh.h"

#include <bit>
#include <cerrno>
#include <cfloat>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <stdexcept>
#include <type_traits>

namespace tessera {

namespace {

enum class PlyType : uint8_t {
    kInt8,
    kUInt8,
    kInt16,
    kUInt16,
    kInt32,
    kUInt32,
    kFloat32,
    kFloat64
};

bool type_named(std::string_view s, PlyType& t) {
    struct Entry {
        std::string_view name;
        PlyType type;
    };
    static constexpr Entry kNames[] = {
        {"char", PlyType::kInt8},      {"int8", PlyType::kInt8},
        {"uchar", PlyType::kUInt8},    {"uint8", PlyType::kUInt8},
        {"short", PlyType::kInt16},    {"int16", PlyType::kInt16},
        {"ushort", PlyType::kUInt16},  {"uint16", PlyType::kUInt16},
        {"int", PlyType::kInt32},      {"int32", PlyType::kInt32},
        {"uint", PlyType::kUInt32},    {"uint32", PlyType::kUInt32},
        {"float", PlyType::kFloat32},  {"float32", PlyType::kFloat32},
        {"double", PlyType::kFloat64}, {"float64", PlyType::kFloat64}};
    for (const Entry& e : kNames)
        if (e.name == s) {
            t = e.type;
            return true;
        }
    return false;
}

const char* name_of(PlyType t) {
    static constexpr const char* kNames[] = {"char", "uchar", "short", "ushort",
                                             "int",  "uint",  "float", "double"};
    return kNames[int(t)];
}

constexpr size_t size_of(PlyType t) {
    constexpr size_t kSizes[] = {1, 1, 2, 2, 4, 4, 4, 8};
    return kSizes[int(t)];
}

constexpr bool is_integer(PlyType t) { return t < PlyType::kFloat32; }

constexpr int64_t min_of(PlyType t) {
    constexpr int64_t kMin[] = {-128, 0, -32768, 0, -2147483648LL, 0};
    return kMin[int(t)];
}

constexpr int64_t max_of(PlyType t) {
    constexpr int64_t kMax[] = {127, 255, 32767, 65535, 2147483647LL, 4294967295LL};
    return kMax[int(t)];
}

/// What a property is read for; kSkip for everything the mesh does not use.
enum class Role : uint8_t { kSkip, kX, kY, kZ, kNx, kNy, kNz, kU, kV, kVertexList, kFaceIndex };

struct Property {
    std::string name;
    PlyType type = PlyType::kFloat32;  ///< the scalar's type, or a list's item type
    bool is_list = false;
    PlyType count_type = PlyType::kUInt8;
    Role role = Role::kSkip;
};

struct Element {
    std::string name;
    uint64_t count = 0;
    int line = 0;  ///< header line of its "element" keyword
    std::vector<Property> props;
};

enum class Format { kAscii, kBinaryLittle, kBinaryBig };

struct Header {
    Format format = Format::kAscii;
    std::vector<Element> elements;
    size_t data_begin = 0;  ///< right after the end_header line's newline
    int lines = 0;          ///< header lines, "ply" and "end_header" included
};

std::string in_quotes(std::string_view s) { return "\"" + std::string(s) + "\""; }

[[noreturn]] void fail(const std::string& file, const std::string& why) {
    throw std::runtime_error(in_quotes(file) + ": " + why);
}

bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

void split_words(std::string_view line, std::vector<std::string_view>& words) {
    words.clear();
    size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && is_space(line[i])) ++i;
        const size_t b = i;
        while (i < line.size() && !is_space(line[i])) ++i;
        if (i > b) words.push_back(line.substr(b, i - b));
    }
}

Header parse_header(std::string_view bytes, const std::string& file) {
    if (bytes.empty()) fail(file, "empty file (not a PLY file)");
    Header h;
    size_t pos = 0;
    int line_no = 0;
    bool have_format = false, ended = false;
    std::vector<std::string_view> w;
    const auto bad = [&](const std::string& why) {
        fail(file, "header line " + std::to_string(line_no) + ": " + why);
    };
    while (pos < bytes.size() && !ended) {
        const size_t nl = bytes.find('\n', pos);
        std::string_view line =
            bytes.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
        pos = nl == std::string_view::npos ? bytes.size() : nl + 1;
        ++line_no;
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        if (line_no == 1) {
            if (line != "ply") fail(file, "not a PLY file (the first line is not \"ply\")");
            continue;
        }
        split_words(line, w);
        if (w.empty()) continue;
        const std::string_view key = w[0];
        if (key == "comment" || key == "obj_info") continue;
        if (key == "format") {
            if (have_format) bad("a second format line");
            if (w.size() != 3)
                bad("expected \"format ascii|binary_little_endian|binary_big_endian 1.0\"");
            if (w[1] == "ascii")
                h.format = Format::kAscii;
            else if (w[1] == "binary_little_endian")
                h.format = Format::kBinaryLittle;
            else if (w[1] == "binary_big_endian")
                h.format = Format::kBinaryBig;
            else
                bad("unknown format " + in_quotes(w[1]) +
                    " (ascii, binary_little_endian or binary_big_endian)");
            if (w[2] != "1.0") bad("unsupported format version " + in_quotes(w[2]) + " (only 1.0)");
            have_format = true;
        } else if (key == "element") {
            if (!have_format) bad("element before the format line");
            if (w.size() != 3) bad("expected \"element <name> <count>\"");
            Element e;
            e.name = std::string(w[1]);
            e.line = line_no;
            const auto [end, ec] = std::from_chars(w[2].data(), w[2].data() + w[2].size(), e.count);
            if (ec != std::errc() || end != w[2].data() + w[2].size())
                bad("element count " + in_quotes(w[2]) + " is not a non-negative integer");
            if (e.name == "vertex" || e.name == "face")
                for (const Element& o : h.elements)
                    if (o.name == e.name)
                        bad("a second element " + in_quotes(e.name) + " (the first is on line " +
                            std::to_string(o.line) + ")");
            h.elements.push_back(std::move(e));
        } else if (key == "property") {
            if (h.elements.empty()) bad("property before any element");
            Property p;
            if (w.size() >= 2 && w[1] == "list") {
                if (w.size() != 5)
                    bad("expected \"property list <count type> <item type> <name>\"");
                if (!type_named(w[2], p.count_type)) bad("unknown type " + in_quotes(w[2]));
                if (!is_integer(p.count_type))
                    bad("list count type " + in_quotes(w[2]) + " is not an integer type");
                if (!type_named(w[3], p.type)) bad("unknown type " + in_quotes(w[3]));
                p.is_list = true;
                p.name = std::string(w[4]);
            } else {
                if (w.size() != 3) bad("expected \"property <type> <name>\"");
                if (!type_named(w[1], p.type)) bad("unknown type " + in_quotes(w[1]));
                p.name = std::string(w[2]);
            }
            h.elements.back().props.push_back(std::move(p));
        } else if (key == "end_header") {
            if (w.size() != 1) bad("unexpected words after end_header");
            if (!have_format) bad("end_header before any format line");
            ended = true;
        } else {
            bad("unknown keyword " + in_quotes(key));
        }
    }
    if (!ended) fail(file, "the header has no end_header line (truncated, or not a PLY file)");
    h.data_begin = pos;
    h.lines = line_no;
    return h;
}

Property* find(Element& e, std::string_view name) {
    for (Property& p : e.props)
        if (p.name == name) return &p;
    return nullptr;
}

/// Gives the vertex and face properties their roles; fails where the mesh cannot be read.
void assign_roles(Header& h, const std::string& file, Element*& vertex, Element*& face) {
    vertex = face = nullptr;
    for (Element& e : h.elements) {
        if (e.name == "vertex") vertex = &e;
        if (e.name == "face") face = &e;
    }
    if (!vertex) fail(file, "no element \"vertex\"");
    if (!face) fail(file, "no element \"face\" (the mesh has no faces)");
    const auto where = [](const Element& e) {
        return "element " + in_quotes(e.name) + " (header line " + std::to_string(e.line) + ")";
    };
    if (vertex->count == 0) fail(file, where(*vertex) + " has no vertices");
    if (face->count == 0) fail(file, where(*face) + " is empty: the mesh has no faces");
    if (vertex->count > uint64_t(std::numeric_limits<int>::max()))
        fail(file, where(*vertex) + ": " + std::to_string(vertex->count) +
                       " vertices are more than an int indexes");
    const Role xyz[] = {Role::kX, Role::kY, Role::kZ};
    const char* xyz_names[] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
        Property* p = find(*vertex, xyz_names[k]);
        if (!p) fail(file, where(*vertex) + " has no property " + in_quotes(xyz_names[k]));
        if (p->is_list)
            fail(file, where(*vertex) + ": property " + in_quotes(p->name) +
                           " is a list (a scalar is needed)");
        p->role = xyz[k];
    }
    // Optional attributes (pbrt-v4): used only when complete and scalar, else ignored.
    const auto scalar = [&](std::string_view name) {
        Property* p = find(*vertex, name);
        return p && !p->is_list ? p : nullptr;
    };
    Property *nx = scalar("nx"), *ny = scalar("ny"), *nz = scalar("nz");
    if (nx && ny && nz) {
        nx->role = Role::kNx;
        ny->role = Role::kNy;
        nz->role = Role::kNz;
    }
    static constexpr std::string_view kUv[][2] = {
        {"u", "v"}, {"s", "t"}, {"texture_u", "texture_v"}, {"texture_s", "texture_t"}};
    for (const auto& pair : kUv) {
        Property *u = scalar(pair[0]), *v = scalar(pair[1]);
        if (u && v) {
            u->role = Role::kU;
            v->role = Role::kV;
            break;
        }
    }
    Property* list = find(*face, "vertex_indices");
    if (!list) list = find(*face, "vertex_index");
    if (!list)
        fail(file, where(*face) + " has no property \"vertex_indices\" (or \"vertex_index\")");
    if (!list->is_list)
        fail(file, where(*face) + ": property " + in_quotes(list->name) + " is not a list");
    if (!is_integer(list->type))
        fail(file, where(*face) + ": property " + in_quotes(list->name) + " has items of type " +
                       name_of(list->type) + " (vertex indices must be integers)");
    list->role = Role::kVertexList;
    if (Property* fi = find(*face, "face_indices")) {
        if (fi->is_list || !is_integer(fi->type))
            fail(file, where(*face) + ": property \"face_indices\" must be an integer scalar");
        fi->role = Role::kFaceIndex;
    }
}

/// The position a data error names: element, entry, property, and for ASCII the line.
struct Context {
    const std::string& file;
    const char* data_begin;
    bool ascii;
    int header_lines;
    const Element* element = nullptr;
    uint64_t entry = 0;
    const Property* property = nullptr;

    [[noreturn]] void fail_at(const char* at, const std::string& why,
                              bool name_property = true) const {
        std::string msg = "element " + in_quotes(element->name) + " " + std::to_string(entry);
        if (name_property && property) msg += ", property " + in_quotes(property->name);
        if (ascii) {
            int line = header_lines + 1;
            for (const char* c = data_begin; c < at; ++c) line += *c == '\n';
            msg += " (line " + std::to_string(line) + ")";
        }
        fail(file, msg + ": " + why);
    }
};

template <typename T, bool kSwap>
T load(const char* p) {
    using U = std::conditional_t<
        sizeof(T) == 1, uint8_t,
        std::conditional_t<sizeof(T) == 2, uint16_t,
                           std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>>>;
    U u;
    std::memcpy(&u, p, sizeof u);
    if constexpr (kSwap && sizeof(T) == 2) u = __builtin_bswap16(u);
    if constexpr (kSwap && sizeof(T) == 4) u = __builtin_bswap32(u);
    if constexpr (kSwap && sizeof(T) == 8) u = __builtin_bswap64(u);
    return std::bit_cast<T>(u);
}

/// Binary values in the file's byte order (kSwap: the opposite of the machine's).
template <bool kSwap>
class BinaryReader {
  public:
    BinaryReader(const char* begin, const char* end, const Context& ctx)
        : p_(begin), end_(end), ctx_(ctx) {}

    static constexpr uint64_t kSlack = 0;
    static constexpr bool kBinary = true;
    /// The smallest number of bytes one entry of `e` can take.
    static uint64_t min_entry_size(const Element& e) {
        uint64_t n = 0;
        for (const Property& p : e.props) n += size_of(p.is_list ? p.count_type : p.type);
        return n;
    }
    uint64_t remaining() const { return uint64_t(end_ - p_); }

    int64_t get_int(PlyType t) {
        need(size_of(t));
        const char* q = p_;
        p_ += size_of(t);
        switch (t) {
            case PlyType::kInt8:
                return load<int8_t, kSwap>(q);
            case PlyType::kUInt8:
                return load<uint8_t, kSwap>(q);
            case PlyType::kInt16:
                return load<int16_t, kSwap>(q);
            case PlyType::kUInt16:
                return load<uint16_t, kSwap>(q);
            case PlyType::kInt32:
                return load<int32_t, kSwap>(q);
            case PlyType::kUInt32:
                return load<uint32_t, kSwap>(q);
            default:
                return 0;  // not reached: callers pass integer types
        }
    }

    /// The value of type t at q, as a float (no bounds check: the caller has made one).
    static float float_at(const char* q, PlyType t) {
        switch (t) {
            case PlyType::kInt8:
                return float(load<int8_t, kSwap>(q));
            case PlyType::kUInt8:
                return float(load<uint8_t, kSwap>(q));
            case PlyType::kInt16:
                return float(load<int16_t, kSwap>(q));
            case PlyType::kUInt16:
                return float(load<uint16_t, kSwap>(q));
            case PlyType::kInt32:
                return float(load<int32_t, kSwap>(q));
            case PlyType::kUInt32:
                return float(load<uint32_t, kSwap>(q));
            case PlyType::kFloat32:
                return load<float, kSwap>(q);
            case PlyType::kFloat64:
                return float(load<double, kSwap>(q));
        }
        return 0;
    }

    /// Takes n bytes the caller has checked are there; returns where they start.
    const char* take(uint64_t n) {
        const char* q = p_;
        p_ += n;
        return q;
    }

    float get_float(PlyType t) {
        need(size_of(t));
        const float v = float_at(p_, t);
        p_ += size_of(t);
        return v;
    }

    void skip(PlyType t, uint64_t n) {
        if (n > remaining() / size_of(t)) ctx_.fail_at(p_, truncated());
        p_ += n * size_of(t);
    }

    const char* position() const { return p_; }

  private:
    void need(size_t n) {
        if (size_t(end_ - p_) < n) ctx_.fail_at(p_, truncated());
    }
    static std::string truncated() { return "the file ends here (truncated data)"; }

    const char* p_;
    const char* end_;
    const Context& ctx_;
};

/// ASCII values: whitespace-separated tokens (line breaks carry no meaning, as in rply).
class AsciiReader {
  public:
    AsciiReader(const char* begin, const char* end, const Context& ctx)
        : p_(begin), end_(end), ctx_(ctx) {}

    /// Each value takes at least one character and one separator (the file's last value none:
    /// hence a slack of one).
    static constexpr uint64_t kSlack = 1;
    static constexpr bool kBinary = false;
    static uint64_t min_entry_size(const Element& e) { return 2 * e.props.size(); }
    uint64_t remaining() const { return uint64_t(end_ - p_); }

    int64_t get_int(PlyType t) {
        const std::string_view tok = token();
        const char* b = tok.data();
        const char* e = b + tok.size();
        if (b != e && *b == '+') ++b;
        int64_t v = 0;
        const auto [ptr, ec] = std::from_chars(b, e, v);
        if (ec == std::errc::result_out_of_range ||
            (ec == std::errc() && ptr == e && (v < min_of(t) || v > max_of(t))))
            ctx_.fail_at(tok.data(),
                         "value " + std::string(tok) + " does not fit the type " + name_of(t));
        if (ec != std::errc() || ptr != e) bad(tok, t);
        return v;
    }

    float get_float(PlyType t) {
        if (is_integer(t)) return float(get_int(t));
        const std::string_view tok = token();
        const char* b = tok.data();
        const char* e = b + tok.size();
        if (b != e && *b == '+') ++b;
        // As rply (and so pbrt-v4) reads it: strtod's double, rounded to float (for both float
        // types; a correctly rounded float parse differs in rare double-rounding cases), values
        // beyond the type's range refused.
        double v = 0;
        const auto [ptr, ec] = std::from_chars(b, e, v);
        if (ptr != e || (ec != std::errc() && ec != std::errc::result_out_of_range)) bad(tok, t);
        if (ec == std::errc::result_out_of_range)  // ±0 or ±inf, as strtod gives
            v = std::strtod(std::string(tok).c_str(), nullptr);
        const double max = t == PlyType::kFloat32 ? FLT_MAX : DBL_MAX;
        if (v < -max || v > max)
            ctx_.fail_at(tok.data(),
                         "value " + std::string(tok) + " does not fit the type " + name_of(t));
        return float(v);
    }

    void skip(PlyType t, uint64_t n) {
        for (uint64_t i = 0; i < n; ++i) get_float(t);
    }

    const char* position() const { return p_; }

  private:
    std::string_view token() {
        while (p_ < end_ && is_space(*p_)) ++p_;
        const char* b = p_;
        while (p_ < end_ && !is_space(*p_)) ++p_;
        if (p_ == b) {
            const char* last = p_;  // the line of the last value, not the one after it
            while (last > ctx_.data_begin && is_space(last[-1])) --last;
            ctx_.fail_at(last, "the file ends here (truncated data)");
        }
        return {b, size_t(p_ - b)};
    }
    [[noreturn]] void bad(std::string_view tok, PlyType t) const {
        ctx_.fail_at(tok.data(), in_quotes(tok) + " is not a valid " + name_of(t));
    }

    const char* p_;
    const char* end_;
    const Context& ctx_;
};

/// Sets the vertex attribute `role` (kX … kV) of vertex i.
inline void store_vertex(MeshData& m, uint64_t i, Role role, float v) {
    switch (role) {
        case Role::kX:
            m.p[i].x = v;
            break;
        case Role::kY:
            m.p[i].y = v;
            break;
        case Role::kZ:
            m.p[i].z = v;
            break;
        case Role::kNx:
            m.n[i].x = v;
            break;
        case Role::kNy:
            m.n[i].y = v;
            break;
        case Role::kNz:
            m.n[i].z = v;
            break;
        case Role::kU:
            m.uv[i].x = v;
            break;
        case Role::kV:
            m.uv[i].y = v;
            break;
        default:
            break;  // not a vertex attribute (the callers pass none)
    }
}

template <class Reader>
void read_data(Reader& r, Context& ctx, const Header& h, MeshData& m) {
    uint64_t nverts = 0;
    for (const Element& e : h.elements)
        if (e.name == "vertex") nverts = e.count;
    std::vector<int> tri_fi, quad_fi;
    size_t ntri = 0;
    for (const Element& e : h.elements) {
        ctx.element = &e;
        ctx.entry = 0;
        ctx.property = nullptr;
        if (e.props.empty() || e.count == 0) continue;  // its entries hold no data
        const uint64_t min_size = Reader::min_entry_size(e);
        if (e.count > (r.remaining() + Reader::kSlack) / min_size)
            fail(ctx.file, "element " + in_quotes(e.name) + " (header line " +
                               std::to_string(e.line) + "): " + std::to_string(e.count) +
                               " entries of at least " + std::to_string(min_size) +
                               " bytes each do not fit in the " + std::to_string(r.remaining()) +
                               " bytes of data left (truncated file, or a wrong count)");
        const bool is_vertex = e.name == "vertex", is_face = e.name == "face";
        bool has_n = false, has_uv = false, has_fi = false;
        for (const Property& p : e.props) {
            has_n = has_n || p.role == Role::kNx;
            has_uv = has_uv || p.role == Role::kU;
            has_fi = has_fi || p.role == Role::kFaceIndex;
        }
        if (is_vertex) {
            m.p.resize(e.count);
            if (has_n) m.n.resize(e.count);
            if (has_uv) m.uv.resize(e.count);
        }
        if (is_face) {
            m.indices.resize(3 * e.count);  // sized for triangles only, trimmed below
            if (has_fi) tri_fi.reserve(e.count);
        }
        bool fixed_size = true;
        for (const Property& p : e.props) fixed_size = fixed_size && !p.is_list;
        if constexpr (Reader::kBinary) {
            if (fixed_size) {
                // Entries of one size (min_size, checked above to fit): values at fixed offsets.
                struct Field {
                    size_t offset;
                    PlyType type;
                    Role role;
                };
                std::vector<Field> fields;
                size_t offset = 0;
                for (const Property& p : e.props) {
                    if (p.role != Role::kSkip) fields.push_back({offset, p.type, p.role});
                    offset += size_of(p.type);
                }
                const char* base = r.take(e.count * min_size);
                for (uint64_t i = 0; i < e.count; ++i, base += min_size)
                    for (const Field& f : fields)
                        store_vertex(m, i, f.role, Reader::float_at(base + f.offset, f.type));
                continue;
            }
        }
        for (uint64_t i = 0; i < e.count; ++i) {
            ctx.entry = i;
            int face[4] = {0, 0, 0, 0};
            int64_t face_size = 0, face_index = 0;
            for (const Property& p : e.props) {
                ctx.property = &p;
                if (p.is_list) {
                    const int64_t n = r.get_int(p.count_type);
                    if (n < 0)
                        ctx.fail_at(r.position(),
                                    "list count " + std::to_string(n) + " is negative");
                    if (p.role != Role::kVertexList) {
                        r.skip(p.type, uint64_t(n));
                        continue;
                    }
                    if (n != 3 && n != 4)
                        ctx.fail_at(r.position(),
                                    "a face of " + std::to_string(n) +
                                        " vertices (only triangles and quads are supported; "
                                        "pbrt-v4 skips such faces)",
                                    false);
                    face_size = n;
                    for (int k = 0; k < n; ++k) {
                        const int64_t v = r.get_int(p.type);
                        if (v < 0 || uint64_t(v) >= nverts)
                            ctx.fail_at(r.position(),
                                        "vertex index " + std::to_string(v) +
                                            " out of range (the file has " +
                                            std::to_string(nverts) + " vertices)",
                                        false);
                        face[k] = int(v);
                    }
                    continue;
                }
                if (p.role == Role::kSkip) {
                    r.skip(p.type, 1);
                } else if (p.role == Role::kFaceIndex) {
                    face_index = r.get_int(p.type);
                    if (face_index > std::numeric_limits<int>::max())
                        ctx.fail_at(r.position(), "face index " + std::to_string(face_index) +
                                                      " does not fit an int");
                } else {
                    store_vertex(m, i, p.role, r.get_float(p.type));
                }
            }
            if (!is_face) continue;
            if (face_size == 3) {
                std::memcpy(m.indices.data() + 3 * ntri++, face, 3 * sizeof(int));
                if (has_fi) tri_fi.push_back(int(face_index));
            } else {
                m.quads.push_back(face[0]);
                m.quads.push_back(face[1]);
                m.quads.push_back(face[3]);
                m.quads.push_back(face[2]);
                if (has_fi) quad_fi.push_back(int(face_index));
            }
        }
    }
    m.face_indices = std::move(tri_fi);
    m.face_indices.insert(m.face_indices.end(), quad_fi.begin(), quad_fi.end());
    m.indices.resize(3 * ntri);
    if (m.indices.capacity() > 2 * m.indices.size()) m.indices.shrink_to_fit();
}

}  // namespace

MeshData parse_ply(std::string_view bytes, const std::string& name) {
    Header h = parse_header(bytes, name);
    Element *vertex = nullptr, *face = nullptr;
    assign_roles(h, name, vertex, face);
    const char* begin = bytes.data() + h.data_begin;
    const char* end = bytes.data() + bytes.size();
    Context ctx{name, begin, h.format == Format::kAscii, h.lines};
    MeshData m;
    constexpr bool kLittleHost = std::endian::native == std::endian::little;
    if (h.format == Format::kAscii) {
        AsciiReader r(begin, end, ctx);
        read_data(r, ctx, h, m);
    } else if ((h.format == Format::kBinaryLittle) == kLittleHost) {
        BinaryReader<false> r(begin, end, ctx);
        read_data(r, ctx, h, m);
    } else {
        BinaryReader<true> r(begin, end, ctx);
        read_data(r, ctx, h, m);
    }
    return m;
}

MeshData load_ply(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) fail(path, "no such file");
    if (!std::filesystem::is_regular_file(path, ec)) fail(path, "not a regular file");
    const uintmax_t size = std::filesystem::file_size(path, ec);
    if (ec) fail(path, "cannot read: " + ec.message());
    std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
    if (!f) fail(path, std::string("cannot open: ") + std::strerror(errno));
    // One read of the whole file; the parser then works on memory.
    auto buf = std::make_unique_for_overwrite<char[]>(size_t(size) + 1);
    const size_t got = std::fread(buf.get(), 1, size_t(size), f.get());
    if (got != size_t(size))
        fail(path,
             "cannot read: got " + std::to_string(got) + " of " + std::to_string(size) + " bytes" +
                 (std::ferror(f.get()) ? std::string(" (") + std::strerror(errno) + ")" : ""));
    return parse_ply(std::string_view(buf.get(), size_t(size)), path);
}

void triangulate_quads(MeshData& m) {
    const size_t ntri = m.indices.size() / 3, nquad = m.quads.size() / 4;
    m.indices.reserve(m.indices.size() + 6 * nquad);
    std::vector<int> fi;
    if (!m.face_indices.empty()) fi.assign(m.face_indices.begin(), m.face_indices.begin() + ntri);
    for (size_t q = 0; q < nquad; ++q) {
        // quads hold (a, b, d, c) for the face (a, b, c, d).
        const int a = m.quads[4 * q], b = m.quads[4 * q + 1], d = m.quads[4 * q + 2],
                  c = m.quads[4 * q + 3];
        m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
        if (!m.face_indices.empty()) fi.insert(fi.end(), 2, m.face_indices[ntri + q]);
    }
    m.quads.clear();
    m.face_indices = std::move(fi);
}

}  // namespace tessera
