#include "input/solid.h"

#include <algorithm>
#include <cmath>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "check/crossing_pairs.h"
#include "types/topology.h"
#include "parallel.h"

namespace meshoffset {
namespace {

// The winding number is read this far in front of and behind a face's centroid, as a fraction
// of the face's longest edge: close enough that no other sheet of the mesh lies in between.
constexpr double kProbeOfEdge = 1e-4;

// A winding number this far from the threshold is an answer for its neighbours: the fast
// winding number is within 0.04 of the exact one, and the exact one is constant in a ball
// free of M for a closed mesh (and changes little there for a mesh with small cracks).
constexpr double kClearWinding = 0.25;
// Cells of points sharing a winding number: their diagonal this fraction of the clearance.
constexpr double kShareOfClearance = 0.9;

OnBoundary worst(OnBoundary a, OnBoundary b)
{
    if (a == b || b == OnBoundary::yes) return a;
    return a == OnBoundary::yes ? b : OnBoundary::unsure;
}

} // namespace

std::vector<std::pair<uint32_t, uint32_t>> meeting_pairs(const Mesh& mesh)
{
    double longest = 0;
    for (const auto& t : mesh.triangles)
        for (int k = 0; k < 3; ++k) longest = std::max(longest, glm::length(mesh.positions[t[(k + 1) % 3]] - mesh.positions[t[k]]));
    return crossing_or_stacked_pairs(mesh, kProbeOfEdge * longest);
}

namespace {

//! Every edge between exactly two faces that run along it in opposite directions, no face
//! without three distinct corners or without area, and no vertex whose faces form more than
//! one fan: each component is a closed, oriented 2-manifold.
bool closed_and_oriented(const Mesh& mesh, const MeshTopology& topo, const std::vector<uint8_t>& generous)
{
    for (uint8_t g : generous)
        if (g) return false;
    std::vector<int> turn(topo.edges.size(), 0);
    for (size_t f = 0; f < mesh.triangles.size(); ++f) {
        const auto& t = mesh.triangles[f];
        const glm::dvec3 a = mesh.positions[t[0]];
        if (!(glm::length(glm::cross(mesh.positions[t[1]] - a, mesh.positions[t[2]] - a)) > 0)) return false;
        for (int k = 0; k < 3; ++k) {
            const uint32_t e = topo.face_edges[f][k];
            if (e == kNone || topo.edges[e].face_count != 2) return false;
            turn[e] += t[k] == topo.edges[e].v[0] ? 1 : -1;
        }
    }
    for (int x : turn)
        if (x != 0) return false;
    return true;
}

} // namespace

Solid::Solid(const Mesh& mesh, const MeshTopology& topo, const SolidOptions& o) : mesh_(mesh), complement_(o.complement)
{
    const size_t nf = mesh.triangles.size();
    face_.assign(nf, OnBoundary::yes);
    // The winding number is read just in front of a face's centroid and just behind it; none
    // where it has no side.
    auto probes = [&](size_t f, glm::dvec3& front, glm::dvec3& behind) {
        const auto& t = mesh.triangles[f];
        const glm::dvec3 a = mesh.positions[t[0]], bb = mesh.positions[t[1]], c = mesh.positions[t[2]];
        const glm::dvec3 n = glm::cross(bb - a, c - a);
        const double len = glm::length(n);
        if (!(len > 0)) return false;
        const double h = kProbeOfEdge * std::max({glm::length(bb - a), glm::length(c - bb), glm::length(a - c)});
        const glm::dvec3 centre = (a + bb + c) / 3.0, step = (h / len) * n;
        front = centre + step, behind = centre - step;
        return true;
    };
    // Off the boundary where the solid lies in front. A face with the outside on both sides is,
    // offset outward, a thickened sheet's two-sided surface or a loose fin, offset with the
    // solid; offset inward (the complement's outward offset) it is a wall inside the part,
    // where shells overlap or nest, with the part's material on both sides: off the boundary
    // (taken as a fin of the complement, it grew tubes inside the part: two overlapping cubes at
    // -2 % had 1399 boundary edges, a cube nested in a box an extra shell around it).
    // \p behind() gives w behind the face; it is asked only where it decides.
    auto off_boundary = [&](double front, auto behind) { return inside_at(front) || (complement_ && !inside_at(behind())); };
    const std::vector<std::pair<uint32_t, uint32_t>> pairs = meeting_pairs(mesh);
    const std::vector<uint8_t> generous = generous_vertices(mesh, topo);
    if (pairs.empty() && closed_and_oriented(mesh, topo, generous)) {
        // Components that are closed, oriented and cross nothing: just in front of each face
        // the winding number is the component's own (0 in front of an outward surface, -1 in
        // front of an inward one) plus whole turns of the components that hold it, the same
        // all over the component, and one more just behind. One reading a component instead of
        // one a face (the golf-ball stand-in: 60 k readings near the surface, a tenth of its
        // trim stage); a single component needs none, its orientation says which.
        size_t count = 0;
        const std::vector<uint32_t> component = face_components(mesh, count);
        std::vector<uint8_t> off(count, 0), known(count, 0);
        if (count == 1) {
            double volume = 0;
            for (const auto& t : mesh.triangles)
                volume += glm::dot(mesh.positions[t[0]], glm::cross(mesh.positions[t[1]], mesh.positions[t[2]]));
            const double w = volume > 0 ? 0.0 : -1.0;
            if (volume != 0) off[0] = off_boundary(w, [&] { return w + 1; }), known[0] = 1;
        }
        glm::dvec3 front, behind;
        for (size_t f = 0; f < nf; ++f) {
            const uint32_t c = component[f];
            if (!known[c] && probes(f, front, behind)) {
                const double w = winding(front);
                off[c] = off_boundary(w, [&] { return w + 1; }), known[c] = 1;
            }
            face_[f] = off[c] ? OnBoundary::no : OnBoundary::yes;
        }
    } else {
        parallel_for(nf, [&](size_t b, size_t e) {
            glm::dvec3 front, behind;
            for (size_t f = b; f < e; ++f) {
                if (!probes(f, front, behind)) { // its edges and vertices decide
                    face_[f] = OnBoundary::unsure;
                    continue;
                }
                const bool off = off_boundary(winding(front), [&] { return winding(behind); });
                face_[f] = off ? OnBoundary::no : OnBoundary::yes;
            }
        }, 64);
    }
    // A face crossed by another, or lying on another (two parts stacked face to face).
    for (const auto& [i, j] : pairs) face_[i] = face_[j] = OnBoundary::unsure;
    for (OnBoundary s : face_) faces_off += s == OnBoundary::no, faces_crossed += s == OnBoundary::unsure;

    // An edge's cylinder and a vertex's sphere are sure only where every face around is on the
    // boundary, the edge has two of them and the vertex a single fan (anything else gets
    // generous sheets that the winding number trims).
    edge_.assign(topo.edges.size(), OnBoundary::yes);
    for (size_t e = 0; e < topo.edges.size(); ++e) {
        const auto& ed = topo.edges[e];
        if (ed.face_count != 2) edge_[e] = OnBoundary::unsure;
        for (uint32_t k = 0; k < 2 && k < ed.face_count; ++k) edge_[e] = worst(edge_[e], face_[ed.faces[k]]);
    }
    // A whole sphere reaches into the solid wherever its vertex is: ask each point.
    vertex_.assign(mesh.positions.size(), OnBoundary::yes);
    for (size_t v = 0; v < generous.size(); ++v)
        if (generous[v]) vertex_[v] = OnBoundary::unsure;
    for (uint32_t f = 0; f < nf; ++f)
        for (int k = 0; k < 3; ++k) {
            const uint32_t v = mesh.triangles[f][k];
            vertex_[v] = worst(vertex_[v], face_[f]);
            const uint32_t e = topo.face_edges[f][k];
            vertex_[v] = worst(vertex_[v], e == kNone ? OnBoundary::unsure : edge_[e]);
        }
}

double Solid::winding(const glm::dvec3& p) const
{
    std::call_once(made_, [&] { winding_ = std::make_unique<FastWinding>(mesh_); });
    return (*winding_)(p);
}

bool Solid::inside(const glm::dvec3& p) const { return inside_at(winding(p)); }

bool Solid::inside_at(double w) const { return complement_ ? w > threshold() : w >= threshold(); }

OnBoundary Solid::sheet(SheetRef ref) const
{
    switch (ref.kind) {
    case SheetKind::plane: return face_[ref.entity];
    case SheetKind::cylinder: return edge_[ref.entity];
    case SheetKind::sphere: return vertex_[ref.entity];
    }
    return OnBoundary::unsure;
}

Mesh without_walls_inside(Mesh reversed)
{
    std::vector<uint8_t> wall(reversed.triangles.size(), 0);
    size_t walls = 0;
    {
        const MeshTopology topo = build_topology(reversed);
        const Solid solid(reversed, topo, {.complement = true});
        if (solid.faces_off == 0) return reversed;
        for (uint32_t f = 0; f < reversed.triangles.size(); ++f)
            walls += wall[f] = solid.sheet({SheetKind::plane, f}) == OnBoundary::no;
    }
    size_t at = 0;
    for (size_t f = 0; f < reversed.triangles.size(); ++f)
        if (!wall[f]) reversed.triangles[at++] = reversed.triangles[f];
    reversed.triangles.resize(at);
    weld_unreferenced(reversed);
    return reversed;
}

size_t keep_outside(const Solid& solid, const std::vector<glm::dvec3>& position, const std::vector<SheetRef>& sheet,
                    std::vector<uint8_t>& valid, const std::vector<uint8_t>* closer, double clearance)
{
    if (solid.trivial() && !closer) return 0;
    std::vector<uint8_t> cleared(valid.size(), 0);
    // The points to ask; the rest are decided by their sheet.
    std::vector<uint32_t> ask;
    for (size_t i = 0; i < valid.size(); ++i) {
        if (!valid[i]) continue;
        OnBoundary s = solid.sheet(sheet[i]);
        if (s == OnBoundary::yes && closer && (*closer)[i]) s = OnBoundary::unsure;
        if (s == OnBoundary::no) cleared[i] = 1;
        if (s == OnBoundary::unsure) ask.push_back(uint32_t(i));
    }
    // Cells whose diagonal is below the clearance: any two of their points are closer than it.
    std::vector<std::pair<uint64_t, uint64_t>> cells;
    if (clearance > 0 && !ask.empty()) {
        glm::dvec3 lo = position[ask[0]];
        for (uint32_t i : ask) lo = glm::min(lo, position[i]);
        const double cell = kShareOfClearance * clearance / std::sqrt(3.0);
        constexpr int kBits = 21;
        const double limit = double((1 << kBits) - 1);
        cells.reserve(ask.size());
        for (uint32_t i : ask) {
            const glm::dvec3 c = glm::min(glm::floor((position[i] - lo) / cell), glm::dvec3(limit));
            cells.push_back({(uint64_t(c.x) << (2 * kBits)) | (uint64_t(c.y) << kBits) | uint64_t(c.z), i});
        }
        parallel_sort_pairs(cells);
    } else {
        for (size_t k = 0; k < ask.size(); ++k) cells.push_back({k, ask[k]});
    }
    std::vector<size_t> runs;
    for (size_t k = 0; k < cells.size(); ++k)
        if (k == 0 || cells[k].first != cells[k - 1].first) runs.push_back(k);
    runs.push_back(cells.size());
    parallel_for(runs.size() - 1, [&](size_t b, size_t e) {
        for (size_t r = b; r < e; ++r) {
            const auto first = uint32_t(cells[runs[r]].second);
            const double w = solid.winding(position[first]);
            const bool in = solid.inside_at(w);
            cleared[first] = in;
            const bool clear = std::abs(w - solid.threshold()) >= kClearWinding;
            for (size_t k = runs[r] + 1; k < runs[r + 1]; ++k) {
                const auto i = uint32_t(cells[k].second);
                cleared[i] = clear ? in : solid.inside(position[i]);
            }
        }
    }, 16);
    size_t n = 0;
    for (size_t i = 0; i < valid.size(); ++i)
        if (cleared[i]) valid[i] = 0, ++n;
    return n;
}

} // namespace meshoffset
