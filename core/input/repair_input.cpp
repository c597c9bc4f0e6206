#include "input/repair_input.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <sstream>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "check/crossing_pairs.h"
#include "error.h"
#include "geom/fast_winding.h"
#include "geom/winding.h"
#include "parallel.h"
#include "types/topology.h"
#include "input/validate_mesh.h"

namespace meshoffset {
namespace {

// The winding number read this far in front of and behind a face (of its longest edge).
constexpr double kProbeOfEdge = 1e-4;
// A side whose winding number is within this of an integer is clear.
constexpr double kClearWinding = 0.2;

uint32_t find(std::vector<uint32_t>& parent, uint32_t x)
{
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
}

//! Merge vertices within \p dist of each other (grid of that cell, union-find to the lowest
//! index); faces that collapse are dropped. Returns the count of merged vertices.
size_t weld_within(Mesh& m, double dist, size_t& collapsed)
{
    const size_t n = m.positions.size();
    std::vector<uint32_t> parent(n);
    std::iota(parent.begin(), parent.end(), 0u);
    if (dist > 0) {
        auto key = [&](const glm::dvec3& p, int dx, int dy, int dz) {
            const int64_t x = int64_t(std::floor(p.x / dist)) + dx, y = int64_t(std::floor(p.y / dist)) + dy,
                          z = int64_t(std::floor(p.z / dist)) + dz;
            return (uint64_t(x) * 73856093u) ^ (uint64_t(y) * 19349663u) ^ (uint64_t(z) * 83492791u);
        };
        std::unordered_multimap<uint64_t, uint32_t> cells;
        cells.reserve(n);
        for (uint32_t i = 0; i < n; ++i) cells.emplace(key(m.positions[i], 0, 0, 0), i);
        for (uint32_t i = 0; i < n; ++i)
            for (int dz = -1; dz <= 1; ++dz)
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const auto range = cells.equal_range(key(m.positions[i], dx, dy, dz));
                        for (auto it = range.first; it != range.second; ++it) {
                            const uint32_t j = it->second;
                            if (j <= i || glm::length(m.positions[j] - m.positions[i]) > dist) continue;
                            const uint32_t a = find(parent, i), b = find(parent, j);
                            if (a != b) parent[std::max(a, b)] = std::min(a, b);
                        }
                    }
    }
    size_t merged = 0;
    for (uint32_t i = 0; i < n; ++i) merged += find(parent, i) != i;
    std::vector<std::array<uint32_t, 3>> kept;
    collapsed = 0;
    for (auto t : m.triangles) {
        for (auto& v : t) v = find(parent, v);
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
            ++collapsed;
            continue;
        }
        kept.push_back(t);
    }
    m.triangles = std::move(kept);
    weld_unreferenced(m);
    return merged;
}

//! Faces agreeing with their neighbours across two-face edges (breadth first from the lowest
//! face of each component); returns the faces turned.
size_t orient_components(Mesh& m, std::vector<uint32_t>& component)
{
    const MeshTopology topo = build_topology(m);
    const size_t nf = m.triangles.size();
    component.assign(nf, kNone);
    size_t flipped = 0;
    uint32_t next = 0;
    std::vector<uint32_t> queue;
    auto runs = [](const std::array<uint32_t, 3>& t, uint32_t a, uint32_t b) {
        for (int k = 0; k < 3; ++k)
            if (t[k] == a && t[(k + 1) % 3] == b) return true;
        return false;
    };
    for (uint32_t seed = 0; seed < nf; ++seed) {
        if (component[seed] != kNone) continue;
        component[seed] = next;
        queue.assign(1, seed);
        for (size_t q = 0; q < queue.size(); ++q) {
            const uint32_t f = queue[q];
            for (int k = 0; k < 3; ++k) {
                const uint32_t e = topo.face_edges[f][k];
                if (e == kNone || topo.edges[e].face_count != 2) continue;
                const uint32_t g = topo.edges[e].faces[0] == f ? topo.edges[e].faces[1] : topo.edges[e].faces[0];
                if (component[g] != kNone) continue;
                component[g] = next;
                const uint32_t a = m.triangles[f][k], b = m.triangles[f][(k + 1) % 3];
                if (runs(m.triangles[g], a, b)) { // same direction: g disagrees with f
                    std::swap(m.triangles[g][1], m.triangles[g][2]);
                    ++flipped;
                }
                queue.push_back(g);
            }
        }
        ++next;
    }
    return flipped;
}

