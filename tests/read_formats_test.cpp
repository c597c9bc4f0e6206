// The readers against files written by hand, as other programs write them: each must give the
// unit cube (12 triangles, volume 1 after welding), or the message that says what is wrong.

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

#include <gtest/gtest.h>

#include "error.h"
#include "io/read_formats.h"
#include "io/load_mesh.h"
#include "input/validate_mesh.h"

using namespace meshoffset;

namespace {

const double kCube[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
const int kQuads[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};

void expect_unit_cube(Mesh m)
{
    EXPECT_EQ(m.num_triangles(), 12u);
    weld_exact(m);
    const MeshReport r = validate_mesh(m);
    EXPECT_EQ(m.num_vertices(), 8u);
    EXPECT_TRUE(r.closed());
    EXPECT_NEAR(r.signed_volume, 1.0, 1e-12);
}

//! The message of the InputError that parsing throws, prefixed with its exit code.
std::string error_of(const std::string& bytes, const char* format)
{
    try {
        parse_mesh(bytes, format, "f");
    } catch (const InputError& e) {
        return std::to_string(int(e.code())) + " " + e.what();
    }
    return "no error";
}

std::string cube_vertices(const char* extra = "")
{
    std::string s;
    for (const auto& v : kCube)
        s += std::to_string(int(v[0])) + " " + std::to_string(int(v[1])) + " " + std::to_string(int(v[2])) + extra + "\n";
    return s;
}

TEST(ReadOff, CommentsBlankLinesAndFaceColours)
{
    std::string s = "OFF\n# written by a CAD exporter\n\n8 6 0\n# vertices\n" + cube_vertices();
    s += "\n# faces, each with a colour\n";
    for (const auto& q : kQuads)
        s += "4 " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " + std::to_string(q[2]) + " " +
             std::to_string(q[3]) + " 255 0 0\n";
    expect_unit_cube(parse_mesh(s, "off", "f"));
}

TEST(ReadOff, CountsOnTheHeaderLineCrlfAndVertexColours)
{
    std::string s = "COFF 8 12 18\r\n";
    for (const auto& v : kCube) s += std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]) + " 0.5 0.5 0.5 1\r\n";
    for (const auto& q : kQuads)
        for (int k = 1; k < 3; ++k)
            s += "3 " + std::to_string(q[0]) + " " + std::to_string(q[k]) + " " + std::to_string(q[k + 1]) + "\r\n";
    expect_unit_cube(parse_mesh(s, "off", "f"));
}

TEST(ReadOff, HeaderKeywordIsOptional)
{
    std::string s = "8 6 0\n" + cube_vertices();
    for (const auto& q : kQuads)
        s += "4 " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " + std::to_string(q[2]) + " " +
             std::to_string(q[3]) + "\n";
    expect_unit_cube(parse_mesh(s, "off", "f"));
}

TEST(ReadOff, SaysWhatIsWrong)
{
    EXPECT_EQ(error_of("OFF\n8 12 0\n0 0 0\n1 0 0\n", "off"), "4 f: header says 8 vertices, the file holds 2 (truncated)");
    EXPECT_EQ(error_of("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", "off"),
              "4 f: a face refers to vertex 7, the file has 3 vertices");
    EXPECT_EQ(error_of("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n", "off"), "4 f: header says 1 faces, the file holds 0 (truncated)");
    EXPECT_EQ(error_of("4OFF\n", "off"), "4 f: header '4OFF': only 3-D OFF is supported");
    EXPECT_EQ(error_of("OFF BINARY\n", "off"), "4 f: binary OFF is not supported");
    EXPECT_EQ(error_of("OFF\n99999999999999999999 1 0\n", "off"), "4 f: line 2: count '99999999999999999999' is too large");
    // A header claiming a billion vertices is answered from the bytes, not by allocating them.
    EXPECT_EQ(error_of("OFF\n1000000000 1000000000 0\n0 0 0\n", "off"),
              "4 f: header says 1000000000 vertices, the file holds 1 (truncated)");
    EXPECT_EQ(error_of("OFF\n3 1 0\n0 0 nan\n1 0 0\n0 1 0\n3 0 1 2\n", "off"), "5 f has 1 NaN or Inf coordinates");
    EXPECT_EQ(error_of("OFF\n3 1 0\n0 0 1e300\n1 0 0\n0 1 0\n3 0 1 2\n", "off"),
              "5 f: coordinates beyond 1e150 are not supported (found 1e+300)");
}

