// Boundary loops traced over directed half-edges whose twin is missing; each closed by the
// classic O(n^3) minimal-area polygon triangulation (Barequet & Sharir style dynamic program).
#include "mesh/patch_holes.h"

#include "index/key_set.h"
#include "geom/intersect.h"
#include "geom/triangle_samples.h"
#include "parallel.h"
#include "types/topology.h"

#include <algorithm>
#include <map>
#include <unordered_map>
#include <unordered_set>

#include <glm/geometric.hpp>

namespace meshoffset {
namespace {

// Fraction of the way towards its fan's neighbours that a split vertex moves (far below t).
constexpr double kPinchNudge = 1e-4;

uint64_t undirected(uint32_t a, uint32_t b) { return (uint64_t(std::min(a, b)) << 32) | std::max(a, b); }

//! Empty when no triangulation avoids the mesh's existing edges (which would make them
//! non-manifold).
template <class HasEdge>
std::vector<std::array<uint32_t, 3>> min_area_fill(const Mesh& m, const std::vector<uint32_t>& loop,
                                                   const HasEdge& has_edge, const glm::dvec3& facing)
{
    const size_t n = loop.size();
    // A chord between non-neighbours of the loop must be a new edge.
    auto chord_ok = [&](size_t i, size_t j) {
        if (j == i + 1 || (i == 0 && j == n - 1)) return true;
        return !has_edge(loop[i], loop[j]);
    };
    std::vector<double> cost(n * n, 0);
    std::vector<size_t> split(n * n, 0);
    // Area of the patch triangle (loop[k2], loop[k1], loop[k0]) as it will be written; a
    // triangle turned against the hole's surroundings would fold the patch over: never.
    auto area = [&](size_t i, size_t j, size_t k) {
        const glm::dvec3 nrm = glm::cross(m.positions[loop[j]] - m.positions[loop[k]],
                                          m.positions[loop[i]] - m.positions[loop[k]]);
        const bool any_way = facing == glm::dvec3(0);
        return !any_way && glm::dot(nrm, facing) <= 0 ? 1e300 : glm::length(nrm);
    };
    for (size_t len = 2; len < n; ++len)
        for (size_t i = 0; i + len < n; ++i) {
            const size_t j = i + len;
            double best = 1e300;
            if (!chord_ok(i, j)) {
                cost[i * n + j] = best;
                continue;
            }
            for (size_t k = i + 1; k < j; ++k) {
                const double c = cost[i * n + k] + cost[k * n + j] + area(i, k, j);
                if (c < best) best = c, split[i * n + j] = k;
            }
            cost[i * n + j] = best;
        }
    std::vector<std::array<uint32_t, 3>> tris;
    if (!(cost[n - 1] < 1e300)) return tris;
    std::vector<std::pair<size_t, size_t>> stack = {{0, n - 1}};
    while (!stack.empty()) {
        auto [i, j] = stack.back();
        stack.pop_back();
        if (j < i + 2) continue;
        const size_t k = split[i * n + j];
        // The loop runs along the boundary half-edges (which face the hole in reverse), so
        // the patch triangles take the loop order reversed to match the mesh orientation.
        tris.push_back({loop[j], loop[k], loop[i]});
        stack.push_back({i, k});
        stack.push_back({k, j});
    }
    return tris;
}

//! How many pairs (patch triangle, mesh or patch triangle) cross, among triangles near the patch.
size_t crossings(const Mesh& m, const std::vector<std::array<uint32_t, 3>>& patch)
{
    glm::dvec3 lo(1e300), hi(-1e300);
    for (const auto& t : patch)
        for (uint32_t v : t) lo = glm::min(lo, m.positions[v]), hi = glm::max(hi, m.positions[v]);
    auto overlaps = [&](const std::array<uint32_t, 3>& t) {
        for (int a = 0; a < 3; ++a) {
            double tl = 1e300, th = -1e300;
            for (uint32_t v : t) tl = std::min(tl, m.positions[v][a]), th = std::max(th, m.positions[v][a]);
            if (th < lo[a] || tl > hi[a]) return false;
        }
        return true;
    };
    std::vector<const std::array<uint32_t, 3>*> around;
    for (const auto& t : m.triangles)
        if (overlaps(t)) around.push_back(&t);
    for (const auto& t : patch) around.push_back(&t);
    size_t hits = 0;
    for (size_t i = 0; i < patch.size(); ++i)
        for (const auto* u : around) {
            // Also a fold at a shared vertex (cheburashka at 2 %: a patch triangle turned back
            // over its neighbour), which triangles_cross() of disjoint triangles misses.
            if (u != &patch[i]) hits += faces_cross(m.positions, patch[i], *u);
        }
    return hits;
}

double segment_distance2(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b)
{
    const glm::dvec3 ab = b - a;
    const double len2 = glm::dot(ab, ab);
    const double s = len2 > 0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
    const glm::dvec3 v = p - (a + s * ab);
    return glm::dot(v, v);
}

//! for_grid_points over patch triangle t, four steps a side.
template <class F> bool on_grid(const Mesh& m, const std::array<uint32_t, 3>& t, F&& f)
{
    return for_grid_points(m.positions[t[0]], m.positions[t[1]], m.positions[t[2]], 4, f);
}

//! Whether every point of the patch lies within \p limit of the loop's edges, checked on a
//! grid of each patch triangle fine enough that a triangle narrower than the limit everywhere
//! passes and a wide one (a real hole's) has a grid point far from the loop.
bool within_loop(const Mesh& m, const std::vector<uint32_t>& loop, const std::vector<std::array<uint32_t, 3>>& patch,
                 double limit)
{
    const size_t n = loop.size();
    auto near_loop = [&](const glm::dvec3& p) {
        for (size_t k = 0; k < n; ++k)
            if (segment_distance2(p, m.positions[loop[k]], m.positions[loop[(k + 1) % n]]) <= limit * limit) return true;
        return false;
    };
    for (const auto& t : patch)
        if (!on_grid(m, t, near_loop)) return false;
    return true;
}

//! The largest deviation over the grid points of a triangle.
double max_deviation(const Mesh& m, const std::array<uint32_t, 3>& t,
                     const std::function<double(const glm::dvec3&)>& deviation)
{
    double worst = 0;
    on_grid(m, t, [&](const glm::dvec3& p) {
        worst = std::max(worst, deviation(p));
        return true;
    });
    return worst;
}

double max_deviation(const Mesh& m, const std::vector<std::array<uint32_t, 3>>& patch,
                     const std::function<double(const glm::dvec3&)>& deviation)
{
    double worst = 0;
    for (const auto& t : patch) worst = std::max(worst, max_deviation(m, t, deviation));
    return worst;
}

//! Splits the longest edge of every triangle from `first` on whose samples stray more than the
//! limit, at the projected midpoint, until none does; returns the number of edges split.
size_t refine_patches(Mesh& m, size_t first, const PatchOptions& o)
{
    auto key = [](uint32_t a, uint32_t b) { return (uint64_t(a) << 32) | b; };
    // Only patch triangles and their halves are refined; a neighbour split along a shared
    // edge keeps its place in the mesh, which the earlier stages made accurate.
    std::vector<uint32_t> todo;
    std::vector<uint8_t> patch(m.triangles.size(), 0);
    for (size_t i = first; i < m.triangles.size(); ++i) todo.push_back(uint32_t(i)), patch[i] = 1;
    size_t splits = 0;
    for (int round = 0; round < kMaxRefineRounds && !todo.empty(); ++round) {
        std::vector<std::pair<uint32_t, uint32_t>> edges; // longest edge of each straying triangle
        for (uint32_t t : todo) {
            if (max_deviation(m, m.triangles[t], o.deviation) <= o.max_deviation) continue;
            const auto& tri = m.triangles[t];
            int longest = 0;
            double best = -1;
            for (int k = 0; k < 3; ++k) {
                const double len = glm::length(m.positions[tri[(k + 1) % 3]] - m.positions[tri[k]]);
                if (len > best) best = len, longest = k;
            }
            edges.push_back({tri[longest], tri[(longest + 1) % 3]});
        }
        if (edges.empty()) break;
        std::unordered_map<uint64_t, uint32_t> face_of; // directed edge -> triangle
        for (uint32_t t = 0; t < m.triangles.size(); ++t)
            for (int k = 0; k < 3; ++k) face_of[key(m.triangles[t][k], m.triangles[t][(k + 1) % 3])] = t;
        std::unordered_set<uint32_t> touched;
        todo.clear();
        for (const auto& e : edges) {
            const uint32_t u = e.first, v = e.second; // named, not bound: lambdas below capture them
            const auto f1 = face_of.find(key(u, v)), f2 = face_of.find(key(v, u));
            if (f1 == face_of.end() || f2 == face_of.end()) continue;
            const uint32_t t1 = f1->second, t2 = f2->second;
            if (touched.count(t1) || touched.count(t2)) continue; // this round's splits stay apart
            auto third = [&](uint32_t t) {
                for (uint32_t x : m.triangles[t])
                    if (x != u && x != v) return x;
                return kNone;
            };
            const uint32_t a = third(t1), b = third(t2);
            if (a == kNone || b == kNone) continue;
            // A projected point that turns one of the halves against the triangle it splits
            // would fold the patch (cheburashka at 2 %: two crossing pairs): not split.
            const glm::dvec3 x = o.project(0.5 * (m.positions[u] + m.positions[v]));
            auto normal = [&](uint32_t p, const glm::dvec3& q, uint32_t r) {
                return glm::cross(q - m.positions[p], m.positions[r] - m.positions[p]);
            };
            const glm::dvec3 n1 = normal(u, m.positions[v], a), n2 = normal(v, m.positions[u], b);
            if (glm::dot(normal(u, x, a), n1) <= 0 || glm::dot(normal(v, x, a) * -1.0, n1) <= 0 ||
                glm::dot(normal(v, x, b), n2) <= 0 || glm::dot(normal(u, x, b) * -1.0, n2) <= 0)
                continue;
            const size_t crossed = crossings(m, {m.triangles[t1], m.triangles[t2]});
            const auto old1 = m.triangles[t1], old2 = m.triangles[t2];
            const auto mid = uint32_t(m.positions.size());
            m.positions.push_back(x);
            // (u, v, a) -> (u, mid, a) + (mid, v, a); (v, u, b) -> (v, mid, b) + (mid, u, b).
            m.triangles[t1] = {u, mid, a};
            m.triangles[t2] = {v, mid, b};
            m.triangles.push_back({mid, v, a});
            m.triangles.push_back({mid, u, b});
            // Nor one that makes the halves cross what is around them more than the two
            // triangles did: a fill across two sheets close together (a slit of the offset)
            // has its points projected onto either sheet.
            if (crossings(m, {m.triangles[t1], m.triangles[t2], {mid, v, a}, {mid, u, b}}) > crossed) {
                m.triangles[t1] = old1, m.triangles[t2] = old2;
                m.triangles.resize(m.triangles.size() - 2);
                m.positions.pop_back();
                continue;
            }
            patch.push_back(patch[t1]);
            patch.push_back(patch[t2]);
            for (uint32_t t : {t1, t2, uint32_t(m.triangles.size() - 2), uint32_t(m.triangles.size() - 1)}) {
                touched.insert(t);
                if (patch[t]) todo.push_back(t);
            }
            ++splits;
        }
    }
    return splits;
}

} // namespace

size_t cancel_opposite_faces(Mesh& mesh)
{
    // (sorted corners, face) and the parity of the sorting permutation: a face and its reverse
    // sort to the same corners with opposite parity. Sorted in parallel, by corners then face.
    const size_t nt = mesh.triangles.size();
    std::vector<std::pair<uint64_t, uint64_t>> keys(nt);
    std::vector<uint8_t> odd(nt, 0);
    parallel_for(nt, [&](size_t b, size_t e) {
        for (size_t f = b; f < e; ++f) {
            std::array<uint32_t, 3> k = mesh.triangles[f];
            for (int i = 0; i < 2; ++i)
                for (int j = 0; j < 2 - i; ++j)
                    if (k[j] > k[j + 1]) std::swap(k[j], k[j + 1]), odd[f] ^= 1;
            keys[f] = {(uint64_t(k[0]) << 32) | k[1], (uint64_t(k[2]) << 32) | f};
        }
    });
    parallel_sort_pairs(keys);
    auto same_corners = [&](size_t x, size_t y) { return keys[x].first == keys[y].first && keys[x].second >> 32 == keys[y].second >> 32; };
    std::vector<uint8_t> drop(nt, 0);
    size_t cancelled = 0;
    std::vector<uint32_t> even_faces, odd_faces;
    for (size_t b = 0, e; b < nt; b = e) {
        for (e = b + 1; e < nt && same_corners(e, b);) ++e;
        if (e - b < 2) continue; // the common case: no face shares its corners
        even_faces.clear(), odd_faces.clear();
        for (size_t k = b; k < e; ++k) {
            const auto f = uint32_t(keys[k].second);
            (odd[f] ? odd_faces : even_faces).push_back(f);
        }
        for (size_t i = 0; i < std::min(even_faces.size(), odd_faces.size()); ++i) drop[even_faces[i]] = drop[odd_faces[i]] = 1, ++cancelled;
    }
    if (!cancelled) return 0;
    size_t at = 0;
    for (size_t f = 0; f < nt; ++f)
        if (!drop[f]) mesh.triangles[at++] = mesh.triangles[f];
    mesh.triangles.resize(at);
    return cancelled;
}

size_t split_pinched_vertices(Mesh& mesh)
{
    const VertexFaces around = vertex_faces(mesh);
    const size_t nv = mesh.positions.size();
    // Each vertex's faces fall into fans: two are joined across an edge at the vertex that
    // has exactly two faces. Found for every vertex at once, read-only; then the pinched ones
    // are split one after another. fan: per slot of `around`, the fan's first slot.
    std::vector<uint32_t> fan(around.faces.size(), 0);
    std::vector<uint8_t> pinched(nv, 0);
    parallel_for(nv, [&](size_t b, size_t e) {
        std::vector<uint32_t> parent, low;
        uint32_t next[kPlainFan];
        uint8_t corner[kPlainFan];
        for (size_t v = b; v < e; ++v) {
            const uint32_t first = around.offsets[v], n = around.offsets[v + 1] - first;
            if (n < 2) continue;
            if (plain_fan(mesh, around, uint32_t(v), next, corner)) {
                // The fans are the cycles of next, each by its lowest slot.
                uint32_t seen = 0;
                for (uint32_t k = 0; k < n; ++k) {
                    if (seen >> k & 1) continue;
                    for (uint32_t x = k; !(seen >> x & 1); x = next[x]) seen |= 1u << x, fan[first + x] = k;
                    pinched[v] |= k != 0;
                }
                continue;
            }
            parent.resize(n);
            for (uint32_t i = 0; i < n; ++i) parent[i] = i;
            auto find = [&](uint32_t x) {
                while (parent[x] != x) x = parent[x] = parent[parent[x]];
                return x;
            };
            // How many half-edges v-w the faces around v have (a face with a repeated index
            // may have two), and one face other than f's that has one.
            auto across = [&](uint32_t i, uint32_t w, uint32_t& other) {
                uint32_t count = 0;
                for (uint32_t k = 0; k < n; ++k) {
                    const auto& g = mesh.triangles[around.faces[first + k]];
                    for (int j = 0; j < 3; ++j) {
                        const uint32_t a = g[j], c = g[(j + 1) % 3];
                        if (a != c && ((a == v && c == w) || (a == w && c == uint32_t(v)))) {
                            ++count;
                            if (k != i) other = k;
                        }
                    }
                }
                return count;
            };
            for (uint32_t i = 0; i < n; ++i)
                for (uint32_t w : mesh.triangles[around.faces[first + i]]) {
                    if (w == v) continue;
                    uint32_t other = kNone;
                    if (across(i, w, other) == 2 && other != kNone) parent[find(other)] = find(i);
                }
            // Each slot by its fan's lowest slot: the fans, whatever the order of the joins.
            low.assign(n, kNone);
            for (uint32_t i = 0; i < n; ++i) {
                uint32_t& l = low[find(i)];
                if (l == kNone) l = i;
                fan[first + i] = l;
                pinched[v] |= l != 0;
            }
        }
    });
    size_t copies = 0;
    for (uint32_t v = 0; v < nv; ++v) {
        if (!pinched[v]) continue;
        const uint32_t first = around.offsets[v], n = around.offsets[v + 1] - first;
        // Every fan but the one holding the first face gets its own copy of the vertex.
        std::vector<std::pair<uint32_t, uint32_t>> fan_vertex; // (fan, vertex)
        for (uint32_t i = 0; i < n; ++i) {
            const uint32_t f = fan[first + i];
            if (f == 0) continue;
            uint32_t id = kNone;
            for (const auto& [r, vid] : fan_vertex)
                if (r == f) id = vid;
            if (id == kNone) {
                id = uint32_t(mesh.positions.size());
                mesh.positions.push_back(mesh.positions[v]);
                fan_vertex.push_back({f, id});
                ++copies;
            }
            for (auto& x : mesh.triangles[around.faces[first + i]])
                if (x == v) x = id;
        }
        // Move each copy a hair into its own fan, so that a reader that welds equal positions
        // does not pinch the fans together again.
        for (const auto& [f, id] : fan_vertex) {
            glm::dvec3 c(0);
            int count = 0;
            for (uint32_t i = 0; i < n; ++i)
                if (fan[first + i] == f)
                    for (uint32_t x : mesh.triangles[around.faces[first + i]])
                        if (x != id) c += mesh.positions[x], ++count;
            if (count) mesh.positions[id] += kPinchNudge * (c / double(count) - mesh.positions[id]);
        }
    }
    return copies;
}

PatchResult patch_holes(const Mesh& mesh, const PatchOptions& o)
{
    PatchResult res;
    res.mesh = mesh;
    // The mesh's own edges, through the faces around each vertex (no table of every edge); the
    // patches' edges, few, in a set.
    const VertexFaces around = vertex_faces(mesh);
    auto runs = [&](uint32_t a, uint32_t b) { // some face of the mesh runs a -> b
        for (uint32_t k = around.offsets[a]; k < around.offsets[a + 1]; ++k) {
            const auto& t = mesh.triangles[around.faces[k]];
            for (int i = 0; i < 3; ++i)
                if (t[i] == a && t[(i + 1) % 3] == b) return true;
        }
        return false;
    };
    KeySet added;
    auto has_edge = [&](uint32_t a, uint32_t b) { return runs(a, b) || runs(b, a) || added.count(undirected(a, b)); };
    // Fills a loop, keeping `edges` up to date; false when it cannot be filled.
    auto fill = [&](const std::vector<uint32_t>& loop) {
        if (loop.size() < 3) return false;
        const bool thin_only = loop.size() > o.max_edges;
        if (thin_only && !(o.thin > 0 && loop.size() <= kMaxThinEdges)) return false;
        // The patch faces away from the loop's own (Newell) normal: the loop runs along the
        // rim's half-edges, which circle the hole clockwise seen from outside.
        glm::dvec3 facing(0);
        for (size_t i = 0; i < loop.size(); ++i)
            facing -= glm::cross(res.mesh.positions[loop[i]], res.mesh.positions[loop[(i + 1) % loop.size()]]);
        // Candidates: minimal area facing the loop's normal, plain minimal area, a fan around
        // the loop's centre; the one that crosses the mesh around the hole least is kept
        // (a twisted loop may have no triangulation that faces one way).
        std::vector<std::vector<std::array<uint32_t, 3>>> candidates = {
            min_area_fill(res.mesh, loop, has_edge, facing), min_area_fill(res.mesh, loop, has_edge, glm::dvec3(0))};
        glm::dvec3 centre(0);
        for (uint32_t v : loop) centre += res.mesh.positions[v];
        centre /= double(loop.size());
        // On the surface, not on the loop's chord plane: a fan over a curved hole then hugs it.
        if (o.project) centre = o.project(centre);
        const auto centre_id = uint32_t(res.mesh.positions.size());
        std::vector<std::array<uint32_t, 3>> fan;
        for (size_t i = 0; i < loop.size(); ++i) fan.push_back({loop[(i + 1) % loop.size()], loop[i], centre_id});
        candidates.push_back(fan);
        res.mesh.positions.push_back(centre);
        size_t best = candidates.size(), best_hits = ~size_t(0);
        double best_dev = 1e300;
        for (size_t c = 0; c < candidates.size(); ++c) {
            if (candidates[c].empty()) continue;
            const size_t hits = crossings(res.mesh, candidates[c]);
            if (hits > best_hits) continue;
            const double dev = o.deviation ? max_deviation(res.mesh, candidates[c], o.deviation) : 0.0;
            if (hits < best_hits || dev < best_dev) best = c, best_hits = hits, best_dev = dev;
        }
        if (best != 2) res.mesh.positions.pop_back(); // the centre is used by the fan only
        if (best == candidates.size()) return false;
        const auto tris = candidates[best];
        if (thin_only && (best_hits > 0 || !within_loop(res.mesh, loop, tris, o.thin))) return false;
        for (const auto& t : tris) {
            res.mesh.triangles.push_back(t);
            for (int i = 0; i < 3; ++i) added.insert(undirected(t[i], t[(i + 1) % 3]));
        }
        ++res.holes_patched;
        res.largest_patched = std::max(res.largest_patched, loop.size());
        return true;
    };
    // Boundary half-edge a->b (no b->a); the hole loop walks them. Ordered map: deterministic.
    const size_t nt = mesh.triangles.size();
    std::vector<uint8_t> open(3 * nt, 0);
    parallel_for(nt, [&](size_t b, size_t e) {
        for (size_t f = b; f < e; ++f)
            for (int i = 0; i < 3; ++i) open[3 * f + i] = !runs(mesh.triangles[f][(i + 1) % 3], mesh.triangles[f][i]);
    });
    std::map<uint32_t, std::vector<uint32_t>> next;
    for (size_t f = 0; f < nt; ++f)
        for (int i = 0; i < 3; ++i)
            if (open[3 * f + i]) next[mesh.triangles[f][i]].push_back(mesh.triangles[f][(i + 1) % 3]);
    for (auto& [v, list] : next) std::sort(list.begin(), list.end());
    while (!next.empty()) {
        const uint32_t start = next.begin()->first;
        std::vector<uint32_t> loop = {start};
        uint32_t cur = start;
        bool closed = false;
        while (true) {
            auto it = next.find(cur);
            if (it == next.end() || it->second.empty()) break;
            const uint32_t nx = it->second.back();
            it->second.pop_back();
            if (it->second.empty()) next.erase(it);
            if (nx == start) {
                closed = true;
                break;
            }
            // A vertex met twice: split off the inner loop so every loop is simple.
            auto seen = std::find(loop.begin(), loop.end(), nx);
            if (seen != loop.end()) {
                std::vector<uint32_t> inner(seen, loop.end());
                loop.erase(seen + 1, loop.end());
                if (!fill(inner)) ++res.holes_left;
                cur = nx;
                continue;
            }
            loop.push_back(nx);
            cur = nx;
        }
        if (!closed || !fill(loop)) ++res.holes_left;
    }
    if (o.deviation && o.project && o.max_deviation > 0) res.refined = refine_patches(res.mesh, mesh.triangles.size(), o);
    // A loop met from both sides (a sliver's hole and its neighbour's) is filled twice, once
    // each way: the two cancel.
    res.cancelled = cancel_opposite_faces(res.mesh);
    res.vertices_split = split_pinched_vertices(res.mesh);
    return res;
}

} // namespace meshoffset
