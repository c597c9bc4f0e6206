#include "geom/fast_winding.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "geom/winding.h"

namespace meshoffset {
namespace {

constexpr uint32_t kLeafSize = 8;

} // namespace

FastWinding::FastWinding(const Mesh& mesh) : mesh_(mesh)
{
    const size_t n = mesh.triangles.size();
    order_.resize(n);
    std::iota(order_.begin(), order_.end(), 0u);
    centroid_.resize(n);
    for (size_t f = 0; f < n; ++f) {
        const auto& t = mesh.triangles[f];
        centroid_[f] = (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) / 3.0;
    }
    nodes_.reserve(2 * (n / kLeafSize + 1));
    if (n) build(0, uint32_t(n));
}

uint32_t FastWinding::build(uint32_t first, uint32_t count)
{
    const uint32_t id = uint32_t(nodes_.size());
    nodes_.push_back({});
    Node node;
    double weight = 0;
    glm::dvec3 lo(1e300), hi(-1e300);
    for (uint32_t k = first; k < first + count; ++k) {
        const auto& t = mesh_.triangles[order_[k]];
        const glm::dvec3 a = mesh_.positions[t[0]], b = mesh_.positions[t[1]], c = mesh_.positions[t[2]];
        const glm::dvec3 va = 0.5 * glm::cross(b - a, c - a);
        const double w = glm::length(va);
        node.area += va;
        node.centre += w * centroid_[order_[k]];
        weight += w;
        lo = glm::min(lo, centroid_[order_[k]]), hi = glm::max(hi, centroid_[order_[k]]);
    }
    node.centre = weight > 0 ? node.centre / weight : 0.5 * (lo + hi);
    for (uint32_t k = first; k < first + count; ++k) {
        const auto& t = mesh_.triangles[order_[k]];
        for (uint32_t v : t) node.radius = std::max(node.radius, glm::length(mesh_.positions[v] - node.centre));
        // The second moment: the integral of (x - centre) over a triangle is its area times
        // (centroid - centre), exactly, so the order-2 term needs nothing finer.
        const glm::dvec3 va = 0.5 * glm::cross(mesh_.positions[t[1]] - mesh_.positions[t[0]], mesh_.positions[t[2]] - mesh_.positions[t[0]]);
        const glm::dvec3 off = centroid_[order_[k]] - node.centre;
        for (int i = 0; i < 3; ++i) node.moment[i] += va[i] * off;
    }
    if (count <= kLeafSize) {
        node.first = first, node.count = count;
    } else {
        // Median split of the centroids along the box's longest axis.
        const glm::dvec3 ext = hi - lo;
        const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : ext.y >= ext.z ? 1 : 2;
        const uint32_t half = count / 2;
        std::nth_element(order_.begin() + first, order_.begin() + first + half, order_.begin() + first + count,
                         [&](uint32_t x, uint32_t y) { return centroid_[x][axis] < centroid_[y][axis]; });
        node.left = build(first, half);
        node.right = build(first + half, count - half);
    }
    nodes_[id] = node;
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
        const Node& node = nodes_[stack[--top]];
        const glm::dvec3 r = node.centre - q;
        const double dist = glm::length(r);
        if (dist > kFarRatio * node.radius) {
            // Order 2 (Barill et al. 2018): the dipole, and the gradient of its kernel
            // (I / |r|^3 - 3 r r^T / |r|^5) / 4 pi against the second moment.
            const double d2 = dist * dist, d3 = d2 * dist;
            const double trace = node.moment[0].x + node.moment[1].y + node.moment[2].z;
            const double rmr = r.x * glm::dot(node.moment[0], r) + r.y * glm::dot(node.moment[1], r) + r.z * glm::dot(node.moment[2], r);
            w += (glm::dot(r, node.area) + trace - 3 * rmr / d2) / (4 * std::numbers::pi * d3);
        } else if (node.count) {
            for (uint32_t k = node.first; k < node.first + node.count; ++k) {
                const auto& t = mesh_.triangles[order_[k]];
                w += triangle_winding_fast(q, mesh_.positions[t[0]], mesh_.positions[t[1]], mesh_.positions[t[2]]);
            }
        } else {
            stack[top++] = node.left;
            stack[top++] = node.right;
        }
    }
    return w;
}

} // namespace meshoffset
