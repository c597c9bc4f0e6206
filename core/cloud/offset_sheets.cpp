// Paper §3 (offset point cloud), §3.1; deviation: a cylinder covers exactly the normal cone of
// its convex edge (the arc between its faces' normals; the arc's ends are those faces' points
// at the edge), a sphere the cone around its vertex's face normals, instead of the paper's
// estimated, wider patches. A wider patch only adds points that the trim removes and that each
// start a crease search for the junction, where the sheets are tangent and there is no crease:
// on a finely tessellated part (golf-ball stand-in) that was 70 % of the sheet points. Where a
// junction is a crease, the searches from the face and cylinder points there into the cylinder
// or sphere find it (trim_points.cpp).
#include "cloud/offset_sheets.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "parallel.h"

namespace meshoffset {
namespace {

uint32_t opposite_vertex(const std::array<uint32_t, 3>& t, uint32_t a, uint32_t b)
{
    for (uint32_t v : t)
        if (v != a && v != b) return v;
    return t[0];
}

void orthonormal_frame(const glm::dvec3& n, glm::dvec3& e1, glm::dvec3& e2)
{
    const glm::dvec3 h = std::abs(n.x) < 0.6 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    e1 = glm::normalize(glm::cross(n, h));
    e2 = glm::cross(n, e1);
}

} // namespace

std::vector<Arc> edge_arcs(const Mesh& mesh, const MeshTopology& topo, const std::vector<glm::dvec3>& normals)
{
    std::vector<uint8_t> convex = convex_edges(mesh, topo, normals);
    std::vector<Arc> arcs(topo.edges.size());
    for (size_t e = 0; e < topo.edges.size(); ++e) {
        const auto& ed = topo.edges[e];
        if (ed.face_count != 2) {
            const glm::dvec3 dir = glm::normalize(mesh.positions[ed.v[1]] - mesh.positions[ed.v[0]]);
            glm::dvec3 u, w;
            orthonormal_frame(dir, u, w);
            arcs[e] = {u, w, 2 * std::numbers::pi};
            continue;
        }
        if (!convex[e]) continue;
        const glm::dvec3 n0 = normals[ed.faces[0]], n1 = normals[ed.faces[1]];
        Arc& arc = arcs[e];
        arc.u = n0;
        // A fold (a thickened sheet's boundary, where the sheet meets its reversed copy) gets
        // the half cylinder from n0 over the edge's outward side to n1 = -n0.
        // (alpha = pi exactly: atan2 of a rounded -0 would give -pi)
        if (is_fold(mesh, topo, normals, uint32_t(e))) {
            arc.w = fold_outward(mesh, topo, normals, uint32_t(e));
            arc.alpha = std::numbers::pi;
        } else {
            arc.w = glm::normalize(n1 - glm::dot(n1, n0) * n0);
            arc.alpha = std::atan2(glm::dot(n1, arc.w), glm::dot(n1, n0));
        }
    }
    return arcs;
}

std::vector<Cap> vertex_caps(const Mesh& mesh, const MeshTopology& topo, const std::vector<glm::dvec3>& normals,
                             const std::vector<Arc>& arcs)
{
    const std::vector<uint8_t> full_vertex = generous_vertices(mesh, topo);
    std::vector<Cap> caps(mesh.positions.size());
    std::vector<uint8_t> convex_vertex(mesh.positions.size(), 0);
    for (size_t e = 0; e < topo.edges.size(); ++e)
        if (arcs[e].alpha > 0) convex_vertex[topo.edges[e].v[0]] = convex_vertex[topo.edges[e].v[1]] = 1;
    for (uint32_t v = 0; v < mesh.positions.size(); ++v) {
        if (!convex_vertex[v] && !full_vertex[v]) continue;
        Cap& cap = caps[v];
        if (full_vertex[v]) {
            cap.axis = glm::dvec3(0, 0, 1), cap.angle = std::numbers::pi, cap.full = true;
            orthonormal_frame(cap.axis, cap.e1, cap.e2);
            continue;
        }
        glm::dvec3 m(0);
        for (uint32_t k = topo.vertex_offsets[v]; k < topo.vertex_offsets[v + 1]; ++k) m += normals[topo.vertex_faces[k]];
        if (glm::length(m) <= 1e-12) {
            // On a fold the faces cancel (a sheet and its reversed copy): the cap looks outward
            // across the sheet's boundary, between its fold edges' outward directions.
            m = glm::dvec3(0);
            for (uint32_t k = topo.vertex_offsets[v]; k < topo.vertex_offsets[v + 1]; ++k)
                for (uint32_t e : topo.face_edges[topo.vertex_faces[k]]) {
                    const auto& ed = topo.edges[e];
                    if ((ed.v[0] == v || ed.v[1] == v) && is_fold(mesh, topo, normals, e)) m += fold_outward(mesh, topo, normals, e);
                }
        }
        cap.axis = glm::length(m) > 1e-12 ? glm::normalize(m) : normals[topo.vertex_faces[topo.vertex_offsets[v]]];
        for (uint32_t k = topo.vertex_offsets[v]; k < topo.vertex_offsets[v + 1]; ++k)
            cap.angle = std::max(cap.angle, std::acos(std::clamp(glm::dot(cap.axis, normals[topo.vertex_faces[k]]), -1.0, 1.0)));
        cap.angle = std::max(cap.angle, 1e-12); // > 0 marks a sphere, even where rounding gives 0
        orthonormal_frame(cap.axis, cap.e1, cap.e2);
    }
    return caps;
}

std::vector<glm::dvec3> face_normals(const Mesh& mesh)
{
    std::vector<glm::dvec3> n(mesh.triangles.size());
    for (size_t f = 0; f < n.size(); ++f) {
        const auto& t = mesh.triangles[f];
        const glm::dvec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
        n[f] = glm::normalize(glm::cross(b - a, c - a));
    }
    return n;
}

std::vector<uint8_t> convex_edges(const Mesh& mesh, const MeshTopology& topo, const std::vector<glm::dvec3>& normals)
{
    std::vector<uint8_t> convex(topo.edges.size(), 0);
    for (size_t e = 0; e < topo.edges.size(); ++e) {
        const auto& ed = topo.edges[e];
        if (ed.face_count != 2) continue;
        const glm::dvec3 a = mesh.positions[ed.v[0]];
        const glm::dvec3 c = mesh.positions[opposite_vertex(mesh.triangles[ed.faces[1]], ed.v[0], ed.v[1])];
        const double h = glm::dot(normals[ed.faces[0]], c - a);
        convex[e] = h < -kFlatSine * glm::length(c - a) || is_fold(mesh, topo, normals, uint32_t(e));
    }
    return convex;
}

bool is_fold(const Mesh& mesh, const MeshTopology& topo, const std::vector<glm::dvec3>& normals, uint32_t e)
{
    const auto& ed = topo.edges[e];
    if (ed.face_count != 2) return false;
    const glm::dvec3 c0 = mesh.positions[opposite_vertex(mesh.triangles[ed.faces[0]], ed.v[0], ed.v[1])];
    const glm::dvec3 c1 = mesh.positions[opposite_vertex(mesh.triangles[ed.faces[1]], ed.v[0], ed.v[1])];
    return c0 == c1 && glm::dot(normals[ed.faces[0]], normals[ed.faces[1]]) < -1 + 1e-12;
}

glm::dvec3 fold_outward(const Mesh& mesh, const MeshTopology& topo, const std::vector<glm::dvec3>& normals, uint32_t e)
{
    const auto& ed = topo.edges[e];
    const glm::dvec3 a = mesh.positions[ed.v[0]], b = mesh.positions[ed.v[1]];
    const glm::dvec3 c = mesh.positions[opposite_vertex(mesh.triangles[ed.faces[0]], ed.v[0], ed.v[1])];
    glm::dvec3 w = glm::normalize(glm::cross(b - a, normals[ed.faces[0]]));
    return glm::dot(w, c - a) > 0 ? -w : w;
}

SheetGeometry sheet_geometry(const Mesh& mesh, const MeshTopology& topo)
{
    SheetGeometry g;
    g.normals = face_normals(mesh);
    // Where the surface is not a disk (boundary and non-manifold edges, vertices with several
    // fans) the offset's pieces are not known from the faces around: full cylinders and spheres
    // there (edge_arcs, vertex_caps), and the trim (with the winding-number solid) keeps what
    // is on the offset.
    g.arcs = edge_arcs(mesh, topo, g.normals);
    g.caps = vertex_caps(mesh, topo, g.normals, g.arcs);
    return g;
}

namespace {

//! make_offset_sheets(), or with \p counts_only the counts of sheet_counts() in \p counts.
SheetResult sheets_of(const Mesh& mesh, const MeshTopology& topo, const Samples& samples, const SheetOptions& o,
                      const SheetGeometry* given, std::vector<uint32_t>* counts_only)
{
    const double d = o.distance;
    const double step = o.spacing / d;  // patch angle between samples, radians
    auto edge_step = [&](uint32_t e) { return o.edge_spacing ? std::min(step, (*o.edge_spacing)[e] / d) : step; };
    auto vertex_step = [&](uint32_t v) { return o.vertex_spacing ? std::min(step, (*o.vertex_spacing)[v] / d) : step; };
    const SheetGeometry own = given ? SheetGeometry{} : sheet_geometry(mesh, topo);
    const SheetGeometry& geometry = given ? *given : own;
    const std::vector<glm::dvec3>& normals = geometry.normals;
    const std::vector<Arc>& arcs = geometry.arcs;
    SheetResult res;
    std::vector<uint8_t> convex(topo.edges.size(), 0);
    for (size_t e = 0; e < topo.edges.size(); ++e) {
        convex[e] = arcs[e].alpha > 0;
        res.convex_edges += convex[e];
    }
    const std::vector<Cap>& caps = geometry.caps;
    for (const Cap& cap : caps) res.convex_vertices += cap.angle > 0;

    // Each sample emits its points through `out(base, normal, sheet, repeat)`: once to count, once
    // to write at its own offset, so the parallel result is in sample order at any thread count.
    // All of a sample's points share its base, so two are within o.repeat of its spacing (d
    // times its angle step) where their normals are within o.repeat of its angle step.
    constexpr int kCompared = 32; // the first distinct normals of a sample that later ones are compared with
    auto emit_sample = [&](size_t i, auto&& emit) {
        const glm::dvec3 p = samples.position[i];
        const FeatureRef ft = samples.feature[i];
        const double own_step = ft.kind == FeatureKind::vertex ? vertex_step(ft.entity)
                                : ft.kind == FeatureKind::edge ? edge_step(ft.entity)
                                                               : 0.0;
        const double repeat2 = (o.repeat * own_step) * (o.repeat * own_step);
        glm::dvec3 distinct[kCompared];
        int n_distinct = 0;
        auto out = [&](const glm::dvec3& base, const glm::dvec3& n, SheetRef sh) {
            bool repeat = false;
            for (int k = 0; k < n_distinct && !repeat; ++k) {
                const glm::dvec3 dn = n - distinct[k];
                repeat = glm::dot(dn, dn) < repeat2;
            }
            if (!repeat && n_distinct < kCompared) distinct[n_distinct++] = n;
            emit(base, n, sh, repeat);
        };
        auto arc_at = [&](const glm::dvec3& base, uint32_t e) {
            const Arc& arc = arcs[e];
            const bool full = topo.edges[e].face_count != 2;
            // The ends are the faces' own points at this edge sample, except around a full
            // cylinder (no faces to end on); at least the middle is the cylinder's own, so
            // that every cylinder has samples (the surfel prefilter's premise: it asks only
            // sheets that have a sample near the point it judges).
            const int k = std::max(2, int(std::ceil(arc.alpha / edge_step(e))));
            for (int j = full ? 0 : 1; j < k; ++j) {
                const double phi = arc.alpha * j / k;
                out(base, std::cos(phi) * arc.u + std::sin(phi) * arc.w, SheetRef{SheetKind::cylinder, e});
            }
        };
        switch (ft.kind) {
        case FeatureKind::face: out(p, normals[ft.entity], SheetRef{SheetKind::plane, ft.entity}); break;
        case FeatureKind::edge: {
            const auto& ed = topo.edges[ft.entity];
            for (int k = 0; k < 2 && k < int(ed.face_count); ++k) out(p, normals[ed.faces[k]], SheetRef{SheetKind::plane, ed.faces[k]});
            if (convex[ft.entity]) arc_at(p, ft.entity);
            break;
        }
        case FeatureKind::vertex: {
            const uint32_t v = ft.entity;
            for (uint32_t k = topo.vertex_offsets[v]; k < topo.vertex_offsets[v + 1]; ++k)
                out(p, normals[topo.vertex_faces[k]], SheetRef{SheetKind::plane, topo.vertex_faces[k]});
            if (!(caps[v].angle > 0)) break;
            // Each incident convex edge gets its ring at this end; edges are found through the
            // faces, and each is listed by two of them, so keep the first sighting only.
            std::vector<uint32_t> done;
            for (uint32_t k = topo.vertex_offsets[v]; k < topo.vertex_offsets[v + 1]; ++k)
                for (uint32_t e : topo.face_edges[topo.vertex_faces[k]]) {
                    const auto& ed = topo.edges[e];
                    if (!convex[e] || (ed.v[0] != v && ed.v[1] != v)) continue;
                    if (std::find(done.begin(), done.end(), e) != done.end()) continue;
                    done.push_back(e);
                    arc_at(p, e);
                }
            const Cap& cap = caps[v];
            const double area = 2 * std::numbers::pi * (1 - std::cos(cap.angle)); // on the unit sphere
            const int n = std::max(1, int(std::ceil(area / (vertex_step(v) * vertex_step(v)))));
            const double golden = std::numbers::pi * (3 - std::sqrt(5.0));
            for (int k = 0; k < n; ++k) {
                const double z = 1 - (1 - std::cos(cap.angle)) * (k + 0.5) / n;
                const double rr = std::sqrt(std::max(0.0, 1 - z * z)), a = golden * k;
                out(p, z * cap.axis + rr * (std::cos(a) * cap.e1 + std::sin(a) * cap.e2), SheetRef{SheetKind::sphere, v});
            }
            break;
        }
        }
    };
    const size_t first = std::min(o.first, samples.size());
    const size_t count = std::max(first, std::min(o.last, samples.size())) - first;
    std::vector<size_t> offset(count + 1, 0);
    if (o.counts && !counts_only) {
        for (size_t i = 0; i < count; ++i) offset[i + 1] = (*o.counts)[first + i];
    } else {
        parallel_for(count, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                size_t n = 0;
                emit_sample(first + i, [&](const glm::dvec3&, const glm::dvec3&, SheetRef, bool) { ++n; });
                offset[i + 1] = n;
            }
        });
    }
    if (counts_only) {
        counts_only->resize(count);
        for (size_t i = 0; i < count; ++i) (*counts_only)[i] = uint32_t(offset[i + 1]);
        return res;
    }
    for (size_t i = 0; i < count; ++i) offset[i + 1] += offset[i];
    OffsetCloud& cloud = res.cloud;
    const size_t total = offset.back();
    // Grown one array a task: zero-filling a block's 40 MB is first touches of fresh pages (32 ms
    // of the sample part's sheet stage in a run whose pages came cold from the host).
    parallel_jobs({[&] { cloud.position.resize(total); }, [&] { cloud.base.resize(total); }, [&] { cloud.normal.resize(total); },
                   [&] { cloud.sheet.resize(total); }, [&] { res.repeat.resize(total); }});
    parallel_for(count, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
            size_t at = offset[i];
            emit_sample(first + i, [&](const glm::dvec3& base, const glm::dvec3& n, SheetRef sh, bool repeat) {
                cloud.base[at] = base, cloud.normal[at] = n, cloud.position[at] = base + d * n, cloud.sheet[at] = sh;
                res.repeat[at] = repeat;
                ++at;
            });
        }
    });
    for (const uint8_t r : res.repeat) res.repeats += r;
    for (const SheetRef& sh : cloud.sheet) {
        res.plane_points += sh.kind == SheetKind::plane;
        res.cylinder_points += sh.kind == SheetKind::cylinder;
        res.sphere_points += sh.kind == SheetKind::sphere;
    }
    return res;
}

} // namespace

