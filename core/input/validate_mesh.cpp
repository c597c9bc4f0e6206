#include "input/validate_mesh.h"

#include <cmath>
#include <numeric>
#include <sstream>

#include <glm/geometric.hpp>


#include <nlohmann/json.hpp>
#include "error.h"
#include "parallel.h"
#include "types/topology.h"

namespace meshoffset {
namespace {

struct UnionFind {
    std::vector<uint32_t> parent;
    explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
    uint32_t find(uint32_t x)
    {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    }
    void unite(uint32_t a, uint32_t b)
    {
        a = find(a), b = find(b);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
};

bool directed(const std::array<uint32_t, 3>& t, uint32_t a, uint32_t b)
{
    for (int i = 0; i < 3; ++i)
        if (t[i] == a && t[(i + 1) % 3] == b) return true;
    return false;
}

} // namespace

void Box::extend(const glm::dvec3& p)
{
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
}

double Box::diagonal() const { return lo.x > hi.x ? 0.0 : glm::length(hi - lo); }

Box bounding_box(const Mesh& mesh)
{
    Box b;
    for (const auto& t : mesh.triangles)
        for (uint32_t v : t) b.extend(mesh.positions[v]);
    return b;
}

void weld_unreferenced(Mesh& mesh)
{
    std::vector<uint32_t> remap(mesh.positions.size(), kNone);
    std::vector<glm::dvec3> pos;
    for (const auto& t : mesh.triangles)
        for (uint32_t v : t)
            if (remap[v] == kNone) remap[v] = 0;
    for (size_t v = 0; v < mesh.positions.size(); ++v)
        if (remap[v] != kNone) {
            remap[v] = uint32_t(pos.size());
            pos.push_back(mesh.positions[v]);
        }
    for (auto& t : mesh.triangles)
        for (auto& v : t) v = remap[v];
    mesh.positions = std::move(pos);
}

MeshReport validate_mesh(const Mesh& mesh)
{
    MeshReport r;
    r.faces = mesh.triangles.size();
    std::vector<uint8_t> used(mesh.positions.size(), 0);
    for (const auto& t : mesh.triangles)
        for (uint32_t v : t) used[v] = 1;
    for (size_t v = 0; v < mesh.positions.size(); ++v) {
        if (!used[v]) {
            ++r.unreferenced_vertices;
            continue;
        }
        ++r.vertices;
        const auto& p = mesh.positions[v];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) ++r.nonfinite_vertices;
    }
    if (r.nonfinite_vertices == 0) r.box = bounding_box(mesh);
    const double diag = r.box.diagonal();

    const MeshTopology topo = build_topology(mesh);
    r.edges = topo.edges.size();
    UnionFind faces(mesh.triangles.size());
    for (const auto& e : topo.edges) {
        if (e.face_count == 1) ++r.boundary_edges;
        if (e.face_count > 2) ++r.nonmanifold_edges;
        if (e.face_count >= 2) faces.unite(e.faces[0], e.faces[1]);
        if (e.face_count == 2) {
            const bool d0 = directed(mesh.triangles[e.faces[0]], e.v[0], e.v[1]);
            const bool d1 = directed(mesh.triangles[e.faces[1]], e.v[0], e.v[1]);
            if (d0 == d1) ++r.inconsistent_edges;
        }
    }
    // Faces of a non-manifold edge beyond the first two still join the component.
    for (uint32_t f = 0; f < mesh.triangles.size(); ++f)
        for (uint32_t e : topo.face_edges[f])
            if (e != kNone) faces.unite(f, topo.edges[e].faces[0]);

