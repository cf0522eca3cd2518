// PLY reading: every encoding, scalar, count and index type, property order, unknown
// properties and elements, \r\n headers, binary data starting with a whitespace byte, quads as
// bilinear patches, malformed files and their messages, the Stanford bunny; the plymesh
// directive (path resolution, errors) and a plymesh of quads rendering as its bilinearmesh.
#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "app/render_job.h"
#include "film/film.h"
#include "geometry/ply_mesh.h"
#include "render/image_sampler.h"
#include "scene/shape_factory.h"
#include "scene_test_util.h"

using namespace tessera;

namespace {

const std::string kData = std::string(TESSERA_SOURCE_DIR) + "/tests/unit/data/ply/";

Param string_param(const std::string& name, const std::string& value, const std::string& file) {
    Param p;
    p.type = p.declared_type = "string";
    p.name = name;
    p.strings = {value};
    p.loc = {file, 3, 7};
    return p;
}

std::string error_of(const std::string& path) {
    try {
        load_ply(path);
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    return "";
}

std::string parse_error(const std::string& bytes) {
    try {
        parse_ply(bytes, "x.ply");
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    return "";
}

/// A fresh directory under the system's temporary directory, removed with the object.
struct TempDir {
    std::filesystem::path path;
    TempDir() {
        static int n = 0;
        path = std::filesystem::temp_directory_path() /
               ("tessera_ply_test_" + std::to_string(::getpid()) + "_" + std::to_string(n++));
        std::filesystem::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
    std::string write(const std::string& name, const std::string& bytes) const {
        const std::string f = (path / name).string();
        std::ofstream(f, std::ios::binary) << bytes;
        return f;
    }
};

// --- A PLY writer independent of the reader ----------------------------------------------------

enum class Enc { kAscii, kLittle, kBig };
const Enc kEncodings[] = {Enc::kAscii, Enc::kLittle, Enc::kBig};

const char* format_of(Enc e) {
    return e == Enc::kAscii    ? "ascii"
           : e == Enc::kLittle ? "binary_little_endian"
                               : "binary_big_endian";
}
std::string enc_name(Enc e) { return format_of(e); }

/// Appends one value of PLY type `type` (any of the type names) in encoding `enc`; ASCII values
/// end with a space (write_element turns the entry's last one into the line break).
void put(std::string& out, Enc enc, const std::string& type, double v) {
    const bool f32 = type == "float" || type == "float32",
               f64 = type == "double" || type == "float64";
    if (enc == Enc::kAscii) {
        char buf[64];
        if (f32)
            std::snprintf(buf, sizeof buf, "%.9g ", double(float(v)));
        else if (f64)
            std::snprintf(buf, sizeof buf, "%.17g ", v);
        else
            std::snprintf(buf, sizeof buf, "%lld ", (long long)v);
        out += buf;
        return;
    }
    char bytes[8];
    size_t n = 0;
    const auto store = [&](auto x) {
        n = sizeof x;
        std::memcpy(bytes, &x, n);
    };
    if (type == "char" || type == "int8")
        store(int8_t(v));
    else if (type == "uchar" || type == "uint8")
        store(uint8_t(v));
    else if (type == "short" || type == "int16")
        store(int16_t(v));
    else if (type == "ushort" || type == "uint16")
        store(uint16_t(v));
    else if (type == "int" || type == "int32")
        store(int32_t(v));
    else if (type == "uint" || type == "uint32")
        store(uint32_t(v));
    else if (f32)
        store(float(v));
    else if (f64)
        store(double(v));
    else
        ADD_FAILURE() << "test writer: unknown type " << type;
    const bool host_little = std::endian::native == std::endian::little;
    if ((enc == Enc::kLittle) != host_little) std::reverse(bytes, bytes + n);
    out.append(bytes, n);
}

struct Prop {
    std::string type, name;
    std::function<double(size_t)> value;  ///< scalar value of entry i
    std::string count_type;               ///< non-empty: a list
    std::function<std::vector<double>(size_t)> items;
};
struct Elem {
    std::string name;
    size_t count;
    std::vector<Prop> props;
};

std::string write_ply(const std::vector<Elem>& elems, Enc enc, bool crlf = false,
                      const std::vector<std::string>& extra_header = {}) {
    const std::string nl = crlf ? "\r\n" : "\n";
    std::string out = "ply" + nl + "format " + format_of(enc) + " 1.0" + nl;
    for (const std::string& line : extra_header) out += line + nl;
    for (const Elem& e : elems) {
        out += "element " + e.name + " " + std::to_string(e.count) + nl;
        for (const Prop& p : e.props)
            out += p.count_type.empty()
                       ? "property " + p.type + " " + p.name + nl
                       : "property list " + p.count_type + " " + p.type + " " + p.name + nl;
    }
    out += "end_header" + nl;
    for (const Elem& e : elems)
        for (size_t i = 0; i < e.count; ++i) {
            for (const Prop& p : e.props) {
                if (p.count_type.empty()) {
                    put(out, enc, p.type, p.value(i));
                } else {
                    const std::vector<double> items = p.items(i);
                    put(out, enc, p.count_type, double(items.size()));
                    for (double x : items) put(out, enc, p.type, x);
                }
            }
            if (enc == Enc::kAscii && !e.props.empty()) {
                out.pop_back();
                out += nl;
            }
        }
    return out;
}

/// The test mesh: 6 vertices, faces triangle, quad, triangle (face_indices 7, 8, 9).
struct TestMesh {
    std::vector<Vec3f> p{{0, 0, 0}, {1, 0, 0}, {2, 0, 1}, {0, 1, 0}, {1, 1, 0}, {100, 1, 3}};
    std::vector<Vec3f> n{{0, 0, 1}, {0.6f, 0.8f, 0}, {0, 1, 0},
                         {1, 0, 0}, {0, 0, -1},      {0.8f, 0, 0.6f}};
    std::vector<Vec2f> uv{{0, 0}, {0.5f, 0}, {1, 0}, {0, 1}, {0.5f, 1}, {1, 1}};
    std::vector<std::vector<int>> faces{{0, 1, 4}, {1, 2, 5, 4}, {0, 4, 3}};
    std::vector<int> face_indices{7, 8, 9};
};

struct MeshOptions {
    Enc enc = Enc::kLittle;
    std::string pos_type = "float", attr_type = "float";
    std::string count_type = "uchar", index_type = "int", fi_type = "int";
    std::string u = "u", v = "v", index_name = "vertex_indices";
    bool normals = true, uv = true, face_indices = true;
    bool crlf = false;
    bool extras = false;   ///< unknown properties of every kind, unknown elements around ours
    bool reorder = false;  ///< vertex and face properties in another order
};

std::string mesh_ply(const TestMesh& m, const MeshOptions& o) {
    const auto comp = [&](int which, int c) {
        return [&m, which, c](size_t i) -> double {
            const Vec3f v = which == 0 ? m.p[i] : m.n[i];
            return c == 0 ? v.x : c == 1 ? v.y : v.z;
        };
    };
    std::vector<Prop> vp;
    vp.push_back({o.pos_type, "x", comp(0, 0), "", {}});
    vp.push_back({o.pos_type, "y", comp(0, 1), "", {}});
    vp.push_back({o.pos_type, "z", comp(0, 2), "", {}});
    if (o.normals) {
        vp.push_back({o.attr_type, "nx", comp(1, 0), "", {}});
        vp.push_back({o.attr_type, "ny", comp(1, 1), "", {}});
        vp.push_back({o.attr_type, "nz", comp(1, 2), "", {}});
    }
    if (o.uv) {
        vp.push_back({o.attr_type, o.u, [&m](size_t i) { return double(m.uv[i].x); }, "", {}});
        vp.push_back({o.attr_type, o.v, [&m](size_t i) { return double(m.uv[i].y); }, "", {}});
    }
    std::vector<Prop> fp;
    fp.push_back({o.index_type, o.index_name, {}, o.count_type, [&m](size_t f) {
                      return std::vector<double>(m.faces[f].begin(), m.faces[f].end());
                  }});
    if (o.face_indices)
        fp.push_back({o.fi_type,
                      "face_indices",
                      [&m](size_t f) { return double(m.face_indices[f]); },
                      "",
                      {}});
    if (o.reorder) {
        std::reverse(vp.begin(), vp.end());
        std::rotate(vp.begin(), vp.begin() + 2, vp.end());
        std::reverse(fp.begin(), fp.end());
    }
    std::vector<Elem> elems;
    const auto k = [](double v) { return [v](size_t i) { return v + double(i % 2); }; };
    if (o.extras) {
        // Unknown properties of every scalar type and lists of several count/item types, some
        // named like ours in another element; an element without properties; empty elements.
        const std::vector<Prop> vx = {
            {"char", "c8", k(-100), "", {}},
            {"uchar", "u8", k(200), "", {}},
            {"short", "s16", k(-30000), "", {}},
            {"ushort", "u16", k(60000), "", {}},
            {"int", "s32", k(-2000000000), "", {}},
            {"uint", "u32", k(4000000000.0), "", {}},
            {"float32", "f32", k(0.25), "", {}},
            {"float64", "f64", k(-1e300), "", {}},
            {"float", "tags", {}, "uint", [](size_t i) { return std::vector<double>(i % 3, 1.5); }},
            {"uint8", "bytes", {}, "int16", [](size_t i) { return std::vector<double>(i, 255); }}};
        vp.insert(vp.begin() + 1, vx.begin(), vx.begin() + 5);
        vp.insert(vp.end(), vx.begin() + 5, vx.end());
        fp.insert(fp.begin(), {"double", "angles", {}, "ushort", [](size_t) {
                                   return std::vector<double>{0.5, 1.5};
                               }});
        fp.push_back({"uchar", "flags", k(3), "", {}});
        fp.push_back(
            {"int", "empty_list", {}, "char", [](size_t) { return std::vector<double>{}; }});
        elems.push_back({"material",
                         2,
                         {{"uchar", "r", k(10), "", {}},
                          {"float",
                           "weights",
                           {},
                           "ushort",
                           [](size_t i) { return std::vector<double>(2 * i + 1, 0.5); }},
                          {"double", "x", k(3), "", {}}}});
        elems.push_back({"nothing", 4, {}});
        elems.push_back({"unused", 0, {{"float", "q", k(1), "", {}}}});
    }
    elems.push_back({"vertex", m.p.size(), vp});
    if (o.extras)
        elems.push_back(
            {"edge", 3, {{"int", "vertex1", k(0), "", {}}, {"int", "vertex2", k(4), "", {}}}});
    elems.push_back({"face", m.faces.size(), fp});
    if (o.extras)
        elems.push_back({"trailer", 1, {{"char", "vertex_indices", {}, "uchar", [](size_t) {
                                             return std::vector<double>{-1, -2, -3, -4, -5};
                                         }}}});
    std::vector<std::string> header_lines;
    if (o.extras)
        header_lines = {"comment written by geometry_ply_test", "obj_info generator: test writer"};
    return write_ply(elems, o.enc, o.crlf, header_lines);
}

/// What the reader must give for a TestMesh written with `o`.
MeshData expected(const TestMesh& m, const MeshOptions& o) {
    MeshData e;
    e.p = m.p;
    if (o.normals) e.n = m.n;
    if (o.uv) e.uv = m.uv;
    std::vector<int> tri_fi, quad_fi;
    for (size_t f = 0; f < m.faces.size(); ++f) {
        const std::vector<int>& v = m.faces[f];
        if (v.size() == 3) {
            e.indices.insert(e.indices.end(), v.begin(), v.end());
            tri_fi.push_back(m.face_indices[f]);
        } else {
            e.quads.insert(e.quads.end(), {v[0], v[1], v[3], v[2]});
            quad_fi.push_back(m.face_indices[f]);
        }
    }
    if (o.face_indices) {
        e.face_indices = tri_fi;
        e.face_indices.insert(e.face_indices.end(), quad_fi.begin(), quad_fi.end());
    }
    return e;
}

void expect_same(const MeshData& a, const MeshData& b) {
    ASSERT_EQ(a.p.size(), b.p.size());
    for (size_t i = 0; i < a.p.size(); ++i) EXPECT_EQ(a.p[i], b.p[i]) << "p " << i;
    ASSERT_EQ(a.n.size(), b.n.size());
    for (size_t i = 0; i < a.n.size(); ++i) EXPECT_EQ(a.n[i], b.n[i]) << "n " << i;
    ASSERT_EQ(a.uv.size(), b.uv.size());
    for (size_t i = 0; i < a.uv.size(); ++i) {
        EXPECT_EQ(a.uv[i].x, b.uv[i].x) << "uv " << i;
        EXPECT_EQ(a.uv[i].y, b.uv[i].y) << "uv " << i;
    }
    EXPECT_EQ(a.indices, b.indices);
    EXPECT_EQ(a.quads, b.quads);
    EXPECT_EQ(a.face_indices, b.face_indices);
}

const char* const kIntTypes[] = {"char",   "int8",   "uchar", "uint8", "short", "int16",
                                 "ushort", "uint16", "int",   "int32", "uint",  "uint32"};
const char* const kAllTypes[] = {"char",   "int8",    "uchar",  "uint8",  "short", "int16",
                                 "ushort", "uint16",  "int",    "int32",  "uint",  "uint32",
                                 "float",  "float32", "double", "float64"};

}  // namespace

// --- Encodings, types, layout ------------------------------------------------------------------

TEST(PlyMesh, EveryEncodingAndPositionTypeGivesTheSameMesh) {
    const TestMesh m;
    for (Enc enc : kEncodings)
        for (const char* type : kAllTypes) {
            SCOPED_TRACE(enc_name(enc) + " x y z as " + type);
            MeshOptions o;
            o.enc = enc;
            o.pos_type = type;
            expect_same(parse_ply(mesh_ply(m, o), "m.ply"), expected(m, o));
        }
}

TEST(PlyMesh, EveryListCountIndexAndFaceIndexType) {
    const TestMesh m;
    for (Enc enc : kEncodings)
        for (const char* count : kIntTypes)
            for (const char* index : kIntTypes) {
                SCOPED_TRACE(enc_name(enc) + " list " + count + " " + index);
                MeshOptions o;
                o.enc = enc;
                o.count_type = count;
                o.index_type = index;
                o.fi_type = index;
                expect_same(parse_ply(mesh_ply(m, o), "m.ply"), expected(m, o));
            }
}

TEST(PlyMesh, NormalAndUvTypesAndFractionalValuesAreExact) {
    TestMesh m;
    m.p[1] = {0.1f, -2.5e-3f, 1e10f};
    m.p[2] = {-0.0f, 3.14159274f, -7.25e-20f};
    for (Enc enc : kEncodings)
        for (const char* type : {"float", "float32", "double", "float64"}) {
            SCOPED_TRACE(enc_name(enc) + " " + type);
            MeshOptions o;
            o.enc = enc;
            o.pos_type = o.attr_type = type;
            expect_same(parse_ply(mesh_ply(m, o), "m.ply"), expected(m, o));
        }
    // ASCII values as rply reads them: strtod, then float; beyond the type's range an error.
    MeshOptions o;
    o.enc = Enc::kAscii;
    const std::string text = mesh_ply(m, o);
    const size_t at = text.find("\n0.100000001 ") + 1;
    const auto with_x1 = [&](const std::string& value) {
        return std::string(text).replace(at, 11, value);
    };
    EXPECT_EQ(parse_ply(with_x1("1e-60"), "m.ply").p[1].x, 0.0f);
    EXPECT_EQ(parse_ply(with_x1("-1e-400"), "m.ply").p[1].x, 0.0f);
    EXPECT_EQ(parse_ply(with_x1("+3.5e2"), "m.ply").p[1].x, 350.0f);
    EXPECT_EQ(parse_ply(with_x1("-3.70248e-05"), "m.ply").p[1].x, float(-3.70248e-05));
    EXPECT_EQ(parse_error(with_x1("1e60")),
              "\"x.ply\": element \"vertex\" 1, property \"x\" (line 17): value 1e60 does not "
              "fit the type float");
    EXPECT_EQ(parse_error(with_x1("-inf")),
              "\"x.ply\": element \"vertex\" 1, property \"x\" (line 17): value -inf does not "
              "fit the type float");
}

TEST(PlyMesh, PropertyOrderUnknownPropertiesElementsAndCrlfHeaders) {
    const TestMesh m;
    for (Enc enc : kEncodings)
        for (int variant = 0; variant < 4; ++variant) {
            MeshOptions o;
            o.enc = enc;
            o.extras = variant & 1;
            o.reorder = variant & 2;
            o.crlf = variant == 3;
            SCOPED_TRACE(enc_name(enc) + " variant " + std::to_string(variant));
            expect_same(parse_ply(mesh_ply(m, o), "m.ply"), expected(m, o));
        }
    // The extras really are in the file (else the test above proves nothing about skipping).
    MeshOptions o;
    o.extras = true;
    o.crlf = true;
    const std::string f = mesh_ply(m, o);
    EXPECT_NE(f.find("element material 2\r\n"), std::string::npos);
    EXPECT_NE(f.find("property list uint float tags\r\n"), std::string::npos);
    EXPECT_NE(f.find("element trailer 1\r\n"), std::string::npos);
    EXPECT_NE(f.find("obj_info generator"), std::string::npos);
}

TEST(PlyMesh, UvNamesIndexNameAndOptionalAttributes) {
    const TestMesh m;
    for (Enc enc : kEncodings) {
        SCOPED_TRACE(enc_name(enc));
        for (const auto& [u, v] : std::vector<std::pair<std::string, std::string>>{
                 {"u", "v"}, {"s", "t"}, {"texture_u", "texture_v"}, {"texture_s", "texture_t"}}) {
            MeshOptions o;
            o.enc = enc;
            o.u = u;
            o.v = v;
            expect_same(parse_ply(mesh_ply(m, o), "m.ply"), expected(m, o));
        }
        MeshOptions o;
        o.enc = enc;
        o.index_name = "vertex_index";
        o.normals = o.uv = o.face_indices = false;
        const MeshData d = parse_ply(mesh_ply(m, o), "m.ply");
        expect_same(d, expected(m, o));
        EXPECT_TRUE(d.n.empty() && d.uv.empty() && d.face_indices.empty());
        // A pair that is not complete (u without v) is not a uv (pbrt-v4 takes pairs only).
        o.uv = true;
        o.v = "w";
        EXPECT_TRUE(parse_ply(mesh_ply(m, o), "m.ply").uv.empty());
    }
}

TEST(PlyMesh, BinaryDataStartingWithAWhitespaceByte) {
    // Assimp 5.2 skipped whitespace after end_header and read such files one byte off.
    for (Enc enc : {Enc::kLittle, Enc::kBig})
        for (bool crlf : {false, true})
            for (int byte : {0x0a, 0x20, 0x09, 0x0d}) {
                SCOPED_TRACE(enc_name(enc) + (crlf ? " crlf" : "") + " first byte " +
                             std::to_string(byte));
                TestMesh m;
                m.p[0].x = float(byte);
                MeshOptions o;
                o.enc = enc;
                o.pos_type = "uchar";
                o.crlf = crlf;
                const std::string f = mesh_ply(m, o);
                ASSERT_EQ(f[f.find("end_header") + (crlf ? 12 : 11)], char(byte));
                expect_same(parse_ply(f, "m.ply"), expected(m, o));
            }
    // The same through a file on disk.
    TempDir dir;
    TestMesh m;
    m.p[0] = {float(0x0a), 0, 0};
    MeshOptions o;
    o.pos_type = "uint8";
    expect_same(load_ply(dir.write("nl.ply", mesh_ply(m, o))), expected(m, o));
}

TEST(PlyMesh, TriangulateQuadsSplitsAsPbrt) {
    const TestMesh m;
    MeshData d = parse_ply(mesh_ply(m, MeshOptions{}), "m.ply");
    triangulate_quads(d);
    const std::vector<int> tris{0, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4};
    EXPECT_EQ(d.indices, tris);
    EXPECT_TRUE(d.quads.empty());
    const std::vector<int> fi{7, 9, 8, 8};
    EXPECT_EQ(d.face_indices, fi);
}

// --- The fixture files -------------------------------------------------------------------------

TEST(PlyMesh, AsciiQuadBecomesAPatchWithExactVertices) {
    const MeshData m = load_ply(kData + "quad_ascii.ply");
    ASSERT_EQ(m.p.size(), 5u);  // the duplicate of vertex 3 is kept
    EXPECT_EQ(m.p[2], (Vec3f{1, 1, 0.5f}));
    EXPECT_EQ(m.p[3], (Vec3f{0, 1, 0.5f}));
    EXPECT_EQ(m.p[4], (Vec3f{0, 1, 0.5f}));
    const std::vector<int> tris{3, 2, 4}, quads{0, 1, 3, 2};
    EXPECT_EQ(m.indices, tris);
    EXPECT_EQ(m.quads, quads);  // face 0 1 2 3 → corners p00 p10 p01 p11 = 0 1 3 2
    EXPECT_TRUE(m.n.empty());   // the file has no normals: none are invented
    ASSERT_EQ(m.uv.size(), 5u);
    EXPECT_EQ(m.uv[4].x, 0.25f);
    EXPECT_EQ(m.uv[4].y, 0.75f);  // not flipped
}

TEST(PlyMesh, BinaryLittleEndianWithNormalsAndST) {
    const MeshData m = load_ply(kData + "quad_binary_le.ply");
    ASSERT_EQ(m.p.size(), 4u);
    EXPECT_EQ(m.p[0], (Vec3f{0.1f, 0.2f, 0.3f}));
    EXPECT_EQ(m.p[2], (Vec3f{2.5f, 3.25f, 0.3f}));
    EXPECT_TRUE(m.indices.empty());
    const std::vector<int> quads{0, 1, 3, 2};
    EXPECT_EQ(m.quads, quads);
    ASSERT_EQ(m.n.size(), 4u);
    EXPECT_EQ(m.n[1], (Vec3f{0, 0, 1}));
    ASSERT_EQ(m.uv.size(), 4u);
    EXPECT_EQ(m.uv[2].x, 1.0f);
    EXPECT_EQ(m.uv[2].y, 1.0f);
}

TEST(PlyMesh, BinaryBigEndianPentagonIsAnError) {
    // pbrt-v4 drops faces that are neither triangles nor quads; Tessera refuses the file.
    const std::string msg = error_of(kData + "pentagon_binary_be.ply");
    EXPECT_EQ(msg, "\"" + kData +
                       "pentagon_binary_be.ply\": element \"face\" 0: a face of 5 vertices (only "
                       "triangles and quads are supported; pbrt-v4 skips such faces)");
}

TEST(PlyMesh, StanfordBunnyCounts) {
    const MeshData m =
        load_ply(std::string(TESSERA_SOURCE_DIR) + "/data/meshes/stanford_bunny/bun_zipper.ply");
    EXPECT_EQ(m.p.size(), 35947u);
    EXPECT_EQ(m.indices.size(), 3u * 69451u);
    EXPECT_TRUE(m.quads.empty());
    // First vertex and first face as the file lists them.
    EXPECT_EQ(m.p[0], (Vec3f{-0.0378297f, 0.12794f, 0.00447467f}));
    EXPECT_EQ(m.indices[0], 21216);
    EXPECT_EQ(m.indices[1], 21215);
    EXPECT_EQ(m.indices[2], 20399);
    EXPECT_TRUE(m.n.empty());
}

TEST(PlyMesh, MissingFileNamesPathAndReason) {
    EXPECT_EQ(error_of(kData + "does_not_exist.ply"),
              "\"" + kData + "does_not_exist.ply\": no such file");
    EXPECT_EQ(error_of(kData), "\"" + kData + "\": not a regular file");
}

TEST(PlyMesh, FixtureErrors) {
    EXPECT_EQ(error_of(kData + "not_a_ply.ply"),
              "\"" + kData + "not_a_ply.ply\": not a PLY file (the first line is not \"ply\")");
    EXPECT_EQ(error_of(kData + "bad_index.ply"),
              "\"" + kData +
                  "bad_index.ply\": element \"face\" 0 (line 14): vertex index 7 out of range "
                  "(the file has 3 vertices)");
    const std::string msg = error_of(kData + "no_faces.ply");
    EXPECT_NE(msg.find("no faces"), std::string::npos) << msg;
}

// --- Malformed files: each message names the place -------------------------------------------

namespace {

const std::string kHead = "ply\nformat ascii 1.0\n";
const std::string kVertexXyz =
    "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
const std::string kFaceList = "element face 1\nproperty list uchar int vertex_indices\n";
const std::string kTriangle = "0 0 0\n1 0 0\n0 1 0\n";

std::string ascii(const std::string& header_body, const std::string& data) {
    return kHead + header_body + "end_header\n" + data;
}

std::string binary_tri(Enc enc, const std::string& count_type, double count,
                       const std::string& index_type, const std::vector<double>& face) {
    std::vector<Elem> e;
    e.push_back({"vertex",
                 3,
                 {{"float", "x", [](size_t i) { return double(i == 1); }, "", {}},
                  {"float", "y", [](size_t i) { return double(i == 2); }, "", {}},
                  {"float", "z", [](size_t) { return 0.0; }, "", {}}}});
    std::string out = write_ply(e, enc);
    const size_t end = out.find("end_header\n");
    out.insert(end, "element face 1\nproperty list " + count_type + " " + index_type +
                        " vertex_indices\n");
    put(out, enc, count_type, count);
    for (double v : face) put(out, enc, index_type, v);
    return out;
}

}  // namespace

TEST(PlyMeshErrors, Header) {
    const auto hl = [](int line, const std::string& why) {
        return "\"x.ply\": header line " + std::to_string(line) + ": " + why;
    };
    EXPECT_EQ(parse_error(""), "\"x.ply\": empty file (not a PLY file)");
    EXPECT_EQ(parse_error("plyx\n"), "\"x.ply\": not a PLY file (the first line is not \"ply\")");
    EXPECT_EQ(parse_error("ply\nformat ascii 2.0\n"),
              hl(2, "unsupported format version \"2.0\" (only 1.0)"));
    EXPECT_EQ(parse_error("ply\nformat binary_middle_endian 1.0\n"),
              hl(2,
                 "unknown format \"binary_middle_endian\" (ascii, binary_little_endian or "
                 "binary_big_endian)"));
    EXPECT_EQ(parse_error("ply\nformat ascii\n"),
              hl(2, "expected \"format ascii|binary_little_endian|binary_big_endian 1.0\""));
    EXPECT_EQ(parse_error("ply\nelement vertex 3\n"), hl(2, "element before the format line"));
    EXPECT_EQ(parse_error(kHead + "comment fine\nelement vertex 3\nproperty flaot x\n"),
              hl(5, "unknown type \"flaot\""));
    EXPECT_EQ(parse_error(kHead + "property float x\n"), hl(3, "property before any element"));
    EXPECT_EQ(parse_error(kHead + "element vertex -3\n"),
              hl(3, "element count \"-3\" is not a non-negative integer"));
    EXPECT_EQ(parse_error(kHead + "element vertex 3x\n"),
              hl(3, "element count \"3x\" is not a non-negative integer"));
    EXPECT_EQ(parse_error(kHead + "element face 1\nproperty list float int vertex_indices\n"),
              hl(4, "list count type \"float\" is not an integer type"));
    EXPECT_EQ(parse_error(kHead + "element face 1\nproperty list uchar vertex_indices\n"),
              hl(4, "expected \"property list <count type> <item type> <name>\""));
    EXPECT_EQ(parse_error(kHead + kVertexXyz + "vertex 3\n"), hl(7, "unknown keyword \"vertex\""));
    EXPECT_EQ(parse_error(kHead + kVertexXyz + "element vertex 1\n"),
              hl(7, "a second element \"vertex\" (the first is on line 3)"));
    EXPECT_EQ(parse_error(kHead + kVertexXyz + "end_header now\n"),
              hl(7, "unexpected words after end_header"));
    EXPECT_EQ(parse_error(kHead + kVertexXyz + kFaceList),
              "\"x.ply\": the header has no end_header line (truncated, or not a PLY file)");
    // \r\n line ends count lines the same way.
    EXPECT_EQ(parse_error("ply\r\nformat ascii 1.0\r\nbogus\r\n"),
              hl(3, "unknown keyword \"bogus\""));
}

TEST(PlyMeshErrors, MissingElementsAndProperties) {
    EXPECT_EQ(parse_error(ascii(kFaceList, "3 0 1 2\n")), "\"x.ply\": no element \"vertex\"");
    EXPECT_EQ(parse_error(ascii(kVertexXyz, kTriangle)),
              "\"x.ply\": no element \"face\" (the mesh has no faces)");
    EXPECT_EQ(
        parse_error(ascii(kVertexXyz + "element face 0\nproperty list uchar int vertex_indices\n",
                          kTriangle)),
        "\"x.ply\": element \"face\" (header line 7) is empty: the mesh has no faces");
    EXPECT_EQ(parse_error(ascii("element vertex 0\nproperty float x\n" + kFaceList, "3 0 1 2\n")),
              "\"x.ply\": element \"vertex\" (header line 3) has no vertices");
    EXPECT_EQ(
        parse_error(ascii("element vertex 3\nproperty float x\nproperty float y\n" + kFaceList,
                          "0 0\n1 0\n0 1\n3 0 1 2\n")),
        "\"x.ply\": element \"vertex\" (header line 3) has no property \"z\"");
    EXPECT_EQ(parse_error(ascii("element vertex 3\nproperty list uchar float x\nproperty float "
                                "y\nproperty float z\n" +
                                    kFaceList,
                                "")),
              "\"x.ply\": element \"vertex\" (header line 3): property \"x\" is a list (a scalar "
              "is needed)");
    EXPECT_EQ(parse_error(ascii(kVertexXyz + "element face 1\nproperty list uchar int indices\n",
                                kTriangle + "3 0 1 2\n")),
              "\"x.ply\": element \"face\" (header line 7) has no property \"vertex_indices\" (or "
              "\"vertex_index\")");
    EXPECT_EQ(
        parse_error(
            ascii(kVertexXyz + "element face 1\nproperty int vertex_indices\n", kTriangle + "3\n")),
        "\"x.ply\": element \"face\" (header line 7): property \"vertex_indices\" is not a list");
    EXPECT_EQ(
        parse_error(ascii(kVertexXyz + "element face 1\nproperty list uchar float vertex_indices\n",
                          kTriangle + "3 0 1 2\n")),
        "\"x.ply\": element \"face\" (header line 7): property \"vertex_indices\" has items of "
        "type float (vertex indices must be integers)");
    EXPECT_EQ(parse_error(ascii(kVertexXyz + kFaceList + "property float face_indices\n",
                                kTriangle + "3 0 1 2 0.5\n")),
              "\"x.ply\": element \"face\" (header line 7): property \"face_indices\" must be an "
              "integer scalar");
    EXPECT_EQ(parse_error(ascii("element vertex 3000000000\nproperty float x\nproperty float "
                                "y\nproperty float z\n" +
                                    kFaceList,
                                "")),
              "\"x.ply\": element \"vertex\" (header line 3): 3000000000 vertices are more than an "
              "int indexes");
}

TEST(PlyMeshErrors, AsciiValues) {
    EXPECT_EQ(parse_error(ascii(kVertexXyz + kFaceList, "0 0 0\n1 abc 0\n0 1 0\n3 0 1 2\n")),
              "\"x.ply\": element \"vertex\" 1, property \"y\" (line 11): \"abc\" is not a valid "
              "float");
    EXPECT_EQ(parse_error(ascii(kVertexXyz + kFaceList, kTriangle + "3 0 1.5 2\n")),
              "\"x.ply\": element \"face\" 0, property \"vertex_indices\" (line 13): \"1.5\" is "
              "not a valid int");
    EXPECT_EQ(parse_error(ascii(kVertexXyz + kFaceList, kTriangle + "300 0 1 2\n")),
              "\"x.ply\": element \"face\" 0, property \"vertex_indices\" (line 13): value 300 "
              "does not fit the type uchar");
    EXPECT_EQ(parse_error(ascii(kVertexXyz + kFaceList, kTriangle + "3 0 1\n")),
              "\"x.ply\": element \"face\" 0, property \"vertex_indices\" (line 13): the file ends "
              "here (truncated data)");
    EXPECT_EQ(parse_error(ascii(kVertexXyz + kFaceList, kTriangle + "3 0 1 9\n")),
              "\"x.ply\": element \"face\" 0 (line 13): vertex index 9 out of range (the file has "
              "3 vertices)");
    EXPECT_EQ(
        parse_error(ascii(kVertexXyz + "element face 1\nproperty list char int vertex_indices\n",
                          kTriangle + "-2 0 1\n")),
        "\"x.ply\": element \"face\" 0, property \"vertex_indices\" (line 13): list count -2 "
        "is negative");
    // Fewer values than the header's counts need: refused before anything is allocated.
    EXPECT_EQ(
        parse_error(ascii(kVertexXyz + kFaceList, "0 0 0\n")),
        "\"x.ply\": element \"vertex\" (header line 3): 3 entries of at least 6 bytes each do "
        "not fit in the 6 bytes of data left (truncated file, or a wrong count)");
}

TEST(PlyMeshErrors, BinaryFaces) {
    for (Enc enc : {Enc::kLittle, Enc::kBig}) {
        SCOPED_TRACE(enc_name(enc));
        EXPECT_EQ(parse_ply(binary_tri(enc, "uchar", 3, "int", {0, 1, 2}), "x.ply").indices,
                  (std::vector<int>{0, 1, 2}));
        EXPECT_EQ(parse_error(binary_tri(enc, "uchar", 3, "int", {0, 99, 2})),
                  "\"x.ply\": element \"face\" 0: vertex index 99 out of range (the file has 3 "
                  "vertices)");
        EXPECT_EQ(parse_error(binary_tri(enc, "uchar", 3, "int", {0, -1, 2})),
                  "\"x.ply\": element \"face\" 0: vertex index -1 out of range (the file has 3 "
                  "vertices)");
        EXPECT_EQ(parse_error(binary_tri(enc, "uint", 3, "uint", {0, 4294967295.0, 2})),
                  "\"x.ply\": element \"face\" 0: vertex index 4294967295 out of range (the file "
                  "has 3 vertices)");
        EXPECT_EQ(parse_error(binary_tri(enc, "char", -1, "int", {})),
                  "\"x.ply\": element \"face\" 0, property \"vertex_indices\": list count -1 is "
                  "negative");
        EXPECT_EQ(parse_error(binary_tri(enc, "int", -2147483648.0, "int", {})),
                  "\"x.ply\": element \"face\" 0, property \"vertex_indices\": list count "
                  "-2147483648 is negative");
        EXPECT_EQ(parse_error(binary_tri(enc, "uchar", 2, "int", {0, 1})),
                  "\"x.ply\": element \"face\" 0: a face of 2 vertices (only triangles and quads "
                  "are supported; pbrt-v4 skips such faces)");
        EXPECT_EQ(parse_error(binary_tri(enc, "uint", 4294967295.0, "int", {})),
                  "\"x.ply\": element \"face\" 0: a face of 4294967295 vertices (only triangles "
                  "and quads are supported; pbrt-v4 skips such faces)");
        EXPECT_EQ(parse_error(binary_tri(enc, "uchar", 3, "int", {0, 1})),
                  "\"x.ply\": element \"face\" 0, property \"vertex_indices\": the file ends here "
                  "(truncated data)");
    }
}

TEST(PlyMeshErrors, TruncatedAndBogusCounts) {
    const TestMesh m;
    for (Enc enc : {Enc::kLittle, Enc::kBig}) {
        SCOPED_TRACE(enc_name(enc));
        MeshOptions o;
        o.enc = enc;
        o.extras = true;
        const std::string f = mesh_ply(m, o);
        ASSERT_NO_THROW(parse_ply(f, "x.ply"));
        // Every cut inside the data is an error naming an element; never a crash.
        const size_t data = f.find("end_header\n") + 11;
        for (size_t cut = data; cut < f.size(); ++cut) {
            const std::string msg = parse_error(f.substr(0, cut));
            EXPECT_NE(msg.find("\"x.ply\": element \""), std::string::npos) << cut << ": " << msg;
            EXPECT_NE(msg.find("truncated"), std::string::npos) << cut << ": " << msg;
        }
        // The reader reads even the last element the mesh does not need.
        EXPECT_NE(parse_error(f.substr(0, f.size() - 1)).find("element \"trailer\" 0"),
                  std::string::npos);
        // A fixed-size element: the cut is found before allocating, naming the counts.
        MeshOptions plain;
        plain.enc = enc;
        plain.normals = plain.uv = false;
        const std::string g = mesh_ply(m, plain);
        const size_t gdata = g.find("end_header\n") + 11;
        EXPECT_EQ(
            parse_error(g.substr(0, gdata + 12 * 6 - 1)),
            "\"x.ply\": element \"vertex\" (header line 3): 6 entries of at least 12 bytes "
            "each do not fit in the 71 bytes of data left (truncated file, or a wrong count)");
    }
    // Counts no file of this size can hold: refused from the header, nothing allocated.
    std::string huge = ascii(kVertexXyz + kFaceList, kTriangle + "3 0 1 2\n");
    huge.replace(huge.find("element face 1"), 14, "element face 2000000000000");
    EXPECT_EQ(parse_error(huge),
              "\"x.ply\": element \"face\" (header line 7): 2000000000000 entries of at least 2 "
              "bytes each do not fit in the 9 bytes of data left (truncated file, or a wrong "
              "count)");
    std::string huge_vertices = ascii(kVertexXyz + kFaceList, kTriangle + "3 0 1 2\n");
    huge_vertices.replace(huge_vertices.find("element vertex 3"), 16, "element vertex 2000000000");
    EXPECT_NE(parse_error(huge_vertices).find("2000000000 entries"), std::string::npos);
    // A binary unknown list with an absurd count: skipped only as far as the file goes.
    std::vector<Elem> e;
    e.push_back({"vertex",
                 3,
                 {{"float", "x", [](size_t) { return 0.0; }, "", {}},
                  {"float", "y", [](size_t) { return 0.0; }, "", {}},
                  {"float", "z", [](size_t) { return 0.0; }, "", {}},
                  {"double", "junk", {}, "uint", [](size_t) { return std::vector<double>{}; }}}});
    e.push_back({"face", 1, {{"int", "vertex_indices", {}, "uchar", [](size_t) {
                                  return std::vector<double>{0, 1, 2};
                              }}}});
    std::string bogus = write_ply(e, Enc::kLittle);
    const size_t first_count = bogus.find("end_header\n") + 11 + 12;
    const uint32_t big = 0xffffffffu;
    std::memcpy(&bogus[first_count], &big, 4);
    EXPECT_EQ(parse_error(bogus),
              "\"x.ply\": element \"vertex\" 0, property \"junk\": the file ends here (truncated "
              "data)");
}

// --- The plymesh directive ---------------------------------------------------------------------

TEST(PlyMeshDirective, FilenameIsRelativeToTheSceneFile) {
    ParamDict params({string_param("filename", "quad_ascii.ply", kData + "scene.pbrt")},
                     "Shape \"plymesh\"");
    const MeshData m = load_plymesh(params, FileLoc{kData + "scene.pbrt", 3, 1});
    EXPECT_EQ(m.p.size(), 5u);
    EXPECT_EQ(m.indices.size(), 3u);
    EXPECT_EQ(m.quads.size(), 4u);
    EXPECT_TRUE(params.unused().empty());
}

TEST(PlyMeshDirective, MissingFileIsSceneErrorAtTheDirective) {
    ParamDict params({string_param("filename", "nope.ply", "/some/dir/scene.pbrt")},
                     "Shape \"plymesh\"");
    try {
        load_plymesh(params, FileLoc{"/some/dir/scene.pbrt", 12, 1});
        FAIL() << "no error";
    } catch (const SceneError& e) {
        EXPECT_EQ(e.loc().line, 12);
        const std::string msg = e.what();
        EXPECT_NE(msg.find("\"/some/dir/nope.ply\": no such file"), std::string::npos) << msg;
        EXPECT_NE(msg.find("Shape \"plymesh\""), std::string::npos) << msg;
    }
}

TEST(PlyMeshDirective, MalformedFileIsSceneErrorNamingTheEntry) {
    TempDir dir;
    dir.write("bad.ply", ascii(kVertexXyz + kFaceList, kTriangle + "3 0 1 9\n"));
    const std::string e = scene_build_error("Shape \"plymesh\" \"string filename\" \"" +
                                            (dir.path / "bad.ply").string() + "\"");
    EXPECT_NE(e.find("t.pbrt:2:1"), std::string::npos) << e;
    EXPECT_NE(e.find("Shape \"plymesh\""), std::string::npos) << e;
    EXPECT_NE(e.find("bad.ply\": element \"face\" 0 (line 13): vertex index 9 out of range"),
              std::string::npos)
        << e;
}

TEST(PlyMeshDirective, MissingFilenameIsAnError) {
    ParamDict params({}, "Shape \"plymesh\"");
    try {
        load_plymesh(params, FileLoc{"s.pbrt", 2, 1});
        FAIL() << "no error";
    } catch (const SceneError& e) {
        EXPECT_NE(std::string(e.what()).find("string filename"), std::string::npos) << e.what();
    }
}

TEST(PlyMeshDirective, DisplacementIsRejected) {
    Param d;
    d.type = d.declared_type = "texture";
    d.name = "displacement";
    d.strings = {"bumps"};
    d.loc = {"s.pbrt", 4, 9};
    ParamDict params({string_param("filename", "quad_ascii.ply", kData + "s.pbrt"), d},
                     "Shape \"plymesh\"");
    try {
        load_plymesh(params, FileLoc{"s.pbrt", 4, 1});
        FAIL() << "no error";
    } catch (const SceneError& e) {
        EXPECT_EQ(e.loc().column, 9);
        EXPECT_NE(std::string(e.what()).find("texture displacement"), std::string::npos)
            << e.what();
    }
}

// --- Quads render as the equivalent bilinearmesh ------------------------------------------------

namespace {

/// A bent grid of 3×3 vertices: 2 quads (non-planar) and 2 triangles, with N and uv.
struct Grid {
    TestMesh m;
    Grid() {
        m.p.clear();
        m.n.clear();
        m.uv.clear();
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 3; ++i) {
                const float x = float(i) - 1, y = float(j) - 1;
                m.p.push_back({x, y, 0.3f * x * y + 0.1f * float(i == 1 && j == 1)});
                const Vec3f n = normalize(Vec3f{-0.3f * y, -0.3f * x, 1});
                m.n.push_back(n);
                m.uv.push_back({0.5f * float(i), 0.5f * float(j)});
            }
        m.faces = {{0, 1, 4, 3}, {1, 2, 4}, {2, 5, 4}, {3, 4, 7, 6}, {4, 5, 8, 7}};
        m.face_indices = {0, 1, 2, 3, 4};
    }
    /// The vertex parameters P, N and uv of "trianglemesh" and "bilinearmesh".
    std::string vertices() const {
        std::string P, N, uv;
        char buf[128];
        for (size_t i = 0; i < m.p.size(); ++i) {
            std::snprintf(buf, sizeof buf, " %.9g %.9g %.9g", double(m.p[i].x), double(m.p[i].y),
                          double(m.p[i].z));
            P += buf;
            std::snprintf(buf, sizeof buf, " %.9g %.9g %.9g", double(m.n[i].x), double(m.n[i].y),
                          double(m.n[i].z));
            N += buf;
            std::snprintf(buf, sizeof buf, " %.9g %.9g", double(m.uv[i].x), double(m.uv[i].y));
            uv += buf;
        }
        return "\"point3 P\" [" + P + "] \"normal N\" [" + N + "] \"point2 uv\" [" + uv + "]";
    }
    /// A "trianglemesh" of the triangles and a "bilinearmesh" of the quads: the same faces.
    std::string shapes() const {
        std::string tri, quad;
        for (const auto& f : m.faces) {
            if (f.size() == 3)
                tri += " " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " +
                       std::to_string(f[2]);
            else  // pbrt's corner order for the face a b c d: a b d c
                quad += " " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " +
                        std::to_string(f[3]) + " " + std::to_string(f[2]);
        }
        return "Shape \"trianglemesh\" \"integer indices\" [" + tri + "] " + vertices() +
               "\nShape \"bilinearmesh\" \"integer indices\" [" + quad + "] " + vertices() + "\n";
    }
};

std::string scene_text(const std::string& lit_shapes, const std::string& emitter_shapes) {
    return "LookAt 0.3 -0.8 4  0 0 0  0 1 0\n"
           "Camera \"perspective\" \"float fov\" [45]\n"
           "Sampler \"independent\" \"integer pixelsamples\" [4]\n"
           "WorldBegin\n"
           "LightSource \"distant\" \"point3 from\" [1 -1 3] \"point3 to\" [0 0 0] \"rgb L\" [1 1 "
           "1]\n"
           "Texture \"checks\" \"spectrum\" \"checkerboard\" \"float uscale\" [4] \"float vscale\" "
           "[4]"
           " \"rgb tex1\" [0.8 0.2 0.1] \"rgb tex2\" [0.1 0.3 0.8]\n"
           "AttributeBegin\n"
           "Material \"diffuse\" \"texture reflectance\" \"checks\"\n" +
           lit_shapes +
           "AttributeEnd\n"
           "AttributeBegin\n"
           "Translate 0 0 1.5\nRotate 180 1 0 0\nScale 0.4 0.4 0.4\n"
           "AreaLightSource \"diffuse\" \"rgb L\" [1 1 1] \"float power\" [6]\n"
           "Material \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]\n" +
           emitter_shapes + "AttributeEnd\n";
}

/// The pixel values of `scene_path` rendered in-process as `tessera render` resolves it (4 spp,
/// 24×24, one thread), without the CLI's registry, control socket and signal handlers.
std::vector<double> render(const std::string& scene_path) {
    RenderCommandOptions o;
    o.scene = scene_path;
    o.spp = 4;
    o.seed = 7;
    o.threads = 1;
    o.resolution = "24x24";
    o.spectrum = "s8v";
    const std::unique_ptr<RenderJob> job = make_render_job(o);
    Film film(job->layout, job->width, job->height, job->region);
    SamplerOptions so;
    so.threads = 1;
    so.sample_begin = job->sample_begin;
    so.sample_end = job->sample_end;
    ImageSampler sampler;
    sampler.run(*job->source, *job->splatter, film, so);
    const int nc = job->layout.value_channels();
    std::vector<double> px;
    std::vector<double> v(static_cast<size_t>(nc));
    const IntRect& r = film.region();
    for (int y = r.y0; y < r.y1; ++y)
        for (int x = r.x0; x < r.x1; ++x) {
            film.pixel_values(x, y, v.data());
            px.insert(px.end(), v.begin(), v.end());
        }
    return px;
}

}  // namespace

TEST(PlyMeshScene, QuadsRenderAsTheEquivalentBilinearMesh) {
    TempDir dir;
    const Grid g;
    MeshOptions o;
    o.enc = Enc::kBig;
    o.extras = true;
    dir.write("grid.ply", mesh_ply(g.m, o));
    const std::string ply = "Shape \"plymesh\" \"string filename\" \"grid.ply\"\n";
    dir.write("ply.pbrt", scene_text(ply, ply));
    dir.write("bilinear.pbrt", scene_text(g.shapes(), g.shapes()));
    // The quads split into triangles: another picture (the patches are not planar).
    MeshData split = parse_ply(mesh_ply(g.m, o), "grid.ply");
    triangulate_quads(split);
    std::string idx;
    for (int i : split.indices) idx += " " + std::to_string(i);
    const std::string tris =
        "Shape \"trianglemesh\" \"integer indices\" [" + idx + "] " + g.vertices() + "\n";
    dir.write("triangles.pbrt", scene_text(tris, tris));

    const std::vector<double> a = render((dir.path / "ply.pbrt").string());
    const std::vector<double> b = render((dir.path / "bilinear.pbrt").string());
    const std::vector<double> c = render((dir.path / "triangles.pbrt").string());
    ASSERT_EQ(a.size(), b.size());
    ASSERT_EQ(a.size(), c.size());
    ASSERT_FALSE(a.empty());
    size_t differ = 0, lit = 0, differ_tri = 0;
    for (size_t i = 0; i < a.size(); ++i) {
        differ += a[i] != b[i];
        differ_tri += a[i] != c[i];
        lit += a[i] > 0;
    }
    EXPECT_EQ(differ, 0u) << "of " << a.size() << " values";
    EXPECT_GT(lit, a.size() / 4);  // the mesh and the emitter fill the picture
    EXPECT_GT(differ_tri, 0u);     // the comparison can tell patches from triangles
}

TEST(PlyMeshScene, AreaLightsCoverTrianglesAndPatchesAndInstancesWork) {
    TempDir dir;
    const Grid g;
    dir.write("grid.ply", mesh_ply(g.m, MeshOptions{}));
    const auto lights = [&](const std::string& world) {
        const std::string f = dir.write("s.pbrt", "Camera \"perspective\"\nWorldBegin\n" + world);
        SceneDesc d = parse_scene_file(f, {[](const std::string&) {}});
        BuildOptions bo;
        bo.warnings = [](const std::string&) {};
        BuiltScene b = build_scene(d, bo);
        finish_scene(b, 8, 8);
        Ray r;
        r.o = {-0.5f, -0.5f, 3};  // the middle of quad 0
        r.d = {0, 0, -1};
        SurfaceHit h;
        EXPECT_TRUE(b.scene->intersect(r, h)) << world;
        return b.scene->light_count();
    };
    const std::string ply = "Shape \"plymesh\" \"string filename\" \"grid.ply\"\n";
    EXPECT_EQ(lights("AreaLightSource \"diffuse\" \"rgb L\" [1 1 1]\n" + ply), 5u);  // 2 + 3
    EXPECT_EQ(lights("AreaLightSource \"diffuse\" \"rgb L\" [1 1 1]\n" + g.shapes()), 5u);
    EXPECT_EQ(lights(ply), 0u);
    EXPECT_EQ(lights("ObjectBegin \"g\"\n" + ply + "ObjectEnd\nObjectInstance \"g\"\n"), 0u);
    // A file of quads only.
    TestMesh q = g.m;
    q.faces = {{0, 1, 4, 3}, {3, 4, 7, 6}};
    q.face_indices = {0, 1};
    dir.write("grid.ply", mesh_ply(q, MeshOptions{}));
    EXPECT_EQ(lights("AreaLightSource \"diffuse\" \"rgb L\" [1 1 1]\n" + ply), 2u);
    EXPECT_EQ(lights("ObjectBegin \"g\"\n" + ply + "ObjectEnd\nObjectInstance \"g\"\n"), 0u);
}
