#include "cloud/local_spacing.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "cloud/offset_sheets.h"
#include "cloud/spacing.h"

namespace meshoffset {
namespace {

// An offset region bent to a radius rho lies within 2 rho of whatever spans it (a chord across
// an arc strays at most its radius, a cap across a tube its diameter): at rho <= t/2 it is a
// crease as far as the tolerance goes, and refining its faces only multiplies sheet points
// (golf-ball stand-in: dimples of radius just above d, 58 % of the faces refined to the floor).
constexpr double kNoBendOfTolerance = 0.5;

} // namespace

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
        if (bend <= kNoBendOfTolerance * o.tolerance) continue; // a crease, or as good as one
        const double want = std::max(floor, kSpacingSafety * std::sqrt(2 * bend * o.tolerance));
        if (want >= o.spacing) continue;
        for (uint32_t f : {f0, f1}) res.face[f] = std::min(res.face[f], want);
    }
    res.edge.assign(topo.edges.size(), o.spacing);
    res.vertex.assign(mesh.positions.size(), o.spacing);
    auto mid_normal = [&](uint32_t e) {
        return is_fold(mesh, topo, normals, e) ? fold_outward(mesh, topo, normals, e)
                                               : glm::normalize(normals[topo.edges[e].faces[0]] + normals[topo.edges[e].faces[1]]);
    };
    std::vector<uint32_t> around;
    for (uint32_t v = 0; v < mesh.positions.size(); ++v) {
        around.clear();
        for (uint32_t k = topo.vertex_offsets[v]; k < topo.vertex_offsets[v + 1]; ++k)
            for (uint32_t e : topo.face_edges[topo.vertex_faces[k]]) {
                const auto& ed = topo.edges[e];
                if (convex[e] && (ed.v[0] == v || ed.v[1] == v) &&
                    std::find(around.begin(), around.end(), e) == around.end())
                    around.push_back(e);
            }
        const glm::dvec3 pv = mesh.positions[v];
        for (size_t i = 0; i < around.size(); ++i)
            for (size_t j = i + 1; j < around.size(); ++j) {
                const uint32_t e1 = around[i], e2 = around[j];
                auto other = [&](uint32_t e) { return topo.edges[e].v[0] == v ? topo.edges[e].v[1] : topo.edges[e].v[0]; };
                const glm::dvec3 a = mesh.positions[other(e1)] - pv, b = mesh.positions[other(e2)] - pv;
                const double la = glm::length(a), lb = glm::length(b);
                const glm::dvec3 ua = a / la, ub = b / lb;
                const double turn = std::numbers::pi - std::acos(std::clamp(glm::dot(ua, ub), -1.0, 1.0));
                const glm::dvec3 inside = ua + ub;
                if (turn < kFlatSine || glm::length(inside) < 1e-12) continue;
                // Bending away, the gap between the cylinders is a sphere of radius d: no tighter
                // bend. Bending towards them, the cylinders overlap and hide the sphere there,
                // so only the cylinders are refined.
                if (glm::dot(inside, mid_normal(e1) + mid_normal(e2)) <= 0) continue;
                const double bend = 0.5 * (la + lb) / turn - o.distance;
                if (bend <= kNoBendOfTolerance * o.tolerance) continue;
                const double want = std::max(floor, kSpacingSafety * std::sqrt(2 * bend * o.tolerance));
                if (want >= o.spacing) continue;
                res.edge[e1] = std::min(res.edge[e1], want);
                res.edge[e2] = std::min(res.edge[e2], want);
            }
    }
    for (double s : res.edge) res.finest = std::min(res.finest, s);
    for (double s : res.face) {
        res.refined_faces += s < o.spacing;
        res.finest = std::min(res.finest, s);
    }
    return res;
}

} // namespace meshoffset
