#include "geom/fast_winding.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "error.h"
#include "geom/winding.h"

namespace meshoffset {
namespace {

constexpr uint32_t kLeafSize = 8;

} // namespace

FastWinding::FastWinding(const Mesh& mesh)
{
    const size_t n = mesh.triangles.size();
    std::vector<uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);
    std::vector<glm::dvec3> centroid(n);
    for (size_t f = 0; f < n; ++f) {
        const auto& t = mesh.triangles[f];
        centroid[f] = (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) / 3.0;
    }
    nodes_.reserve(2 * (n / kLeafSize + 1));
    far_.reserve(nodes_.capacity());
    tri_.resize(n);
    if (n) build(mesh, order, centroid, 0, uint32_t(n));
}

uint32_t FastWinding::build(const Mesh& mesh, std::vector<uint32_t>& order, const std::vector<glm::dvec3>& centroid,
                            uint32_t first, uint32_t count)
{
    const uint32_t id = uint32_t(nodes_.size());
    nodes_.push_back({});
    far_.push_back({});
    Node node;
    Far far;
    double weight = 0, radius = 0;
    glm::dvec3 lo(1e300), hi(-1e300);
    for (uint32_t k = first; k < first + count; ++k) {
        const auto& t = mesh.triangles[order[k]];
        const glm::dvec3 a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
        const glm::dvec3 va = 0.5 * glm::cross(b - a, c - a);
        const double w = glm::length(va);
        far.area += va;
        node.centre += w * centroid[order[k]];
        weight += w;
        lo = glm::min(lo, centroid[order[k]]), hi = glm::max(hi, centroid[order[k]]);
    }
    node.centre = weight > 0 ? node.centre / weight : 0.5 * (lo + hi);
    for (uint32_t k = first; k < first + count; ++k) {
        const auto& t = mesh.triangles[order[k]];
        for (uint32_t v : t) radius = std::max(radius, glm::length(mesh.positions[v] - node.centre));
        // The second moment: the integral of (x - centre) over a triangle is its area times
        // (centroid - centre), exactly, so the order-2 term needs nothing finer.
        const glm::dvec3 va = 0.5 * glm::cross(mesh.positions[t[1]] - mesh.positions[t[0]], mesh.positions[t[2]] - mesh.positions[t[0]]);
        const glm::dvec3 off = centroid[order[k]] - node.centre;
        for (int i = 0; i < 3; ++i) far.moment[i] += va[i] * off;
    }
    node.far = kFarRatio * radius;
    far.trace = far.moment[0].x + far.moment[1].y + far.moment[2].z;
    if (count <= kLeafSize) {
        node.first = first, node.count = uint16_t(count), node.corner = uint32_t(corner_.size());
        uint32_t ids[3 * kLeafSize];
        uint32_t distinct = 0;
        for (uint32_t k = first; k < first + count; ++k)
            for (int j = 0; j < 3; ++j) {
                const uint32_t v = mesh.triangles[order[k]][j];
                uint32_t at = 0;
                while (at < distinct && ids[at] != v) ++at;
                if (at == distinct) ids[distinct++] = v, corner_.push_back(mesh.positions[v]);
                tri_[k][j] = uint8_t(at);
            }
        node.corners = uint16_t(distinct);
    } else {
        // Median split of the centroids along the box's longest axis.
        const glm::dvec3 ext = hi - lo;
        const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : ext.y >= ext.z ? 1 : 2;
        const uint32_t half = count / 2;
        std::nth_element(order.begin() + first, order.begin() + first + half, order.begin() + first + count,
                         [&](uint32_t x, uint32_t y) { return centroid[x][axis] < centroid[y][axis]; });
        const uint32_t left = build(mesh, order, centroid, first, half);
        MO_ASSERT(left == id + 1);
        node.right = build(mesh, order, centroid, first + half, count - half);
    }
    nodes_[id] = node;
    far_[id] = far;
    return id;
}

double FastWinding::operator()(const glm::dvec3& q) const
{
    if (nodes_.empty()) return 0;
    double w = 0;
    uint32_t stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top) {
        const uint32_t id = stack[--top];
        const Node& node = nodes_[id];
        const glm::dvec3 r = node.centre - q;
        const double r2 = glm::dot(r, r);
        // Well inside the far ball: no square root to say so (the test below decides the rest
        // exactly as it always did).
        const bool near = r2 < node.far * node.far * (1 - 1e-9);
        const double dist = near ? 0.0 : std::sqrt(r2);
        if (!near && dist > node.far) {
            // Order 2 (Barill et al. 2018): the dipole, and the gradient of its kernel
            // (I / |r|^3 - 3 r r^T / |r|^5) / 4 pi against the second moment.
            const Far& f = far_[id];
            const double d2 = dist * dist, d3 = d2 * dist;
            const double rmr = r.x * glm::dot(f.moment[0], r) + r.y * glm::dot(f.moment[1], r) + r.z * glm::dot(f.moment[2], r);
            w += (glm::dot(r, f.area) + f.trace - 3 * rmr / d2) / (4 * std::numbers::pi * d3);
        } else if (node.count) {
            // Each distinct corner's offset and length once.
            glm::dvec3 x[3 * kLeafSize];
            double len[3 * kLeafSize];
            for (uint32_t c = 0; c < node.corners; ++c) x[c] = corner_[node.corner + c] - q, len[c] = glm::length(x[c]);
            for (uint32_t k = node.first; k < node.first + node.count; ++k) {
                const auto& t = tri_[k];
                w += triangle_winding_fast(x[t[0]], x[t[1]], x[t[2]], len[t[0]], len[t[1]], len[t[2]]);
            }
        } else {
            stack[top++] = id + 1;
            stack[top++] = node.right;
        }
    }
    return w;
}

} // namespace meshoffset
