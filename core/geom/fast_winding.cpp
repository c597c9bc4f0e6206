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
    for (uint32_t k = first; k < first + count; ++k)
        for (uint32_t v : mesh_.triangles[order_[k]]) node.radius = std::max(node.radius, glm::length(mesh_.positions[v] - node.centre));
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
            w += glm::dot(r, node.area) / (4 * std::numbers::pi * dist * dist * dist);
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