TEST(ReadObj, GroupsMaterialsSlashesNegativeIndicesAndPolygons)
{
    std::string s = "# exported\nmtllib cube.mtl\no cube\n";
    for (const auto& v : kCube) s += "v " + std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]) + " 1 0 0\n";
    s += "vt 0 0\nvt 1 0\nvn 0 0 1\ng side\nusemtl red\ns off\n";
    int n = 0;
    for (const auto& q : kQuads) {
        s += "f";
        for (int k = 0; k < 4; ++k) {
            // Each face spells its corners another way: i, i/t, i//n, i/t/n, and relative.
            const int i = q[k] + 1;
            const char* spellings[4] = {"", "/1", "//1", "/2/1"};
            const int way = n++ % 5;
            s += ' ';
            s += std::to_string(way < 4 ? i : i - 9); // -1 is the last vertex (8)
            if (way < 4) s += spellings[way];
            if (n == 10) s += " \\\n"; // a face continued on the next line
        }
        s += "\n";
    }
    expect_unit_cube(parse_mesh(s, "obj", "f"));
}

TEST(ReadObj, SaysWhatIsWrong)
{
    EXPECT_EQ(error_of("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n", "obj"), "4 f: line 4: face index 0 (OBJ counts vertices from 1)");
    EXPECT_EQ(error_of("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "obj"), "4 f: a face refers to vertex 9, the file has 3 vertices");
    EXPECT_EQ(error_of("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n", "obj"),
              "4 f: line 4: relative face index '-4' reaches before the first vertex");
    EXPECT_EQ(error_of("v 0 0\n", "obj"), "4 f: line 1: 'v' needs three coordinates");
    EXPECT_EQ(error_of("v 0 0 0\n", "obj"), "4 f: no triangles");
}

//! Binary STL with the given header text; the triangle count as given.
std::string binary_stl(const std::string& header, uint32_t claimed, int triangles)
{
    std::string s = header;
    s.resize(80, ' ');
    char n[4];
    std::memcpy(n, &claimed, 4);
    s.append(n, 4);
    for (int t = 0; t < triangles; ++t) {
        const auto& q = kQuads[(t / 2) % 6];
        const int c[3] = {q[0], q[1 + t % 2], q[2 + t % 2]};
        float f[12] = {0, 0, 0};
        for (int k = 0; k < 3; ++k)
            for (int a = 0; a < 3; ++a) f[3 + 3 * k + a] = float(kCube[c[k]][a]);
        s.append(reinterpret_cast<const char*>(f), 48);
        s.append(2, '\0');
    }
    return s;
}

TEST(ReadStl, BinaryWhoseHeaderBeginsWithSolid)
{
    static_assert(std::endian::native == std::endian::little, "the test writes little-endian STL");
    expect_unit_cube(parse_mesh(binary_stl("solid exported by a CAD program", 12, 12), "stl", "f"));
}

TEST(ReadStl, AsciiWithNamesAndSeveralSolids)
{
    std::string s;
    for (int half = 0; half < 2; ++half) {
        s += "solid part number " + std::to_string(half) + "\n";
        for (int t = 6 * half; t < 6 * half + 6; ++t) {
            const auto& q = kQuads[t / 2];
            const int c[3] = {q[0], q[1 + t % 2], q[2 + t % 2]};
            s += "  FACET NORMAL 0 0 nan\n    outer loop\n";
            for (const int k : c) s += "      vertex " + std::to_string(kCube[k][0]) + " " + std::to_string(kCube[k][1]) + " " +
                                       std::to_string(kCube[k][2]) + "\n";
            s += "    endloop\n  endfacet\n";
        }
        s += "endsolid part number " + std::to_string(half) + "\n";
    }
    expect_unit_cube(parse_mesh(s, "stl", "f"));
}

TEST(ReadStl, SaysWhatIsWrong)
{
    EXPECT_EQ(error_of(binary_stl("lie", 1000000, 1), "stl"), "4 f: header says 1000000 triangles, the file holds 1 (truncated)");
    EXPECT_EQ(error_of("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n", "stl"),
              "4 f: the file ends inside the facet that begins on line 2 (truncated)");
    EXPECT_EQ(error_of("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 zero 0\n", "stl"),
              "4 f: line 4: a vertex needs three numbers, found 'zero'");
    EXPECT_EQ(error_of("solid x\nendsolid x\n", "stl"), "4 f: no triangles");
    EXPECT_EQ(error_of("short", "stl"), "4 f: shorter than the 84-byte header of a binary STL, and not ASCII STL");
    std::string huge = binary_stl("", 12, 12);
    const float big = 1e30f;
    std::memcpy(huge.data() + 84 + 12, &big, 4);
    EXPECT_EQ(error_of(huge, "stl"), "no error") << "1e30 is large but supported";
}

//! A PLY cube in the given encoding, with colours, a texture-coordinate list per face and an
//! extra element, as MeshLab and Blender write them.
std::string ply_cube(const char* format, bool swap)
{
    std::string s = std::string("ply\nformat ") + format + " 1.0\ncomment made by hand\nobj_info test\n"
                    "element vertex 8\nproperty double x\nproperty float y\nproperty int z\n"
                    "property uchar red\nproperty uchar green\nproperty uchar blue\n"
                    "element face 6\nproperty list uchar int vertex_indices\nproperty list uchar float texcoord\n"
                    "property uchar red\nelement material 1\nproperty float shine\nend_header\n";
    const bool ascii = std::string(format) == "ascii";
    auto put = [&](auto v) {
        if (ascii) {
            s += std::to_string(v) + " ";
            return;
        }
        char b[sizeof v];
        std::memcpy(b, &v, sizeof v);
        if (swap) std::reverse(b, b + sizeof v);
        s.append(b, sizeof v);
    };
    for (const auto& v : kCube) {
        put(double(v[0]));
        put(float(v[1]));
        put(int32_t(v[2]));
        put(uint8_t(200));
        put(uint8_t(100));
        put(uint8_t(0));
        if (ascii) s += "\n";
    }
    for (const auto& q : kQuads) {
        put(uint8_t(4));
        for (const int i : q) put(int32_t(i));
        put(uint8_t(8));
        for (int k = 0; k < 8; ++k) put(float(k) / 8);
        put(uint8_t(7));
        if (ascii) s += "\n";
    }
    put(float(0.5));
    return s;
}

TEST(ReadPly, AsciiAndBothEndiannessesWithListsAndExtraElements)
{
    const bool big_host = std::endian::native == std::endian::big;
    expect_unit_cube(parse_mesh(ply_cube("ascii", false), "ply", "f"));
    expect_unit_cube(parse_mesh(ply_cube("binary_little_endian", big_host), "ply", "f"));
    expect_unit_cube(parse_mesh(ply_cube("binary_big_endian", !big_host), "ply", "f"));
}

TEST(ReadPly, SaysWhatIsWrong)
{
    std::string cube = ply_cube("binary_little_endian", std::endian::native == std::endian::big);
    EXPECT_EQ(error_of(cube.substr(0, cube.size() - 100), "ply"),
              "4 f: header says 6 face elements, the file holds 4 (truncated)");
    EXPECT_EQ(error_of("ply\nformat ascii 1.0\nelement vertex 3\n", "ply"), "4 f: the header has no end_header (truncated)");
    EXPECT_EQ(error_of("ply\nformat ascii 1.0\nelement vertex 1000000000\nproperty float x\nproperty float y\n"
                       "property float z\nend_header\n0 0 0\n",
                       "ply"),
              "4 f: header says 1000000000 vertex elements, the file holds at most 1 (truncated)");
    EXPECT_EQ(error_of("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n", "ply"),
              "4 f: the vertex element has no x, y and z");
    EXPECT_EQ(error_of("solid\n", "ply"), "4 f: does not begin with 'ply'");
}

} // namespace

TEST(WeldExact, MergesEqualPositionsOnlyKeepingTheFirstAndItsNumbering)
{
    // Corners of four triangles, listed apart as STL lists them: equal positions merge (-0 with
    // +0), a position off by one ulp does not, nor do NaN corners; numbering in first use.
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double above = std::nextafter(1.0, 2.0);
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0},        // triangle 0
                   {-0.0, 0, 0}, {0, 1, 0}, {1, 1, 0},     // triangle 1: shares two corners
                   {above, 0, 0}, {1, 1, 0}, {0, 2, 0},    // triangle 2: one ulp from (1, 0, 0)
                   {nan, 0, 0}, {nan, 0, 0}, {5, 5, 5},    // triangle 3: NaN corners stay apart
                   {7, 7, 7}, {7, 7, 7}, {8, 8, 8}};       // triangle 4 collapses: dropped
    for (uint32_t f = 0; f < 5; ++f) m.triangles.push_back({3 * f, 3 * f + 1, 3 * f + 2});
    size_t dropped = 0;
    const size_t merged = weld_exact(m, &dropped);
    EXPECT_EQ(dropped, 1u);
    EXPECT_EQ(merged, 4u); // (-0, 0, 0), the second (0, 1, 0), (1, 1, 0) and (7, 7, 7)
    ASSERT_EQ(m.triangles.size(), 4u);
    EXPECT_EQ(m.triangles[0], (std::array<uint32_t, 3>{0, 1, 2}));
    EXPECT_EQ(m.triangles[1], (std::array<uint32_t, 3>{0, 2, 3}));
    EXPECT_EQ(m.triangles[2], (std::array<uint32_t, 3>{4, 3, 5}));
    EXPECT_EQ(m.triangles[3], (std::array<uint32_t, 3>{6, 7, 8}));
    ASSERT_EQ(m.positions.size(), 9u);
    EXPECT_EQ(std::bit_cast<uint64_t>(m.positions[0].x), std::bit_cast<uint64_t>(0.0)); // the first kept
    EXPECT_EQ(m.positions[4].x, above);
}