//! Closes every loop of boundary edges with a fan around its centroid (a new vertex), facing
//! the way its faces do. Over a hole the winding number's solid has a surface that no face of
//! the mesh offsets; the fan stands in for it, and a crack closes to a sliver. Returns loops.
size_t fill_holes(Mesh& m)
{
    const MeshTopology topo = build_topology(m);
    std::vector<uint32_t> parent(m.positions.size());
    std::iota(parent.begin(), parent.end(), 0u);
    std::vector<std::pair<uint32_t, uint32_t>> open; // boundary half-edges a -> b, as their face runs them
    for (size_t f = 0; f < m.triangles.size(); ++f)
        for (int k = 0; k < 3; ++k) {
            const uint32_t e = topo.face_edges[f][k];
            if (e == kNone || topo.edges[e].face_count != 1) continue;
            const uint32_t a = m.triangles[f][k], b = m.triangles[f][(k + 1) % 3];
            open.push_back({a, b});
            const uint32_t x = find(parent, a), y = find(parent, b);
            if (x != y) parent[std::max(x, y)] = std::min(x, y);
        }
    if (open.empty()) return 0;
    std::map<uint32_t, std::pair<glm::dvec3, size_t>> loops; // root -> (sum, count) of its vertices
    std::vector<uint8_t> counted(m.positions.size(), 0);
    for (const auto& [a, b] : open)
        for (uint32_t v : {a, b})
            if (!counted[v]) {
                counted[v] = 1;
                auto& [sum, n] = loops[find(parent, v)];
                sum += m.positions[v], ++n;
            }
    std::map<uint32_t, uint32_t> centre;
    for (const auto& [root, sn] : loops) {
        centre[root] = uint32_t(m.positions.size());
        m.positions.push_back(sn.first / double(sn.second));
    }
    // A loop with no area (an unsplit T-junction) stays open: a fan over it would be flat, and
    // its edges' full cylinders already are its offset.
    const double diag = bounding_box(m).diagonal();
    std::map<uint32_t, double> loop_area;
    for (const auto& [a, b] : open) {
        const glm::dvec3 c = m.positions[centre[find(parent, a)]];
        loop_area[find(parent, a)] += glm::length(glm::cross(m.positions[b] - c, m.positions[a] - c));
    }
    size_t filled = 0;
    for (const auto& [root, area] : loop_area) filled += area > kDegenerateArea * diag * diag * 1e3;
    for (const auto& [a, b] : open)
        if (loop_area[find(parent, a)] > kDegenerateArea * diag * diag * 1e3) m.triangles.push_back({centre[find(parent, a)], b, a});
    weld_unreferenced(m);
    return filled;
}

//! Splits a face where another face's boundary vertex lies on its boundary edge (a T-junction
//! that the file left open), so the two sides share the vertex. Returns the splits.
size_t split_t_junctions(Mesh& m)
{
    const double diag = bounding_box(m).diagonal(), near = 1e-9 * diag;
    size_t splits = 0;
    for (int pass = 0; pass < 8; ++pass) {
        const MeshTopology topo = build_topology(m);
        std::vector<uint32_t> boundary_vertices;
        std::vector<uint8_t> on(m.positions.size(), 0);
        struct Open { uint32_t face; int k; };
        std::vector<Open> open;
        for (uint32_t f = 0; f < m.triangles.size(); ++f)
            for (int k = 0; k < 3; ++k) {
                const uint32_t e = topo.face_edges[f][k];
                if (e == kNone || topo.edges[e].face_count != 1) continue;
                open.push_back({f, k});
                for (uint32_t v : {m.triangles[f][k], m.triangles[f][(k + 1) % 3]})
                    if (!on[v]) on[v] = 1, boundary_vertices.push_back(v);
            }
        if (open.empty() || open.size() > 20000) break;
        std::vector<uint8_t> split(m.triangles.size(), 0);
        size_t found = 0;
        for (const Open& h : open) {
            if (split[h.face]) continue;
            const auto t = m.triangles[h.face];
            const uint32_t a = t[h.k], b = t[(h.k + 1) % 3], c = t[(h.k + 2) % 3];
            const glm::dvec3 pa = m.positions[a], ab = m.positions[b] - pa;
            const double len2 = glm::dot(ab, ab);
            if (!(len2 > 0)) continue;
            for (uint32_t v : boundary_vertices) {
                if (v == a || v == b || v == c) continue;
                const double s = glm::dot(m.positions[v] - pa, ab) / len2;
                if (s <= 1e-9 || s >= 1 - 1e-9) continue;
                if (glm::length(pa + s * ab - m.positions[v]) > near) continue;
                m.triangles[h.face] = {a, v, c};
                m.triangles.push_back({v, b, c});
                split[h.face] = 1, ++found;
                break;
            }
        }
        splits += found;
        if (!found) break;
    }
    return splits;
}