    // A vertex is manifold when its faces form a single fan joined through manifold edges.
    std::vector<uint8_t> pinched(mesh.positions.size(), 0);
    parallel_for(mesh.positions.size(), [&](size_t vb, size_t ve) {
        for (size_t v = vb; v < ve; ++v) {
            const uint32_t b = topo.vertex_offsets[v], n = topo.vertex_offsets[v + 1] - b;
            if (n == 0) continue;
            UnionFind fan(n);
            for (uint32_t i = 0; i < n; ++i) {
                const uint32_t f = topo.vertex_faces[b + i];
                for (uint32_t e : topo.face_edges[f]) {
                    if (e == kNone || topo.edges[e].face_count != 2) continue;
                    const auto& ed = topo.edges[e];
                    if (ed.v[0] != v && ed.v[1] != v) continue;
                    const uint32_t g = ed.faces[0] == f ? ed.faces[1] : ed.faces[0];
                    for (uint32_t k = 0; k < n; ++k)
                        if (topo.vertex_faces[b + k] == g) fan.unite(i, k);
                }
            }
            uint32_t roots = 0;
            for (uint32_t i = 0; i < n; ++i) roots += fan.find(i) == i;
            pinched[v] = roots > 1;
        }
    });
    for (uint8_t p : pinched) r.nonmanifold_vertices += p;

    std::vector<long> comp_v, comp_e, comp_f;
    std::vector<uint32_t> comp_id(mesh.triangles.size(), kNone);
    for (uint32_t f = 0; f < mesh.triangles.size(); ++f) {
        const uint32_t root = faces.find(f);
        if (comp_id[root] == kNone) {
            comp_id[root] = static_cast<uint32_t>(comp_v.size());
            comp_v.push_back(0), comp_e.push_back(0), comp_f.push_back(0);
        }
        comp_id[f] = comp_id[root];
        ++comp_f[comp_id[f]];
    }
    r.components = comp_v.size();
    std::vector<uint32_t> vertex_comp(mesh.positions.size(), kNone);
    for (uint32_t f = 0; f < mesh.triangles.size(); ++f)
        for (uint32_t v : mesh.triangles[f]) vertex_comp[v] = comp_id[f];
    for (uint32_t v = 0; v < mesh.positions.size(); ++v)
        if (vertex_comp[v] != kNone) ++comp_v[vertex_comp[v]];
    for (const auto& e : topo.edges) ++comp_e[comp_id[e.faces[0]]];
    r.euler = static_cast<long>(r.vertices) - static_cast<long>(r.edges) + static_cast<long>(r.faces);
    if (r.closed() && r.manifold() && r.oriented()) {
        r.genus = 0;
        for (size_t c = 0; c < comp_v.size(); ++c) r.genus += (2 - (comp_v[c] - comp_e[c] + comp_f[c])) / 2;
    }

    for (const auto& t : mesh.triangles) {
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
            ++r.degenerate_faces;
            continue;
        }
        if (r.nonfinite_vertices) continue;
        const glm::dvec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
        const glm::dvec3 n = glm::cross(b - a, c - a);
        const double area = 0.5 * glm::length(n);
        r.area += area;
        // Volume relative to the box centre keeps cancellation small for parts far from the origin.
        const glm::dvec3 o = r.box.center();
        r.signed_volume += glm::dot(a - o, glm::cross(b - o, c - o)) / 6.0;
        if (area <= kDegenerateArea * diag * diag) ++r.degenerate_faces;
    }
    return r;
}

std::string format_report(const MeshReport& r)
{
    std::ostringstream s;
    s.precision(6);
    s << "vertices:              " << r.vertices;
    if (r.unreferenced_vertices) s << " (+" << r.unreferenced_vertices << " unreferenced)";
    s << "\nfaces:                 " << r.faces << "\nedges:                 " << r.edges;
    if (r.nonfinite_vertices == 0)
        s << "\nbounding box:          [" << r.box.lo.x << ", " << r.box.lo.y << ", " << r.box.lo.z << "] - ["
          << r.box.hi.x << ", " << r.box.hi.y << ", " << r.box.hi.z << "]"
          << "\ndiagonal:              " << r.box.diagonal();
    s << "\nboundary edges:        " << r.boundary_edges << "\nnon-manifold edges:    " << r.nonmanifold_edges
      << "\nnon-manifold vertices: " << r.nonmanifold_vertices
      << "\ninconsistent edges:    " << r.inconsistent_edges << "\ndegenerate faces:      " << r.degenerate_faces
      << "\nnon-finite vertices:   " << r.nonfinite_vertices << "\ncomponents:            " << r.components
      << "\neuler characteristic:  " << r.euler << "\ngenus:                 ";
    if (r.genus >= 0) s << r.genus; else s << "n/a (not a closed oriented manifold)";
    s << "\narea:                  " << r.area << "\nsigned volume:         " << r.signed_volume
      << (r.signed_volume > 0 ? " (outward)" : r.signed_volume < 0 ? " (inverted)" : "")
      << "\nclosed manifold:       " << (r.closed() && r.manifold() && r.oriented() ? "yes" : "no") << "\n";
    return s.str();
}

