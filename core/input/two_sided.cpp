#include "input/two_sided.h"

#include <algorithm>
#include <unordered_map>

#include "types/topology.h"

namespace meshoffset {

namespace {

//! Splits every interior edge whose two ends lie on the boundary (a chord): glued to its copy
//! there, it would have four faces. Its midpoint is interior and gets its own copy. A face
//! may have up to three chords; it is split at all of them at once, so no crack is left.
//! \param on_boundary per vertex of \p sheet; extended with 0 for the midpoints
Mesh split_chords(const Mesh& sheet, std::vector<uint8_t>& on_boundary)
{
    const MeshTopology topo = build_topology(sheet);
    for (const auto& ed : topo.edges)
        if (ed.face_count == 1) on_boundary[ed.v[0]] = on_boundary[ed.v[1]] = 1;
    Mesh m;
    m.positions = sheet.positions;
    std::unordered_map<uint64_t, uint32_t> mid_of;
    auto key = [](uint32_t x, uint32_t y) { return (uint64_t(std::min(x, y)) << 32) | std::max(x, y); };
    for (const auto& ed : topo.edges) {
        if (ed.face_count != 2 || !on_boundary[ed.v[0]] || !on_boundary[ed.v[1]]) continue;
        mid_of[key(ed.v[0], ed.v[1])] = uint32_t(m.positions.size());
        m.positions.push_back(0.5 * (sheet.positions[ed.v[0]] + sheet.positions[ed.v[1]]));
    }
    constexpr uint32_t kNone = ~0u;
    for (const auto& t : sheet.triangles) {
        uint32_t mid[3]; // mid[k]: midpoint of edge (t[k], t[k+1]), or kNone
        int chords = 0;
        for (int k = 0; k < 3; ++k) {
            const auto it = mid_of.find(key(t[k], t[(k + 1) % 3]));
            mid[k] = it == mid_of.end() ? kNone : it->second;
            chords += mid[k] != kNone;
        }
        if (chords == 0) {
            m.triangles.push_back(t);
        } else if (chords == 3) {
            m.triangles.push_back({t[0], mid[0], mid[2]});
            m.triangles.push_back({mid[0], t[1], mid[1]});
            m.triangles.push_back({mid[2], mid[1], t[2]});
            m.triangles.push_back({mid[0], mid[1], mid[2]});
        } else {
            // Rotate so that edge (v0, v1) is split and, with two chords, (v1, v2) too.
            int r = 0;
            while (mid[r] == kNone || (chords == 2 && mid[(r + 1) % 3] == kNone)) ++r;
            const uint32_t v0 = t[r], v1 = t[(r + 1) % 3], v2 = t[(r + 2) % 3], a = mid[r];
            if (chords == 1) {
                m.triangles.push_back({v0, a, v2});
                m.triangles.push_back({a, v1, v2});
            } else {
                const uint32_t b = mid[(r + 1) % 3];
                m.triangles.push_back({v0, a, v2});
                m.triangles.push_back({a, v1, b});
                m.triangles.push_back({a, b, v2});
            }
        }
    }
    on_boundary.resize(m.positions.size(), 0);
    return m;
}

} // namespace

Mesh make_two_sided(const Mesh& input)
{
    std::vector<uint8_t> on_boundary(input.positions.size(), 0);
    Mesh m = split_chords(input, on_boundary); // splitting leaves the boundary as it was
    const size_t n = m.positions.size(), faces = m.triangles.size();
    std::vector<uint32_t> copy(n);
    for (uint32_t v = 0; v < n; ++v) {
        if (on_boundary[v]) {
            copy[v] = v;
        } else {
            copy[v] = uint32_t(m.positions.size());
            m.positions.push_back(m.positions[v]);
        }
    }
    for (size_t f = 0; f < faces; ++f) {
        const auto t = m.triangles[f];
        m.triangles.push_back({copy[t[0]], copy[t[2]], copy[t[1]]});
    }
    return m;
}

} // namespace meshoffset
