#include "two_sided.h"

#include "types/topology.h"

namespace meshoffset {

namespace {

//! Splits every interior edge whose two ends lie on the boundary (a chord): glued to its copy
//! there, it would have four faces. Its midpoint is interior and gets its own copy.
Mesh split_chords(const Mesh& sheet)
{
    const MeshTopology topo = build_topology(sheet);
    std::vector<uint8_t> on_boundary(sheet.positions.size(), 0);
    for (const auto& ed : topo.edges)
        if (ed.face_count == 1) on_boundary[ed.v[0]] = on_boundary[ed.v[1]] = 1;
    Mesh m = sheet;
    for (const auto& ed : topo.edges) {
        if (ed.face_count != 2 || !on_boundary[ed.v[0]] || !on_boundary[ed.v[1]]) continue;
        const uint32_t mid = uint32_t(m.positions.size());
        m.positions.push_back(0.5 * (sheet.positions[ed.v[0]] + sheet.positions[ed.v[1]]));
        for (uint32_t f : ed.faces) {
            auto& t = m.triangles[f];
            for (int k = 0; k < 3; ++k) {
                const uint32_t x = t[k], y = t[(k + 1) % 3], p = t[(k + 2) % 3];
                if ((x == ed.v[0] && y == ed.v[1]) || (x == ed.v[1] && y == ed.v[0])) {
                    t = {x, mid, p};
                    m.triangles.push_back({mid, y, p});
                    break;
                }
            }
        }
    }
    return m;
}

} // namespace

Mesh make_two_sided(const Mesh& input)
{
    const Mesh sheet = split_chords(input);
    const MeshTopology topo = build_topology(sheet);
    std::vector<uint8_t> on_boundary(sheet.positions.size(), 0);
    for (const auto& ed : topo.edges)
        if (ed.face_count == 1) on_boundary[ed.v[0]] = on_boundary[ed.v[1]] = 1;
    Mesh m = sheet;
    std::vector<uint32_t> copy(sheet.positions.size());
    for (uint32_t v = 0; v < sheet.positions.size(); ++v) {
        if (on_boundary[v]) {
            copy[v] = v;
        } else {
            copy[v] = uint32_t(m.positions.size());
            m.positions.push_back(sheet.positions[v]);
        }
    }
    for (const auto& t : sheet.triangles) m.triangles.push_back({copy[t[0]], copy[t[2]], copy[t[1]]});
    return m;
}

} // namespace meshoffset
