#include "types/topology.h"

#include "parallel.h"

#include <algorithm>
#include <numeric>

namespace meshoffset {

MeshTopology build_topology(const Mesh& mesh)
{
    MeshTopology topo;
    const size_t nf = mesh.triangles.size();
    struct HalfEdge {
        uint32_t a, b, face, slot;
    };
    // Sorting by (a, b, face, slot) -- unique keys -- makes edge numbering independent of
    // anything but the input.
    std::vector<std::pair<uint64_t, uint64_t>> keys;
    keys.reserve(3 * nf);
    for (uint32_t f = 0; f < nf; ++f) {
        const auto& t = mesh.triangles[f];
        for (uint32_t i = 0; i < 3; ++i) {
            const uint32_t a = t[i], b = t[(i + 1) % 3];
            if (a != b)
                keys.push_back({(uint64_t(std::min(a, b)) << 32) | std::max(a, b), (uint64_t(f) << 2) | i});
        }
    }
    parallel_sort_pairs(keys);
    std::vector<HalfEdge> half(keys.size());
    for (size_t k = 0; k < keys.size(); ++k)
        half[k] = {uint32_t(keys[k].first >> 32), uint32_t(keys[k].first), uint32_t(keys[k].second >> 2),
                   uint32_t(keys[k].second & 3)};
    topo.face_edges.assign(nf, {kNone, kNone, kNone});
    for (size_t i = 0; i < half.size();) {
        size_t j = i;
        MeshTopology::Edge e;
        e.v = {half[i].a, half[i].b};
        const auto id = static_cast<uint32_t>(topo.edges.size());
        for (; j < half.size() && half[j].a == half[i].a && half[j].b == half[i].b; ++j) {
            if (e.face_count < 2) e.faces[e.face_count] = half[j].face;
            ++e.face_count;
            topo.face_edges[half[j].face][half[j].slot] = id;
        }
        topo.edges.push_back(e);
        i = j;
    }

    VertexFaces around = vertex_faces(mesh);
    topo.vertex_offsets = std::move(around.offsets);
    topo.vertex_faces = std::move(around.faces);
    return topo;
}

VertexFaces vertex_faces(const Mesh& mesh)
{
    VertexFaces vf;
    const size_t nf = mesh.triangles.size();
    // A repeated index must not list the face twice around one vertex.
    auto first_of = [&](const std::array<uint32_t, 3>& t, int i) {
        for (int k = 0; k < i; ++k)
            if (t[k] == t[i]) return false;
        return true;
    };
    vf.offsets.assign(mesh.positions.size() + 1, 0);
    for (const auto& t : mesh.triangles)
        for (int i = 0; i < 3; ++i)
            if (first_of(t, i)) ++vf.offsets[t[i] + 1];
    for (size_t v = 0; v < mesh.positions.size(); ++v) vf.offsets[v + 1] += vf.offsets[v];
    vf.faces.resize(vf.offsets.back());
    std::vector<uint32_t> fill(vf.offsets.begin(), vf.offsets.end() - 1);
    for (uint32_t f = 0; f < nf; ++f) {
        const auto& t = mesh.triangles[f];
        for (int i = 0; i < 3; ++i)
            if (first_of(t, i)) vf.faces[fill[t[i]]++] = f;
    }
    return vf;
}

std::vector<uint8_t> generous_vertices(const Mesh& mesh, const MeshTopology& topo)
{
    std::vector<uint8_t> full(mesh.positions.size(), 0);
    for (size_t e = 0; e < topo.edges.size(); ++e)
        if (topo.edges[e].face_count != 2) full[topo.edges[e].v[0]] = full[topo.edges[e].v[1]] = 1;
    std::vector<uint32_t> queue;
    for (uint32_t v = 0; v < mesh.positions.size(); ++v) {
        const uint32_t b = topo.vertex_offsets[v], e = topo.vertex_offsets[v + 1];
        if (full[v] || e - b < 2) continue;
        // Walk the fan from the first face across the two-face edges at v.
        queue.assign(1, topo.vertex_faces[b]);
        for (size_t q = 0; q < queue.size(); ++q)
            for (uint32_t ed : topo.face_edges[queue[q]]) {
                if (ed == kNone) continue;
                const auto& edge = topo.edges[ed];
                if (edge.face_count != 2 || (edge.v[0] != v && edge.v[1] != v)) continue;
                for (uint32_t g : edge.faces)
                    if (std::find(queue.begin(), queue.end(), g) == queue.end()) queue.push_back(g);
            }
        full[v] = queue.size() < e - b;
    }
    return full;
}

namespace {

uint32_t find(std::vector<uint32_t>& parent, uint32_t x)
{
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
}

} // namespace

bool plain_fan(const Mesh& mesh, const VertexFaces& vf, uint32_t v, uint32_t* next, uint8_t* corner)
{
    const uint32_t first = vf.offsets[v], n = vf.offsets[v + 1] - first;
    if (n > kPlainFan) return false;
    uint32_t out[kPlainFan], in[kPlainFan];
    for (uint32_t k = 0; k < n; ++k) {
        const auto& t = mesh.triangles[vf.faces[first + k]];
        const int i = t[0] == v ? 0 : t[1] == v ? 1 : 2;
        out[k] = t[(i + 1) % 3], in[k] = t[(i + 2) % 3];
        if (t[i] != v || out[k] == v || in[k] == v || out[k] == in[k]) return false;
        corner[k] = uint8_t(i);
    }
    uint32_t entered = 0; // slots met as next[] so far, a bit each
    for (uint32_t k = 0; k < n; ++k) {
        uint32_t j = kNone;
        for (uint32_t q = 0; q < n; ++q)
            if (in[q] == out[k]) {
                if (j != kNone) return false;
                j = q;
            }
        if (j == kNone || (entered >> j & 1)) return false;
        entered |= 1u << j, next[k] = j;
    }
    return true;
}

SurfaceCounts surface_counts(const Mesh& mesh)
{
    const VertexFaces around = vertex_faces(mesh);
    const size_t nv = mesh.positions.size(), nt = mesh.triangles.size();
    // Per half-edge (3 f + i): the lowest face on its edge, set from the edge's lower vertex.
    std::vector<uint32_t> lowest(3 * nt, kNone);
    std::vector<uint32_t> boundary(nv, 0), nonmanifold(nv, 0); // edges from v to a higher vertex
    std::vector<uint8_t> pinched(nv, 0);
    parallel_for(nv, [&](size_t b, size_t e) {
        struct Half {
            uint32_t w, k, slot; // the other end, the face's place around v, the half-edge
        };
        std::vector<Half> half;
        std::vector<uint32_t> parent;
        uint32_t next[kPlainFan];
        uint8_t corner[kPlainFan];
        for (uint32_t v = uint32_t(b); v < e; ++v) {
            const uint32_t first = around.offsets[v], n = around.offsets[v + 1] - first;
            if (n == 0) continue;
            if (plain_fan(mesh, around, v, next, corner)) {
                // Every edge at v has two faces; the fans are the cycles of next (the reading
                // below, without its sort, for most vertices of an offset).
                uint32_t seen = 0, cycles = 0;
                for (uint32_t k = 0; k < n; ++k) {
                    const uint32_t j = next[k], f = around.faces[first + k], g = around.faces[first + j];
                    if (v < mesh.triangles[f][(corner[k] + 1) % 3]) {
                        const uint32_t low = around.faces[first + std::min(k, j)]; // faces around v ascend
                        lowest[3 * f + corner[k]] = low, lowest[3 * g + (corner[j] + 2) % 3] = low;
                    }
                    if (seen >> k & 1) continue;
                    ++cycles;
                    for (uint32_t x = k; !(seen >> x & 1); x = next[x]) seen |= 1u << x;
                }
                pinched[v] = cycles > 1;
                continue;
            }
            half.clear();
            for (uint32_t k = 0; k < n; ++k) {
                const uint32_t f = around.faces[first + k];
                const auto& t = mesh.triangles[f];
                for (uint32_t i = 0; i < 3; ++i) {
                    const uint32_t x = t[i], y = t[(i + 1) % 3];
                    if (x != y && (x == v || y == v)) half.push_back({x == v ? y : x, k, 3 * f + i});
                }
            }
            std::sort(half.begin(), half.end(), [](const Half& p, const Half& q) { return p.w != q.w ? p.w < q.w : p.k < q.k; });
            parent.resize(n);
            std::iota(parent.begin(), parent.end(), 0u);
            auto find = [&](uint32_t x) {
                while (parent[x] != x) x = parent[x] = parent[parent[x]];
                return x;
            };
            for (size_t g = 0; g < half.size();) {
                size_t h = g;
                while (h < half.size() && half[h].w == half[g].w) ++h;
                const size_t count = h - g;
                if (v < half[g].w) {
                    boundary[v] += count == 1, nonmanifold[v] += count > 2;
                    const uint32_t low = around.faces[first + half[g].k]; // faces around v ascend
                    for (size_t q = g; q < h; ++q) lowest[half[q].slot] = low;
                }
                if (count == 2) parent[find(half[g].k)] = find(half[g + 1].k);
                g = h;
            }
            uint32_t roots = 0;
            for (uint32_t i = 0; i < n; ++i) roots += find(i) == i;
            pinched[v] = roots > 1;
        }
    });
    SurfaceCounts c;
    for (size_t v = 0; v < nv; ++v)
        c.boundary_edges += boundary[v], c.nonmanifold_edges += nonmanifold[v], c.nonmanifold_vertices += pinched[v];
    std::vector<uint32_t> parent(nt);
    std::iota(parent.begin(), parent.end(), 0u);
    auto find = [&](uint32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    for (uint32_t f = 0; f < nt; ++f)
        for (int i = 0; i < 3; ++i)
            if (lowest[3 * f + i] != kNone) {
                const uint32_t a = find(f), b = find(lowest[3 * f + i]);
                if (a != b) parent[std::max(a, b)] = std::min(a, b);
            }
    for (uint32_t f = 0; f < nt; ++f) c.components += find(f) == f;
    return c;
}

std::vector<uint32_t> face_components(const Mesh& m, size_t& count)
{
    std::vector<uint32_t> parent(m.positions.size());
    std::iota(parent.begin(), parent.end(), 0u);
    for (const auto& t : m.triangles)
        for (int k = 1; k < 3; ++k) {
            const uint32_t a = find(parent, t[0]), b = find(parent, t[k]);
            if (a != b) parent[std::max(a, b)] = std::min(a, b);
        }
    std::vector<uint32_t> id(m.positions.size(), kNone), of(m.triangles.size());
    count = 0;
    for (size_t f = 0; f < m.triangles.size(); ++f) {
        const uint32_t root = find(parent, m.triangles[f][0]);
        if (id[root] == kNone) id[root] = uint32_t(count++);
        of[f] = id[root];
    }
    return of;
}

} // namespace meshoffset