std::string report_json(const MeshReport& r)
{
    nlohmann::ordered_json j = {{"vertices", r.vertices}, {"unreferenced_vertices", r.unreferenced_vertices},
                                {"faces", r.faces}, {"edges", r.edges}};
    if (r.nonfinite_vertices == 0) {
        j["bbox_min"] = {r.box.lo.x, r.box.lo.y, r.box.lo.z};
        j["bbox_max"] = {r.box.hi.x, r.box.hi.y, r.box.hi.z};
        j["diagonal"] = r.box.diagonal();
    }
    j.update(nlohmann::ordered_json{{"boundary_edges", r.boundary_edges}, {"nonmanifold_edges", r.nonmanifold_edges},
                                    {"nonmanifold_vertices", r.nonmanifold_vertices},
                                    {"inconsistent_edges", r.inconsistent_edges}, {"degenerate_faces", r.degenerate_faces},
                                    {"nonfinite_vertices", r.nonfinite_vertices}, {"components", r.components},
                                    {"euler", r.euler}, {"genus", r.genus}, {"area", r.area},
                                    {"signed_volume", r.signed_volume},
                                    {"closed_manifold", r.closed() && r.manifold() && r.oriented()}});
    return j.dump();
}

namespace {

void require_faces_finite(const MeshReport& r)
{
    if (r.faces == 0) throw InputError(ExitCode::input_corrupt, "mesh has no triangles");
    if (r.nonfinite_vertices)
        throw InputError(ExitCode::input_nonfinite,
                         "mesh has " + std::to_string(r.nonfinite_vertices) + " vertices with NaN or Inf coordinates");
}

void require_oriented_nondegenerate(const MeshReport& r, const std::string& noun)
{
    if (!r.oriented())
        throw InputError(ExitCode::input_topology,
                         noun + " orientation is inconsistent on " + std::to_string(r.inconsistent_edges) + " edges");
    if (r.degenerate_faces)
        throw InputError(ExitCode::input_topology,
                         noun + " has " + std::to_string(r.degenerate_faces) + " degenerate (zero-area) faces");
}

} // namespace

void require_sheet(const MeshReport& r)
{
    require_faces_finite(r);
    if (r.closed()) throw InputError(ExitCode::input_topology, "mesh is closed: offset it with meshoffset offset");
    if (!r.manifold())
        throw InputError(ExitCode::input_topology, "sheet is not a 2-manifold with boundary: " +
                                                       std::to_string(r.nonmanifold_edges) + " non-manifold edges, " +
                                                       std::to_string(r.nonmanifold_vertices) + " non-manifold vertices");
    require_oriented_nondegenerate(r, "sheet");
}

void require_closed_manifold(const MeshReport& r)
{
    require_faces_finite(r);
    if (!r.closed() || !r.manifold())
        throw InputError(ExitCode::input_topology,
                         "mesh is not a closed 2-manifold: " + std::to_string(r.boundary_edges) + " boundary edges, " +
                             std::to_string(r.nonmanifold_edges) + " non-manifold edges, " +
                             std::to_string(r.nonmanifold_vertices) + " non-manifold vertices" +
                             (r.manifold() ? " (an open sheet is thickened by meshoffset thicken)" : ""));
    require_oriented_nondegenerate(r, "mesh");
}

} // namespace meshoffset
