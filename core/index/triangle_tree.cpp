#include "index/triangle_tree.h"
#include "geom/triangle_distance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "error.h"
#include "parallel.h"

namespace meshoffset {
namespace {

// Triangles per leaf: fewer makes a deeper tree, more tests triangles a box test would skip.
constexpr uint32_t kLeaf = 4;
// Splits by surface area (a box is reached about as often as its area) down to this depth,
// median splits below it, which halve every range: the depth stays below kSahDepth +
// log2(2^32 / kLeaf) + 1.
constexpr int kSahDepth = 24;
constexpr int kMaxDepth = kSahDepth + 32;
constexpr int kBins = 16;
// Nodes of at most this many triangles get a frame box (TriangleTree::Frame): the bottom six
// levels, where axis-aligned boxes are loosest against a patch's own extent.
constexpr uint32_t kFrameTriangles = 256;
constexpr double kFrameThinness = 0.25;

void basis(const glm::dvec3& n, glm::dvec3& u, glm::dvec3& v)
{
    const glm::dvec3 h = std::abs(n.x) < 0.6 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    u = glm::normalize(glm::cross(n, h));
    v = glm::cross(n, u);
}

double half_area(const glm::dvec3& lo, const glm::dvec3& hi)
{
    const glm::dvec3 e = glm::max(hi - lo, glm::dvec3(0));
    return e.x * e.y + e.y * e.z + e.z * e.x;
}

double box_distance2(const glm::dvec3& p, const glm::dvec3& lo, const glm::dvec3& hi)
{
    const glm::dvec3 q = glm::clamp(p, lo, hi) - p;
    return glm::dot(q, q);
}

bool is_behind(const Mesh& m, uint32_t t, const glm::dvec3& p, const ClosestPoint& cp)
{
    const auto& tri = m.triangles[t];
    const glm::dvec3 a = m.positions[tri[0]];
    return glm::dot(p - cp.point, glm::cross(m.positions[tri[1]] - a, m.positions[tri[2]] - a)) < 0;
}

} // namespace

TriangleTree::TriangleTree(const Mesh& mesh) : mesh_(mesh)
{
    const size_t nt = mesh.triangles.size();
    if (nt == 0) return;
    std::vector<glm::dvec3> lo(nt), hi(nt), mid(nt);
    for (size_t t = 0; t < nt; ++t) {
        const auto& tri = mesh.triangles[t];
        const glm::dvec3 a = mesh.positions[tri[0]], b = mesh.positions[tri[1]], c = mesh.positions[tri[2]];
        lo[t] = glm::min(a, glm::min(b, c));
        hi[t] = glm::max(a, glm::max(b, c));
        mid[t] = 0.5 * (lo[t] + hi[t]);
    }
    order_.resize(nt);
    std::iota(order_.begin(), order_.end(), 0u);
    nodes_.reserve(2 * (nt / kLeaf + 1));
    nodes_.push_back({});
    struct Task {
        uint32_t node, b, e;
        int depth;
    };
    using Range = std::pair<uint32_t, uint32_t>; // of order_, per node
    // Splits node k.node of \p nodes (its box, then a leaf or two children appended, their
    // tasks pushed); every split reorders only its own range of order_.
    auto split = [&](const Task& k, std::vector<Node>& nodes, std::vector<Range>& range, std::vector<Task>& tasks) {
        range[k.node] = {k.b, k.e};
        glm::dvec3 blo(std::numeric_limits<double>::infinity()), bhi(-std::numeric_limits<double>::infinity());
        glm::dvec3 clo = blo, chi = bhi;
        for (uint32_t i = k.b; i < k.e; ++i) {
            const uint32_t t = order_[i];
            blo = glm::min(blo, lo[t]), bhi = glm::max(bhi, hi[t]);
            clo = glm::min(clo, mid[t]), chi = glm::max(chi, mid[t]);
        }
        nodes[k.node].lo = blo, nodes[k.node].hi = bhi;
        if (k.e - k.b <= kLeaf) {
            nodes[k.node].first = k.b, nodes[k.node].count = k.e - k.b;
            return;
        }
        const glm::dvec3 ext = chi - clo;
        uint32_t m = 0;
        if (k.depth < kSahDepth) {
            // Binned by centroid on each axis; the split of least area-weighted count.
            double best = std::numeric_limits<double>::infinity();
            int best_axis = -1, best_bin = 0;
            for (int a = 0; a < 3; ++a) {
                if (!(ext[a] > 0)) continue;
                uint32_t count[kBins] = {};
                glm::dvec3 bl[kBins], bh[kBins];
                for (int i = 0; i < kBins; ++i) bl[i] = glm::dvec3(std::numeric_limits<double>::infinity()), bh[i] = -bl[i];
                const double scale = kBins / ext[a];
                for (uint32_t i = k.b; i < k.e; ++i) {
                    const uint32_t t = order_[i];
                    const int bin = std::min(kBins - 1, int((mid[t][a] - clo[a]) * scale));
                    ++count[bin], bl[bin] = glm::min(bl[bin], lo[t]), bh[bin] = glm::max(bh[bin], hi[t]);
                }
                double right_cost[kBins] = {};
                glm::dvec3 rl = bl[kBins - 1], rh = bh[kBins - 1];
                uint32_t rn = 0;
                for (int i = kBins - 1; i > 0; --i) {
                    rl = glm::min(rl, bl[i]), rh = glm::max(rh, bh[i]), rn += count[i];
                    right_cost[i] = rn ? rn * half_area(rl, rh) : 0;
                }
                glm::dvec3 ll = bl[0], lh = bh[0];
                uint32_t ln = 0;
                for (int i = 0; i + 1 < kBins; ++i) {
                    ll = glm::min(ll, bl[i]), lh = glm::max(lh, bh[i]), ln += count[i];
                    if (ln == 0 || ln == k.e - k.b) continue;
                    const double cost = ln * half_area(ll, lh) + right_cost[i + 1];
                    if (cost < best) best = cost, best_axis = a, best_bin = i;
                }
            }
            if (best_axis >= 0) {
                const int a = best_axis;
                const double scale = kBins / ext[a];
                m = uint32_t(std::partition(order_.begin() + k.b, order_.begin() + k.e, [&](uint32_t t) {
                        return std::min(kBins - 1, int((mid[t][a] - clo[a]) * scale)) <= best_bin;
                    }) - order_.begin());
            }
        }
        if (m <= k.b || m >= k.e) {
            const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : ext.y >= ext.z ? 1 : 2;
            m = k.b + (k.e - k.b) / 2;
            std::nth_element(order_.begin() + k.b, order_.begin() + m, order_.begin() + k.e, [&](uint32_t s, uint32_t t) {
                return mid[s][axis] < mid[t][axis] || (mid[s][axis] == mid[t][axis] && s < t);
            });
        }
        const uint32_t left = uint32_t(nodes.size());
        nodes.push_back({}), nodes.push_back({});
        range.resize(nodes.size());
        nodes[k.node].first = left;
        tasks.push_back({left, k.b, m, k.depth + 1});
        tasks.push_back({left + 1, m, k.e, k.depth + 1});
    };
    // The upper levels one split after another; subtrees of at most kSubtree triangles each
    // apart (in parallel), then appended in a fixed order: the same tree for any thread count
    // (the golf-ball stand-in's 60 k triangles: 89 ms on one thread).
    constexpr uint32_t kSubtree = 2048;
    std::vector<Task> tasks{{0, 0, uint32_t(nt), 0}}, subtrees;
    std::vector<Range> range(1);
    while (!tasks.empty()) {
        const Task k = tasks.back();
        tasks.pop_back();
        if (k.e - k.b <= kSubtree) {
            subtrees.push_back(k);
            continue;
        }
        split(k, nodes_, range, tasks);
    }
    std::vector<std::vector<Node>> sub_nodes(subtrees.size());
    std::vector<std::vector<Range>> sub_range(subtrees.size());
    parallel_for(subtrees.size(), [&](size_t b, size_t e) {
        for (size_t s = b; s < e; ++s) {
            std::vector<Node>& nodes = sub_nodes[s];
            std::vector<Range>& r = sub_range[s];
            nodes.assign(1, Node{}), r.assign(1, Range{});
            std::vector<Task> local{{0, subtrees[s].b, subtrees[s].e, subtrees[s].depth}};
            while (!local.empty()) {
                const Task k = local.back();
                local.pop_back();
                split(k, nodes, r, local);
            }
        }
    }, 1);
    for (size_t s = 0; s < subtrees.size(); ++s) {
        // Local node i > 0 becomes base + i - 1; local 0 is the subtree's root, already numbered.
        const uint32_t base = uint32_t(nodes_.size());
        for (Node& node : sub_nodes[s])
            if (node.count == 0) node.first = base + node.first - 1;
        nodes_[subtrees[s].node] = sub_nodes[s][0], range[subtrees[s].node] = sub_range[s][0];
        nodes_.insert(nodes_.end(), sub_nodes[s].begin() + 1, sub_nodes[s].end());
        range.insert(range.end(), sub_range[s].begin() + 1, sub_range[s].end());
    }
    // Frames: the area-weighted mean normal and a basis around it; each box grown by a
    // relative 1e-9 of its coordinates and extent, far above the rounding of the projections.
    // Per node in parallel, numbered in node order.
    std::vector<Frame> frame_of(nodes_.size());
    std::vector<uint8_t> has_frame(nodes_.size(), 0);
    parallel_for(nodes_.size(), [&](size_t nb, size_t ne) {
        for (size_t i = nb; i < ne; ++i) {
            const auto [b, e] = range[i];
            if (e - b > kFrameTriangles) continue;
            glm::dvec3 sum(0);
            for (uint32_t q = b; q < e; ++q) {
                const auto& tri = mesh.triangles[order_[q]];
                sum += glm::cross(mesh.positions[tri[1]] - mesh.positions[tri[0]], mesh.positions[tri[2]] - mesh.positions[tri[0]]);
            }
            const double len = glm::length(sum);
            if (!(len > 0) || !std::isfinite(len)) continue;
            Frame& f = frame_of[i];
            f.axis[0] = sum / len;
            basis(f.axis[0], f.axis[1], f.axis[2]);
            for (int a = 0; a < 3; ++a) f.lo[a] = std::numeric_limits<double>::infinity(), f.hi[a] = -f.lo[a];
            for (uint32_t q = b; q < e; ++q)
                for (const uint32_t v : mesh.triangles[order_[q]])
                    for (int a = 0; a < 3; ++a) {
                        const double x = glm::dot(f.axis[a], mesh.positions[v]);
                        f.lo[a] = std::min(f.lo[a], x), f.hi[a] = std::max(f.hi[a], x);
                    }
            // Only where the frame's box is much thinner than the node's own (a patch at a slant
            // to the axes): elsewhere its test costs and passes nothing over.
            const glm::dvec3 ext = nodes_[i].hi - nodes_[i].lo;
            if (f.hi[0] - f.lo[0] > kFrameThinness * std::min({ext.x, ext.y, ext.z})) continue;
            const glm::dvec3 big = glm::max(glm::abs(nodes_[i].lo), glm::abs(nodes_[i].hi));
            const double slack = 1e-9 * (big.x + big.y + big.z + glm::length(nodes_[i].hi - nodes_[i].lo));
            for (int a = 0; a < 3; ++a) f.lo[a] -= slack, f.hi[a] += slack;
            has_frame[i] = 1;
        }
    }, 64);
    for (uint32_t i = 0; i < nodes_.size(); ++i)
        if (has_frame[i]) nodes_[i].frame = uint32_t(frames_.size()), frames_.push_back(frame_of[i]);
    // Grown one array a task: their zero-fill is the first touch of some 230 bytes a triangle.
    parallel_jobs({[&] { corners_.resize(3 * nt); }, [&] { planes_.resize(nt); }, [&] { discs_.resize(nt); }, [&] { edges_.resize(nt); }});
    parallel_for(nt, [&](size_t sb, size_t se) {
        for (size_t i = sb; i < se; ++i) {
            for (int j = 0; j < 3; ++j) corners_[3 * i + j] = mesh.positions[mesh.triangles[order_[i]][j]];
            const glm::dvec3 e1 = corners_[3 * i + 1] - corners_[3 * i], e2 = corners_[3 * i + 2] - corners_[3 * i];
            const glm::dvec3 n = glm::cross(e1, e2);
            const double len = glm::length(n), l1 = glm::length(e1), l2 = glm::length(e2);
            // The computed normal's direction is off by about 1e-16 / sin(angle at the corner): the
            // triangle lies within 1e-16 L / sin of its plane. Below a sine of 1e-4 the plane is
            // not trusted (a zero normal passes every triangle on); above it, a slack of 1e-11 L
            // covers that and the rounding of the plane distance.
            if (len > 1e-4 * l1 * l2 && std::isfinite(len)) {
                const glm::dvec3 unit = n / len;
                planes_[i] = {unit, glm::dot(unit, corners_[3 * i]), 1e-11 * std::max({l1, l2, glm::length(e2 - e1)})};
            } else {
                planes_[i] = {glm::dvec3(0), 0, 0};
            }
            const glm::dvec3 centre = (corners_[3 * i] + corners_[3 * i + 1] + corners_[3 * i + 2]) / 3.0;
            double radius = 0;
            for (int j = 0; j < 3; ++j) radius = std::max(radius, glm::length(corners_[3 * i + j] - centre));
            // Rounding of the centre, the radius and the lateral distance is far below 1e-9 of them.
            discs_[i] = {centre, radius * (1 + 1e-9) + planes_[i].slack};
            edges_[i] = {};
            if (planes_[i].normal != glm::dvec3(0))
                for (int j = 0; j < 3; ++j) {
                    const glm::dvec3 a = corners_[3 * i + j], b = corners_[3 * i + (j + 1) % 3], c = corners_[3 * i + (j + 2) % 3];
                    glm::dvec3 m = glm::normalize(glm::cross(b - a, planes_[i].normal));
                    if (glm::dot(m, c - a) > 0) m = -m;
                    edges_[i].normal[j] = m, edges_[i].offset[j] = glm::dot(m, a - centre);
                }
        }
    });
}

double TriangleTree::frame_distance2(uint32_t i, const glm::dvec3& p) const
{
    const Frame& f = frames_[i];
    double d2 = 0;
    for (int a = 0; a < 3; ++a) {
        const double x = glm::dot(f.axis[a], p);
        const double out = std::max({0.0, f.lo[a] - x, x - f.hi[a]});
        d2 += out * out;
    }
    return d2;
}

bool TriangleTree::may_reach(size_t k, const glm::dvec3& p, double r2) const
{
    const double h = std::abs(glm::dot(planes_[k].normal, p) - planes_[k].offset) - planes_[k].slack;
    if (h > 0 && h * h > r2) return false;
    const double h2 = h > 0 ? h * h : 0;
    // Past an edge line by more than the rounding of the normals (their directions are good to
    // about 1e-12 where the plane is trusted) and of the offsets; |v|_1 >= |v| without a root.
    const glm::dvec3 v = p - discs_[k].centre;
    const double size = std::abs(v.x) + std::abs(v.y) + std::abs(v.z) + discs_[k].radius;
    const Edges& e = edges_[k];
    const double out = std::max({glm::dot(e.normal[0], v) - e.offset[0], glm::dot(e.normal[1], v) - e.offset[1],
                                 glm::dot(e.normal[2], v) - e.offset[2]}) -
                       1e-9 * size;
    if (out > 0 && out * out + h2 > r2) return false;
    // The triangle lies within its disc around the centroid: a point beside the disc is at
    // least its lateral distance past the rim from it, as well as h (beyond a corner, where
    // the edge lines understate it).
    const glm::dvec3 w = v - glm::dot(v, planes_[k].normal) * planes_[k].normal;
    const double beside = std::sqrt(glm::dot(w, w)) - discs_[k].radius - 1e-9 * size;
    return !(beside > 0 && beside * beside + h2 > r2);
}

template <class F> void TriangleTree::visit_group(const glm::dvec3* p, int n, double* r2, F&& f) const
{
    if (nodes_.empty() || n <= 0) return;
    struct Entry {
        uint32_t node, mask;
        double box2[kGroup];
    };
    // The points' box, grown by the largest reach: a node beyond it is beyond every point's
    // reach, one test instead of one a point (the far child of most nodes on the way down).
    glm::dvec3 glo = p[0], ghi = p[0];
    double reach2 = 0;
    for (int j = 0; j < n; ++j) glo = glm::min(glo, p[j]), ghi = glm::max(ghi, p[j]), reach2 = std::max(reach2, r2[j]);
    const double reach = std::sqrt(reach2) * (1 + 1e-12);
    glo -= reach, ghi += reach;
    // Which of the points in \p mask reach node \p i; the least of their box distances.
    auto open = [&](uint32_t i, uint32_t mask, Entry& e) {
        e.node = i, e.mask = 0;
        double least = std::numeric_limits<double>::infinity();
        const Node& node = nodes_[i];
        if (node.lo.x > ghi.x || node.lo.y > ghi.y || node.lo.z > ghi.z || node.hi.x < glo.x || node.hi.y < glo.y ||
            node.hi.z < glo.z)
            return least;
        for (; mask; mask &= mask - 1) {
            const int j = __builtin_ctz(mask);
            e.box2[j] = box_distance2(p[j], nodes_[i].lo, nodes_[i].hi);
            if (e.box2[j] <= r2[j]) e.mask |= 1u << j, least = std::min(least, e.box2[j]);
        }
        return least;
    };
    Entry stack[kMaxDepth + 2];
    int top = 0;
    open(0, (1u << n) - 1, stack[top]);
    if (stack[top].mask) ++top;
    while (top) {
        const Entry& at = stack[--top]; // read before the children overwrite it
        uint32_t mask = 0; // those whose r2 shrank since it was pushed drop out
        for (uint32_t m = at.mask; m; m &= m - 1)
            if (at.box2[__builtin_ctz(m)] <= r2[__builtin_ctz(m)]) mask |= 1u << __builtin_ctz(m);
        if (!mask) continue;
        const Node& nd = nodes_[at.node];
        if (nd.count) {
            for (uint32_t k = nd.first; k < nd.first + nd.count; ++k)
                for (uint32_t m = mask; m; m &= m - 1) {
                    const int j = __builtin_ctz(m);
                    if (!may_reach(k, p[j], r2[j])) continue;
                    f(j, order_[k], closest_point_on_triangle(p[j], corners_[3 * k], corners_[3 * k + 1], corners_[3 * k + 2]));
                }
            continue;
        }
        // Both children opened in place; the nearer on top, as in visit().
        const uint32_t left = nd.first;
        const double dl = open(left, mask, stack[top]), dr = open(left + 1, mask, stack[top + 1]);
        if (dl <= dr) std::swap(stack[top], stack[top + 1]);
        if (stack[top].mask) {
            ++top;
            if (stack[top].mask) ++top;
        } else if (stack[top + 1].mask) {
            stack[top] = stack[top + 1], ++top;
        }
    }
}

template <class F> bool TriangleTree::visit(const glm::dvec3& p, double& r2, F&& f) const
{
    if (nodes_.empty()) return false;
    const double root2 = box_distance2(p, nodes_[0].lo, nodes_[0].hi);
    if (root2 > r2) return false;
    struct Entry {
        uint32_t node;
        double box2;
    } stack[kMaxDepth + 2];
    int top = 0;
    stack[top++] = {0, root2};
    while (top) {
        const Entry at = stack[--top];
        if (at.box2 > r2) continue; // r2 shrank since it was pushed
        const Node& n = nodes_[at.node];
        if (n.frame != kNoTriangle && frame_distance2(n.frame, p) > r2) continue;
        if (n.count) {
            for (uint32_t k = n.first; k < n.first + n.count; ++k) {
                if (!may_reach(k, p, r2)) continue;
                const ClosestPoint cp = closest_point_on_triangle(p, corners_[3 * k], corners_[3 * k + 1], corners_[3 * k + 2]);
                if (f(order_[k], cp)) return true;
            }
            continue;
        }
        const Node &l = nodes_[n.first], &r = nodes_[n.first + 1];
        const double dl = box_distance2(p, l.lo, l.hi), dr = box_distance2(p, r.lo, r.hi);
        // The nearer child on top: early exits and shrinking radii come sooner.
        const Entry near = dl <= dr ? Entry{n.first, dl} : Entry{n.first + 1, dr};
        const Entry far = dl <= dr ? Entry{n.first + 1, dr} : Entry{n.first, dl};
        if (far.box2 <= r2) stack[top++] = far;
        if (near.box2 <= r2) stack[top++] = near;
    }
    return false;
}

bool TriangleTree::any_near_triangle(const std::array<glm::dvec3, 3>& s, double radius, uint32_t except,
                                     const Plane3* behind) const
{
    if (nodes_.empty()) return false;
    const glm::dvec3 lo = glm::min(s[0], glm::min(s[1], s[2])), hi = glm::max(s[0], glm::max(s[1], s[2]));
    const glm::dvec3 cross = glm::cross(s[1] - s[0], s[2] - s[0]);
    const double len = glm::length(cross);
    const glm::dvec3 n = len > 0 ? cross / len : glm::dvec3(0);
    const double h0 = glm::dot(n, s[0]);
    const double r2 = radius * radius;
    // Lower bounds on the distance from s to a box: the boxes' gap, and the gap between the
    // box's extent along s's normal and s's plane.
    auto box_gap2 = [&](const glm::dvec3& blo, const glm::dvec3& bhi) {
        const glm::dvec3 g = glm::max(glm::max(blo - hi, lo - bhi), glm::dvec3(0));
        const glm::dvec3 c = 0.5 * (blo + bhi), e = 0.5 * (bhi - blo);
        const double along = glm::dot(n, c) - h0, reach = glm::dot(glm::abs(n), e);
        const double plane = std::max(0.0, std::abs(along) - reach);
        if (behind && behind->front_margin < 0 &&
            glm::dot(behind->normal, c) + glm::dot(glm::abs(behind->normal), e) <= behind->offset)
            return r2;
        return std::max(glm::dot(g, g), plane * plane);
    };
    uint32_t stack[kMaxDepth + 2];
    int top = 0;
    if (box_gap2(nodes_[0].lo, nodes_[0].hi) >= r2) return false;
    stack[top++] = 0;
    while (top) {
        const Node& nd = nodes_[stack[--top]];
        if (nd.count) {
            for (uint32_t k = nd.first; k < nd.first + nd.count; ++k) {
                if (order_[k] == except) continue;
                const std::array<glm::dvec3, 3> t{corners_[3 * k], corners_[3 * k + 1], corners_[3 * k + 2]};
                const glm::dvec3 tlo = glm::min(t[0], glm::min(t[1], t[2])), thi = glm::max(t[0], glm::max(t[1], t[2]));
                if (box_gap2(tlo, thi) >= r2) continue;
                if (behind && glm::dot(behind->normal, t[0]) <= behind->offset && glm::dot(behind->normal, t[1]) <= behind->offset &&
                    glm::dot(behind->normal, t[2]) <= behind->offset) {
                    if (behind->front_margin < 0) continue;
                    const Plane& pl = planes_[k];
                    const double need = pl.offset + pl.slack + behind->front_margin;
                    if (pl.normal != glm::dvec3(0) && glm::dot(pl.normal, s[0]) > need && glm::dot(pl.normal, s[1]) > need &&
                        glm::dot(pl.normal, s[2]) > need)
                        continue;
                }
                if (triangle_distance2(s, t) < r2) return true;
            }
            continue;
        }
        for (uint32_t c = nd.first; c < nd.first + 2; ++c)
            if (box_gap2(nodes_[c].lo, nodes_[c].hi) < r2) stack[top++] = c;
    }
    return false;
}

bool TriangleTree::any_closer(const glm::dvec3& p, double radius) const
{
    double r2 = radius * radius;
    return visit(p, r2, [&](uint32_t, const ClosestPoint& cp) { return cp.distance2 < r2; });
}

double TriangleTree::distance2_within(const glm::dvec3& p, double radius) const
{
    double r2 = radius * radius, best = std::numeric_limits<double>::infinity();
    visit(p, r2, [&](uint32_t, const ClosestPoint& cp) {
        if (cp.distance2 <= r2) best = r2 = cp.distance2;
        return false;
    });
    return best;
}

ClosestPoint TriangleTree::closest_within(const glm::dvec3& p, double radius) const
{
    double r2 = radius * radius;
    ClosestPoint best{};
    best.distance2 = std::numeric_limits<double>::infinity();
    visit(p, r2, [&](uint32_t, const ClosestPoint& cp) {
        if (cp.distance2 <= r2 && cp.distance2 < best.distance2) best = cp, r2 = cp.distance2;
        return false;
    });
    return best;
}

namespace {

//! The directions from the closest points met so far, for the rule that two walls facing each
//! other make a point interior: faces() says whether \p u is nearly opposite one of them.
class FacingDirections {
public:
    explicit FacingDirections(double cos_limit = 1) : cos_limit_(cos_limit) {}
    bool faces(const glm::dvec3& p, const ClosestPoint& cp)
    {
        const glm::dvec3 u = (p - cp.point) / std::sqrt(cp.distance2);
        for (int i = 0; i < n_; ++i)
            if (glm::dot(u, dirs_[i]) < -cos_limit_) return true;
        if (n_ < kMax) dirs_[n_++] = u;
        return false;
    }

private:
    static constexpr int kMax = 16;
    glm::dvec3 dirs_[kMax];
    int n_ = 0;
    double cos_limit_;
};

} // namespace

double TriangleTree::distance2_and_facing(const glm::dvec3& p, double radius, double facing, double cos_limit,
                                          bool& opposed) const
{
    double d2 = 0;
    uint8_t o = 0;
    distance2_and_facing_group(&p, 1, radius, facing, cos_limit, &d2, &o);
    opposed = o;
    return d2;
}

void TriangleTree::distance2_and_facing_group(const glm::dvec3* p, int n, double radius, double facing, double cos_limit,
                                              double* d2, uint8_t* opposed) const
{
    MO_ASSERT(n <= kGroup);
    FacingDirections dirs[kGroup] = {};
    double r2[kGroup];
    const double f2 = facing * facing;
    for (int i = 0; i < n; ++i)
        dirs[i] = FacingDirections(cos_limit), opposed[i] = 0, r2[i] = radius * radius,
        d2[i] = std::numeric_limits<double>::infinity();
    visit_group(p, n, r2, [&](int i, uint32_t, const ClosestPoint& cp) {
        if (cp.distance2 < d2[i] && cp.distance2 <= r2[i]) d2[i] = cp.distance2, r2[i] = std::max(d2[i], std::min(f2, r2[i]));
        if (!opposed[i] && cp.distance2 <= f2 && cp.distance2 > 0) opposed[i] = dirs[i].faces(p[i], cp);
    });
}

bool TriangleTree::clear_and_unopposed(const glm::dvec3& p, double limit, double radius, double cos_limit,
                                       uint32_t* witness, bool* behind,
                                       std::vector<std::pair<uint32_t, ClosestPoint>>* within) const
{
    FacingDirections dirs(cos_limit);
    const double l2 = limit * limit, r2 = radius * radius;
    // The same walk as for_each_within(p, radius) where limit <= radius (the rule's case).
    double reach2 = std::max(r2, l2);
    if (behind) *behind = false;
    if (within) within->clear();
    // A true answer walks every triangle within the radius: behind_within()'s too.
    const bool stopped = visit(p, reach2, [&](uint32_t t, const ClosestPoint& cp) {
        if (behind && !*behind && cp.distance2 < r2) *behind = is_behind(mesh_, t, p, cp);
        if (within && cp.distance2 <= r2) within->push_back({t, cp});
        if (cp.distance2 < l2) {
            if (witness) *witness = t;
            return true;
        }
        if (cp.distance2 > r2 || cp.distance2 == 0 || !dirs.faces(p, cp)) return false;
        if (witness) *witness = kNoTriangle;
        return true;
    });
    return !stopped;
}

ClosestPoint TriangleTree::closest_on(const glm::dvec3& p, uint32_t t) const
{
    const auto& tri = mesh_.triangles[t];
    return closest_point_on_triangle(p, mesh_.positions[tri[0]], mesh_.positions[tri[1]], mesh_.positions[tri[2]]);
}


bool TriangleTree::behind_within(const glm::dvec3& p, double radius) const
{
    double r2 = radius * radius;
    return visit(p, r2, [&](uint32_t t, const ClosestPoint& cp) { return cp.distance2 < r2 && is_behind(mesh_, t, p, cp); });
}

bool TriangleTree::behind_plane(uint32_t t, const glm::dvec3& p, const ClosestPoint& cp) const
{
    return is_behind(mesh_, t, p, cp);
}

int TriangleTree::trim_class(const glm::dvec3& p, double deep, double limit, double radius, double cos_limit,
                             double behind, bool* behind_found, uint32_t* witness) const
{
    int cls = 0;
    uint8_t found = 0;
    uint32_t by = kNoTriangle;
    trim_class_group(&p, 1, deep, limit, radius, cos_limit, behind, &cls, &found, &by);
    if (behind_found) *behind_found = found;
    if (witness) *witness = by;
    return cls;
}

void TriangleTree::trim_class_group(const glm::dvec3* p, int n, double deep, double limit, double radius, double cos_limit,
                                    double behind, int* cls, uint8_t* behind_found, uint32_t* witness) const
{
    MO_ASSERT(n <= kGroup);
    FacingDirections dirs[kGroup];
    double r2[kGroup];
    bool near[kGroup], is_deep[kGroup], found[kGroup];
    const double d2 = deep * deep, l2 = limit * limit, rr2 = radius * radius, b2 = behind * behind;
    for (int i = 0; i < n; ++i) {
        dirs[i] = FacingDirections(cos_limit), r2[i] = std::max(rr2, l2);
        near[i] = is_deep[i] = found[i] = false;
        if (witness) witness[i] = kNoTriangle;
    }
    // As trim_class(): once near, only a deeper triangle changes the answer; once deep, none.
    visit_group(p, n, r2, [&](int i, uint32_t t, const ClosestPoint& cp) {
        if (is_deep[i]) return;
        if (cp.distance2 < d2) {
            is_deep[i] = true, r2[i] = -1;
            return;
        }
        if (cp.distance2 < l2 && !near[i]) {
            near[i] = true;
            if (witness) witness[i] = t;
        }
        if (!found[i] && behind_found && cp.distance2 < b2) found[i] = is_behind(mesh_, t, p[i], cp);
        if (!near[i] && cp.distance2 <= rr2 && cp.distance2 > 0) near[i] = dirs[i].faces(p[i], cp);
        if (near[i]) r2[i] = d2;
    });
    for (int i = 0; i < n; ++i) {
        cls[i] = is_deep[i] ? 0 : near[i] ? 1 : 2;
        if (behind_found) behind_found[i] = found[i];
    }
}

void TriangleTree::for_each_within(const glm::dvec3& p, double radius,
                                   const std::function<void(uint32_t, const ClosestPoint&)>& fn) const
{
    double r2 = radius * radius;
    visit(p, r2, [&](uint32_t t, const ClosestPoint& cp) {
        if (cp.distance2 <= r2) fn(t, cp);
        return false;
    });
}

} // namespace meshoffset
