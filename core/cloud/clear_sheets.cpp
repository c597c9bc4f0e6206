#include "cloud/clear_sheets.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include "error.h"
#include "parallel.h"

namespace meshoffset {
namespace {

// A face is tried where its sheet holds at least this many dense samples (a test costs about as
// much as trimming a few points), and a part that fails is split while its quarters hold at
// least this many each.
constexpr double kTryPoints = 8;
// Faces flatter than this (the sine squared of their smallest angle, about) are not tried: the
// barycentric coordinates of a point found again from its position lose digits on a sliver.
constexpr double kFlattest = 1e-6;
// Rounding allowance, relative to the coordinates' magnitude: a point's base and the certified
// part's corners are computed by different sums, and a point on a part's edge may be taken for
// its neighbour's.
constexpr double kRoundingOfMagnitude = 1e-9;
// The band along a face's edges left to the trim, in dense spacings: a convex neighbour is at
// sqrt(d^2 + band^2) from the inset's sheet, past d + gather by band^2 / 2d (0.03 t at 2 %).
constexpr double kInsetOfSpacing = 0.5;
// Splits stop here whatever the counts (2^-12 of a face's size).
constexpr int kMaxLevel = 12;

struct Corners {
    glm::dvec2 p[3]; // barycentric (u, v) of the part's corners in its face
};

//! The child of \p c: 0, 1, 2 at its corners, 3 the middle one (turned half round).
Corners child(const Corners& c, int k)
{
    const glm::dvec2 m01 = 0.5 * (c.p[0] + c.p[1]), m12 = 0.5 * (c.p[1] + c.p[2]), m20 = 0.5 * (c.p[2] + c.p[0]);
    switch (k) {
    case 0: return {{c.p[0], m01, m20}};
    case 1: return {{m01, c.p[1], m12}};
    case 2: return {{m20, m12, c.p[2]}};
    default: return {{m12, m20, m01}};
    }
}

} // namespace

bool ClearSheets::contains(const Mesh& mesh, uint32_t face, const glm::dvec3& base) const
{
    if (face >= root.size() || root[face] == kNone) return false;
    const auto& t = mesh.triangles[face];
    const glm::dvec3 a = mesh.positions[t[0]], e1 = mesh.positions[t[1]] - a, e2 = mesh.positions[t[2]] - a, w = base - a;
    const double d00 = glm::dot(e1, e1), d01 = glm::dot(e1, e2), d11 = glm::dot(e2, e2);
    const double d20 = glm::dot(w, e1), d21 = glm::dot(w, e2), den = d00 * d11 - d01 * d01;
    return contains_uv(face, (d11 * d20 - d01 * d21) / den, (d00 * d21 - d01 * d20) / den);
}

bool ClearSheets::contains_uv(uint32_t face, double u0, double v0) const
{
    if (face >= root.size()) return false;
    uint32_t at = root[face];
    if (at == kNone) return false;
    const Inset& in = inset[face];
    // In the inset triangle's own coordinates (its corners I + scale (corner - I)).
    const glm::dvec2 q = in.centre + (glm::dvec2(u0, v0) - in.centre) * in.inverse;
    double u = q.x, v = q.y;
    if (!(u >= 0 && v >= 0 && u + v <= 1)) return false;
    // The same halving as the split: each step exact in binary arithmetic.
    for (;;) {
        const uint32_t n = nodes[at];
        if (n == kNotClear) return false;
        if (n == kClear) return true;
        if (u + v < 0.5) at = n, u = 2 * u, v = 2 * v;
        else if (u >= 0.5) at = n + 1, u = 2 * u - 1, v = 2 * v;
        else if (v >= 0.5) at = n + 2, u = 2 * u, v = 2 * v - 1;
        else at = n + 3, u = 1 - 2 * u, v = 1 - 2 * v;
    }
}

ClearSheets clear_sheets(const Mesh& mesh, const TriangleTree& tree, const ClearSheetOptions& o)
{
    MO_ASSERT(o.distance > 0 && o.normals && o.normals->size() == mesh.triangles.size());
    const size_t nf = mesh.triangles.size();
    double magnitude = o.distance;
    for (const auto& p : mesh.positions) magnitude = std::max({magnitude, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
    // Every radius the trim asks within: d - slack, d + gather, and behind_within's d (1 + 1e-9).
    const double radius = std::max(o.distance + o.gather, o.distance * (1 + 2e-9)) + kRoundingOfMagnitude * magnitude;
    std::vector<std::vector<uint32_t>> own(nf); // each face's nodes, numbered from 0
    std::vector<size_t> tests(nf, 0);
    std::vector<ClearSheets::Inset> insets(nf);
    parallel_for(nf, [&](size_t b, size_t e) {
        for (size_t f = b; f < e; ++f) {
            const auto& t = mesh.triangles[f];
            const glm::dvec3 a = mesh.positions[t[0]], e1 = mesh.positions[t[1]] - a, e2 = mesh.positions[t[2]] - a;
            const double d00 = glm::dot(e1, e1), d01 = glm::dot(e1, e2), d11 = glm::dot(e2, e2);
            const double area = 0.5 * glm::length(glm::cross(e1, e2));
            const double sp = o.face_spacing ? (*o.face_spacing)[f] : o.spacing;
            if (!(area / (sp * sp) >= kTryPoints) || !(d00 * d11 - d01 * d01 > kFlattest * d00 * d11)) continue;
            if (o.within && !o.within->some_clear[f]) continue;
            // A face sampled finer than the rest lies where the offset bends tighter than d: in a
            // concave region whose sheets the trim takes apart (cat_01.stl at 2 %: 42 k tests
            // for 43 k points clear).
            if (sp < o.spacing) continue;
            // The face less a band of kInsetOfSpacing dense spacings along its edges (a
            // neighbour meets its sheet at distance d at the edge), scaled about its incentre.
            const double la = glm::length(e2 - e1), lb = std::sqrt(d11), lc = std::sqrt(d00), perimeter = la + lb + lc;
            const double inradius = 2 * area / perimeter, band = kInsetOfSpacing * sp;
            if (!(inradius > 2 * band)) continue;
            ClearSheets::Inset& in = insets[f];
            in.centre = glm::dvec2(lb, lc) / perimeter, in.scale = 1 - band / inradius, in.inverse = 1 / in.scale;
            const double points = area * in.scale * in.scale / (sp * sp);
            if (!(points >= kTryPoints)) continue;
            const glm::dvec3 lift = o.distance * (*o.normals)[f];
            // Triangles on or behind the face's plane are never nearer than d to its sheet, and
            // their directions there are all within a hair of the face's own: no wall faces
            // them. For the trim the sheet must also lie in front of their own planes (a convex
            // neighbour has the sheet's points near the edge behind it, within d (1 + 1e-9):
            // the trim asks the winding number there); for coarse sampling any will do.
            const double rounding = kRoundingOfMagnitude * magnitude;
            const TriangleTree::Plane3 behind{(*o.normals)[f], glm::dot((*o.normals)[f], a) + rounding,
                                              o.ignore_behind ? -1.0 : rounding};
            std::vector<uint32_t>& nodes = own[f];
            // Depth first; a node's value is written once its test is done.
            auto test = [&](auto&& self, uint32_t at, const Corners& c, double part_points, int level) -> void {
                std::array<glm::dvec3, 3> s;
                for (int k = 0; k < 3; ++k) s[k] = a + c.p[k].x * e1 + c.p[k].y * e2 + lift;
                ++tests[f];
                if (!tree.any_near_triangle(s, radius, uint32_t(f), &behind)) {
                    nodes[at] = ClearSheets::kClear;
                    return;
                }
                if (part_points < 4 * kTryPoints || level >= kMaxLevel) {
                    nodes[at] = ClearSheets::kNotClear;
                    return;
                }
                const uint32_t first = uint32_t(nodes.size());
                nodes[at] = first;
                nodes.resize(nodes.size() + 4, ClearSheets::kNotClear);
                for (int k = 0; k < 4; ++k) self(self, first + uint32_t(k), child(c, k), part_points / 4, level + 1);
            };
            // Node 1 unused: child indices must differ from kClear.
            nodes.assign(2, ClearSheets::kNotClear);
            Corners root;
            for (int k = 0; k < 3; ++k) root.p[k] = in.centre + in.scale * (glm::dvec2(k == 1, k == 2) - in.centre);
            test(test, 0, root, points, 0);
        }
    }, 16);
    ClearSheets out;
    out.root.assign(nf, ClearSheets::kNone);
    out.some_clear.assign(nf, 0);
    out.inset = std::move(insets);
    for (size_t f = 0; f < nf; ++f) {
        out.tests += tests[f];
        if (own[f].empty()) continue;
        ++out.tried_faces;
        const uint32_t base = uint32_t(out.nodes.size());
        out.root[f] = base;
        for (uint32_t n : own[f]) {
            out.nodes.push_back(n > ClearSheets::kClear ? n + base : n);
            out.some_clear[f] |= n == ClearSheets::kClear;
        }
        MO_ASSERT(out.nodes.size() < ClearSheets::kNone);
    }
    return out;
}

} // namespace meshoffset
