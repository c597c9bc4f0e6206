#include "local_spacing.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "offset_sheets.h"
#include "spacing.h"

namespace meshoffset {

LocalSpacingResult local_spacing(const Mesh& mesh, const MeshTopology& topo, const LocalSpacingOptions& o)
{
    LocalSpacingResult res;
    res.face.assign(mesh.triangles.size(), o.spacing);
    res.finest = o.spacing;
    const auto normals = face_normals(mesh);
    const auto convex = convex_edges(mesh, topo, normals);
    const double floor = o.min_fraction * o.spacing;
    for (size_t e = 0; e < topo.edges.size(); ++e) {
        const auto& ed = topo.edges[e];
        if (ed.face_count != 2 || convex[e]) continue;
        const uint32_t f0 = ed.faces[0], f1 = ed.faces[1];
        const double cos_theta = std::clamp(glm::dot(normals[f0], normals[f1]), -1.0, 1.0);
        const double theta = std::acos(cos_theta);
        if (theta < kFlatSine) continue; // flat: no curvature
        const glm::dvec3 a = mesh.positions[ed.v[0]], b = mesh.positions[ed.v[1]];
        const double len = glm::length(b - a);
        auto height = [&](uint32_t f) {
            const auto& t = mesh.triangles[f];
            const glm::dvec3 p = mesh.positions[t[0]], q = mesh.positions[t[1]], s = mesh.positions[t[2]];
            return glm::length(glm::cross(q - p, s - p)) / len; // 2 * area / base
        };
        const double radius = 0.5 * (height(f0) + height(f1)) / theta;
        const double bend = radius - o.distance; // the offset's radius there
        if (bend <= 0) continue;                 // collapses into a sharp crease: crease points
        const double want = std::max(floor, kSpacingSafety * std::sqrt(2 * bend * o.tolerance));
        if (want >= o.spacing) continue;
        for (uint32_t f : {f0, f1}) res.face[f] = std::min(res.face[f], want);
    }
    for (double s : res.face) {
        res.refined_faces += s < o.spacing;
        res.finest = std::min(res.finest, s);
    }
    return res;
}

} // namespace meshoffset
