#include "input/solid.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "check/crossing_pairs.h"
#include "parallel.h"

namespace meshoffset {
namespace {

// The winding number is read this far in front of and behind a face's centroid, as a fraction
// of the face's longest edge: close enough that no other sheet of the mesh lies in between.
constexpr double kProbeOfEdge = 1e-4;

OnBoundary worst(OnBoundary a, OnBoundary b)
{
    if (a == b || b == OnBoundary::yes) return a;
    return a == OnBoundary::yes ? b : OnBoundary::unsure;
}

} // namespace

Solid::Solid(const Mesh& mesh, const MeshTopology& topo, const SolidOptions& o)
    : winding_(mesh), complement_(o.complement)
{
    const size_t nf = mesh.triangles.size();
    face_.assign(nf, OnBoundary::yes);
    parallel_for(nf, [&](size_t b, size_t e) {
        for (size_t f = b; f < e; ++f) {
            const auto& t = mesh.triangles[f];
            const glm::dvec3 a = mesh.positions[t[0]], bb = mesh.positions[t[1]], c = mesh.positions[t[2]];
            const glm::dvec3 n = glm::cross(bb - a, c - a);
            const double len = glm::length(n);
            if (!(len > 0)) { // no side to look from: its edges and vertices decide
                face_[f] = OnBoundary::unsure;
                continue;
            }
            const double h = kProbeOfEdge * std::max({glm::length(bb - a), glm::length(c - bb), glm::length(a - c)});
            const glm::dvec3 centre = (a + bb + c) / 3.0, step = (h / len) * n;
            // Off the boundary only where the solid lies in front: a face with the outside on
            // both sides (a thickened sheet's two-sided surface, a loose fin) is offset as part
            // of what is offset, the solid together with the surface itself.
            face_[f] = inside(centre + step) ? OnBoundary::no : OnBoundary::yes;
        }
    }, 64);
    for (const auto& [i, j] : crossing_pairs(mesh)) face_[i] = face_[j] = OnBoundary::unsure;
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
    vertex_.assign(mesh.positions.size(), OnBoundary::yes);
    for (uint32_t f = 0; f < nf; ++f)
        for (int k = 0; k < 3; ++k) {
            const uint32_t v = mesh.triangles[f][k];
            vertex_[v] = worst(vertex_[v], face_[f]);
            const uint32_t e = topo.face_edges[f][k];
            vertex_[v] = worst(vertex_[v], e == kNone ? OnBoundary::unsure : edge_[e]);
        }
}

bool Solid::inside(const glm::dvec3& p) const
{
    const double w = winding_(p);
    return complement_ ? w > -0.5 : w >= 0.5;
}

OnBoundary Solid::sheet(SheetRef ref) const
{
    switch (ref.kind) {
    case SheetKind::plane: return face_[ref.entity];
    case SheetKind::cylinder: return edge_[ref.entity];
    case SheetKind::sphere: return vertex_[ref.entity];
    }
    return OnBoundary::unsure;
}

size_t keep_outside(const Solid& solid, const std::vector<glm::dvec3>& position, const std::vector<SheetRef>& sheet,
                    std::vector<uint8_t>& valid, const std::vector<uint8_t>* closer)
{
    if (solid.trivial() && !closer) return 0;
    std::vector<uint8_t> cleared(valid.size(), 0);
    parallel_for(valid.size(), [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
            if (!valid[i]) continue;
            OnBoundary s = solid.sheet(sheet[i]);
            if (s == OnBoundary::yes && closer && (*closer)[i]) s = OnBoundary::unsure;
            if (s == OnBoundary::no || (s == OnBoundary::unsure && solid.inside(position[i]))) valid[i] = 0, cleared[i] = 1;
        }
    });
    size_t n = 0;
    for (uint8_t c : cleared) n += c;
    return n;
}

} // namespace meshoffset