//! The winding number just behind and in front of each face's centroid: per face, 1 where
//! both are clear (near an integer) and the one behind is outside; \p unclear (if given) gets
//! the area of each face where either is not clear, 0 elsewhere.
std::vector<uint8_t> probe_sides(const Mesh& m, std::vector<double>* unclear)
{
    const FastWinding winding(m);
    std::vector<uint8_t> fin(m.triangles.size(), 0);
    if (unclear) unclear->assign(m.triangles.size(), 0);
    parallel_for(m.triangles.size(), [&](size_t b, size_t e) {
        for (size_t f = b; f < e; ++f) {
            const auto& t = m.triangles[f];
            const glm::dvec3 a = m.positions[t[0]], bb = m.positions[t[1]], c = m.positions[t[2]];
            const glm::dvec3 n = glm::cross(bb - a, c - a);
            const double len = glm::length(n);
            if (!(len > 0)) continue;
            const double h = kProbeOfEdge * std::max({glm::length(bb - a), glm::length(c - bb), glm::length(a - c)});
            const glm::dvec3 centre = (a + bb + c) / 3.0, step = (h / len) * n;
            auto off = [](double w) { return std::abs(w - std::round(w)); };
            const double behind = winding(centre - step), in_front = winding(centre + step);
            if (off(behind) > kClearWinding || off(in_front) > kClearWinding) {
                if (unclear) (*unclear)[f] = 0.5 * len;
            } else {
                fin[f] = behind < 0.5;
            }
        }
    }, 64);
    return fin;
}

} // namespace

RepairResult repair_input(const Mesh& input, const RepairOptions& o)
{
    RepairResult r;
    Mesh& m = r.mesh;
    m = input;
    double magnitude = 0;
    for (const auto& p : m.positions) magnitude = std::max({magnitude, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
    size_t collapsed = 0;
    r.welded = weld_within(m, o.weld_of_magnitude * magnitude, collapsed);
    r.degenerate_dropped = collapsed;

    // Zero-area faces carry no side to offset; their edges are their neighbours' edges.
    const double diag = bounding_box(m).diagonal();
    {
        std::vector<std::array<uint32_t, 3>> kept;
        for (const auto& t : m.triangles) {
            const glm::dvec3 a = m.positions[t[0]], b = m.positions[t[1]], c = m.positions[t[2]];
            if (0.5 * glm::length(glm::cross(b - a, c - a)) <= kDegenerateArea * diag * diag) ++r.degenerate_dropped;
            else kept.push_back(t);
        }
        m.triangles = std::move(kept);
    }
    // Duplicates: one copy of a face stays; a face and its reverse cancel (a wall between two
    // parts of one solid) and both go.
    {
        auto canonical = [](std::array<uint32_t, 3> t) {
            // Rotate so the smallest index comes first; orientation kept.
            while (t[0] > t[1] || t[0] > t[2]) t = {t[1], t[2], t[0]};
            return t;
        };
        std::vector<int> net;
        std::map<std::array<uint32_t, 3>, size_t> slot;
        std::vector<std::array<uint32_t, 3>> faces;
        for (const auto& t : m.triangles) {
            const auto c = canonical(t);
            const auto rev = canonical({t[0], t[2], t[1]});
            if (auto it = slot.find(rev); it != slot.end()) {
                --net[it->second];
                continue;
            }
            if (auto it = slot.find(c); it != slot.end()) {
                ++net[it->second];
                continue;
            }
            slot[c] = faces.size();
            faces.push_back(c);
            net.push_back(1);
        }
        std::vector<std::array<uint32_t, 3>> kept;
        for (size_t i = 0; i < faces.size(); ++i) {
            if (net[i] > 0) kept.push_back(faces[i]);
            if (net[i] < 0) kept.push_back({faces[i][0], faces[i][2], faces[i][1]});
        }
        r.duplicates_dropped = m.triangles.size() - kept.size();
        m.triangles = std::move(kept);
    }
    weld_unreferenced(m);
    if (m.triangles.empty()) throw InputError(ExitCode::input_corrupt, "every face of the mesh is degenerate or duplicated");

    std::vector<uint32_t> component;
    r.faces_flipped = orient_components(m, component);
    r.components = component.empty() ? 0 : *std::max_element(component.begin(), component.end()) + 1;
    // A component facing inward is turned out, unless it is a cavity: the rest's winding number
    // at it is at least 1/2 (a shell inside the solid of the others, facing in).
    {
        std::vector<double> volume(r.components, 0);
        for (size_t f = 0; f < m.triangles.size(); ++f) {
            const auto& t = m.triangles[f];
            volume[component[f]] += glm::dot(m.positions[t[0]], glm::cross(m.positions[t[1]], m.positions[t[2]])) / 6;
        }
        for (uint32_t c = 0; c < r.components; ++c) {
            if (volume[c] >= 0) continue;
            Mesh rest;
            rest.positions = m.positions;
            glm::dvec3 probe(0);
            for (size_t f = 0; f < m.triangles.size(); ++f) {
                if (component[f] != c) rest.triangles.push_back(m.triangles[f]);
                else probe = m.positions[m.triangles[f][0]];
            }
            if (winding_number(rest, probe) >= 0.5) continue;
            for (size_t f = 0; f < m.triangles.size(); ++f)
                if (component[f] == c) std::swap(m.triangles[f][1], m.triangles[f][2]);
            ++r.components_flipped;
        }
    }

    const MeshReport rep = validate_mesh(m);
    r.boundary_edges = rep.boundary_edges, r.nonmanifold_edges = rep.nonmanifold_edges;
    r.nonmanifold_vertices = rep.nonmanifold_vertices;

    // Is there an inside? On both sides of a face of a solid the winding number is near an
    // integer (k + 1 behind, k in front); on an open sheet it is near +-1/2.
    std::vector<double> unclear;
    std::vector<uint8_t> fin = probe_sides(m, &unclear);
    double area = 0;
    for (size_t f = 0; f < m.triangles.size(); ++f) {
        const auto& t = m.triangles[f];
        area += 0.5 * glm::length(glm::cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]));
        r.ambiguous_area += unclear[f];
    }
    if (area > 0) r.ambiguous_area /= area;
    if (r.ambiguous_area <= kMaxAmbiguousArea) {
        r.t_junctions_split = split_t_junctions(m);
        r.holes_filled = fill_holes(m);
        // A face with the outside behind it bounds no part of the solid from its front: a fin
        // or flap with the outside on both sides, or a face of an inverted sliver (winding -1
        // in front, 0 behind: cat_01.stl's seams) that the solid's boundary runs along on its
        // back. It is offset on both sides, as thicken offsets a sheet: a reversed copy sharing
        // its vertices leaves the winding number as it was, and its edges get full cylinders
        // (four faces, or a fold); the trim's winding number keeps what is outside. Doubled
        // after the cracks are closed: a doubled face's open edge is no crack any more.
        if (std::find(fin.begin(), fin.end(), 1) != fin.end()) {
            if (r.t_junctions_split || r.holes_filled) fin = probe_sides(m, nullptr);
            // A face that another crosses may be such a face over part of it only, away from
            // its centroid (a fold's two walls cross along the fold).
            for (const auto& [i, j] : crossing_pairs(m)) fin[i] = fin[j] = 1;
            const size_t nf = m.triangles.size();
            for (size_t f = 0; f < nf; ++f)
                if (fin[f]) m.triangles.push_back({m.triangles[f][0], m.triangles[f][2], m.triangles[f][1]}), ++r.fins_doubled;
        }
    }
    return r;
}

