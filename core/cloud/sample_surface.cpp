// Paper §3.1; R2 sequence from Roberts (paper ref. [29]), folded into the triangle.
#include "cloud/sample_surface.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "error.h"
#include "parallel.h"
#include "random.h"

namespace meshoffset {

Samples sample_surface(const Mesh& mesh, const MeshTopology& topo, const SampleOptions& o)
{
    if (!(o.spacing > 0)) throw InputError(ExitCode::bad_distance, "sampling spacing must be > 0");
    auto face_sp = [&](uint32_t f) { return o.face_spacing ? (*o.face_spacing)[f] : o.spacing; };
    auto edge_sp = [&](const MeshTopology::Edge& e) {
        double sp = face_sp(e.faces[0]);
        if (e.face_count > 1) sp = std::min(sp, face_sp(e.faces[1]));
        if (o.edge_spacing) sp = std::min(sp, (*o.edge_spacing)[size_t(&e - topo.edges.data())]);
        return sp;
    };
    // Faces in chunks of about kChunkSamples samples (fixed by the mesh), each chunk's samples in
    // its own arrays, then joined in order: the same samples whatever the thread count.
    constexpr double kChunkSamples = 1 << 15;
    const uint32_t nf = uint32_t(mesh.triangles.size());
    std::vector<uint32_t> chunk_first{0};
    std::vector<double> chunk_expected{0};
    double expected = double(mesh.positions.size());
    for (uint32_t f = 0; f < nf; ++f) {
        const auto& t = mesh.triangles[f];
        const glm::dvec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
        const double want = 0.5 * glm::length(glm::cross(b - a, c - a)) / (face_sp(f) * face_sp(f));
        expected += want;
        chunk_expected.back() += want + 1;
        if (chunk_expected.back() >= kChunkSamples && f + 1 < nf) chunk_first.push_back(f + 1), chunk_expected.push_back(0);
    }
    chunk_first.push_back(nf);
    for (const auto& e : topo.edges) expected += glm::length(mesh.positions[e.v[1]] - mesh.positions[e.v[0]]) / edge_sp(e);
    if (expected > kMaxSamples)
        throw InputError(ExitCode::bad_distance, "tolerance too fine for this part: about " +
                                                     std::to_string(size_t(expected)) + " samples needed");

    const size_t chunks = chunk_first.size() - 1;
    std::vector<Samples> part(chunks);
    parallel_for(chunks, [&](size_t cb, size_t ce) {
        for (size_t ch = cb; ch < ce; ++ch) {
            Samples& out = part[ch];
            out.position.reserve(size_t(chunk_expected[ch]) + 16), out.feature.reserve(out.position.capacity());
            for (uint32_t f = chunk_first[ch]; f < chunk_first[ch + 1]; ++f) {
                const auto& t = mesh.triangles[f];
                const glm::dvec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
                const double area = 0.5 * glm::length(glm::cross(b - a, c - a));
                const bool has_clear = o.clear && o.clear->some_clear[f];
                // The dense sequence where the face is not clear, then (where some of it is) a
                // coarser one of its own where it is.
                for (int pass = 0; pass < (has_clear ? 2 : 1); ++pass) {
                    const double sp = face_sp(f) * (pass ? o.clear_coarsening : 1.0);
                    const uint64_t seed = pass ? o.seed ^ 0xC1EA5C1EA5ull : o.seed;
                    // Fractional counts are resolved by a per-face hash so that many tiny faces
                    // still get their share on average.
                    const double want = area / (sp * sp);
                    const size_t n = size_t(want) + (hash01(seed, f) < want - std::floor(want) ? 1 : 0);
                    const double u0 = hash01(seed ^ 0xA5A5A5A5ull, f), v0 = hash01(seed ^ 0x5A5A5A5Aull, f);
                    for (size_t i = 0; i < n; ++i) {
                        // The fractional parts, as fmod(x, 1) has them (both exact for x >= 0),
                        // without its cost: fmod was two thirds of the stage on the sample part.
                        const double x = u0 + kR2a1 * double(i + 1), y = v0 + kR2a2 * double(i + 1);
                        double u = x - std::floor(x), v = y - std::floor(y);
                        if (u + v > 1) u = 1 - u, v = 1 - v;
                        if (has_clear && o.clear->contains_uv(f, u, v) != (pass == 1)) continue;
                        out.position.push_back(a + u * (b - a) + v * (c - a));
                        out.feature.push_back({FeatureKind::face, f});
                    }
                }
            }
        }
    }, 1);
    size_t faces_total = 0;
    for (const Samples& p : part) faces_total += p.size();
    Samples s;
    if (chunks == 1) s = std::move(part[0]);
    s.position.reserve(std::max(faces_total, size_t(expected)) + mesh.triangles.size());
    s.feature.reserve(s.position.capacity());
    for (size_t ch = chunks == 1 ? 1 : 0; ch < chunks; ++ch) {
        s.position.insert(s.position.end(), part[ch].position.begin(), part[ch].position.end());
        s.feature.insert(s.feature.end(), part[ch].feature.begin(), part[ch].feature.end());
        part[ch] = Samples{};
    }
    for (uint32_t e = 0; e < topo.edges.size(); ++e) {
        const glm::dvec3 a = mesh.positions[topo.edges[e].v[0]], b = mesh.positions[topo.edges[e].v[1]];
        const size_t n = size_t(std::ceil(glm::length(b - a) / edge_sp(topo.edges[e])));
        for (size_t i = 1; i < n; ++i) {
            s.position.push_back(a + (double(i) / double(n)) * (b - a));
            s.feature.push_back({FeatureKind::edge, e});
        }
    }
    for (uint32_t v = 0; v < mesh.positions.size(); ++v) {
        if (topo.vertex_offsets[v] == topo.vertex_offsets[v + 1]) continue;
        s.position.push_back(mesh.positions[v]);
        s.feature.push_back({FeatureKind::vertex, v});
    }
    return s;
}

} // namespace meshoffset