SheetResult make_offset_sheets(const Mesh& mesh, const MeshTopology& topo, const Samples& samples,
                               const SheetOptions& o, const SheetGeometry* geometry)
{
    return sheets_of(mesh, topo, samples, o, geometry, nullptr);
}

std::vector<uint32_t> sheet_counts(const Mesh& mesh, const MeshTopology& topo, const Samples& samples,
                                   const SheetOptions& o, const SheetGeometry& geometry)
{
    std::vector<uint32_t> counts;
    sheets_of(mesh, topo, samples, o, &geometry, &counts);
    return counts;
}

void drop_points(OffsetCloud& cloud, const std::vector<uint8_t>& drop, ValidMask& mask)
{
    const bool masked = mask.size() == cloud.size();
    size_t at = 0;
    for (size_t i = 0; i < cloud.size(); ++i) {
        if (drop[i]) continue;
        cloud.position[at] = cloud.position[i], cloud.base[at] = cloud.base[i];
        cloud.normal[at] = cloud.normal[i], cloud.sheet[at] = cloud.sheet[i];
        if (masked) mask[at] = mask[i];
        ++at;
    }
    cloud.position.resize(at), cloud.base.resize(at), cloud.normal.resize(at), cloud.sheet.resize(at);
    if (masked) mask.resize(at);
}

} // namespace meshoffset