std::vector<std::string> RepairResult::warnings() const
{
    std::vector<std::string> w;
    auto say = [&](size_t n, const std::string& what) {
        if (n) w.push_back(std::to_string(n) + " " + what);
    };
    say(welded, "vertices welded to a neighbour within float rounding");
    say(degenerate_dropped, "degenerate (zero-area or collapsed) faces dropped");
    say(duplicates_dropped, "duplicate faces dropped");
    say(faces_flipped, "faces flipped to agree with their neighbours");
    say(components_flipped, "inverted components turned outward");
    say(fins_doubled, "faces with the outside behind them (fins, inverted slivers): offset on both sides");
    say(nonmanifold_edges, "non-manifold edges: full cylinders there, trimmed by the winding number");
    say(nonmanifold_vertices, "non-manifold vertices: full spheres there, trimmed by the winding number");
    if (boundary_edges)
        w.push_back(std::to_string(boundary_edges) + " boundary edges (cracks, holes): " + std::to_string(t_junctions_split) +
                    " T-junctions split, " + std::to_string(holes_filled) + " loops closed by fans, the rest read generously");
    if (components > 1) w.push_back(std::to_string(components) + " components: offset as their union");
    return w;
}

void require_inside(const RepairResult& r)
{
    if (r.ambiguous_area > kMaxAmbiguousArea) {
        std::ostringstream s;
        s.precision(3);
        s << "mesh bounds no solid: the inside is ambiguous over " << 100 * r.ambiguous_area
          << " % of its area (an open sheet is thickened by meshoffset thicken)";
        throw InputError(ExitCode::input_topology, s.str());
    }
}

} // namespace meshoffset
