// Upper bound of a six-view prefilter's recall (issue 6): the share of an offset surface that
// is seen from at least one of the six axis directions at all. Any rule that marks a point
// valid because a view sees it can find no more. Measured on the finished offset mesh, sampled
// by area (the dense cloud's valid points are spread by area too), against per-view z-buffers
// of the same mesh; generous on purpose (a sample counts as seen if it is within two pixels in
// depth of the nearest surface over its 3x3 pixels, and its face must face the view), so that it
// stays an upper bound.
//
// Usage: visibility_bound OFFSET_MESH [PIXEL]   (PIXEL: world units, default 1/2000 of the diagonal)
// Prints one JSON line: samples, seen (fraction seen from any view), per_view (six fractions).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <vector>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <nlohmann/json.hpp>

#include "io/load_mesh.h"
#include "cloud/sample_surface.h"
#include "types/topology.h"

using namespace meshoffset;

namespace {

constexpr double kTestable = 0.05; // render/surfel_rule.h kMinFacing: what the prefilter judges from a view

struct DepthMap {
    int axis, sign, u, v, w, h;
    double px;
    glm::dvec3 lo;
    std::vector<double> depth; // nearest surface towards the viewer; -inf where empty

    DepthMap(int axis_, int sign_, const Box& box, double pixel) : axis(axis_), sign(sign_), px(pixel), lo(box.lo)
    {
        u = (axis + 1) % 3, v = (axis + 2) % 3;
        w = int(std::ceil((box.hi[u] - box.lo[u]) / px)) + 3;
        h = int(std::ceil((box.hi[v] - box.lo[v]) / px)) + 3;
        depth.assign(size_t(w) * h, -std::numeric_limits<double>::infinity());
    }
    double key(const glm::dvec3& p) const { return sign * p[axis]; } // larger = nearer the viewer
    void splat(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c)
    {
        const double ax = (a[u] - lo[u]) / px, ay = (a[v] - lo[v]) / px, bx = (b[u] - lo[u]) / px,
                     by = (b[v] - lo[v]) / px, cx = (c[u] - lo[u]) / px, cy = (c[v] - lo[v]) / px;
        const double area = (bx - ax) * (cy - ay) - (cx - ax) * (by - ay);
        if (area == 0) return;
        const int x0 = std::max(0, int(std::floor(std::min({ax, bx, cx})))), x1 = std::min(w - 1, int(std::ceil(std::max({ax, bx, cx}))));
        const int y0 = std::max(0, int(std::floor(std::min({ay, by, cy})))), y1 = std::min(h - 1, int(std::ceil(std::max({ay, by, cy}))));
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                const double qx = x + 0.5, qy = y + 0.5;
                const double l0 = ((bx - qx) * (cy - qy) - (cx - qx) * (by - qy)) / area;
                const double l1 = ((cx - qx) * (ay - qy) - (ax - qx) * (cy - qy)) / area;
                const double l2 = 1 - l0 - l1;
                if (l0 < 0 || l1 < 0 || l2 < 0) continue;
                const double z = l0 * key(a) + l1 * key(b) + l2 * key(c);
                double& d = depth[size_t(y) * w + x];
                d = std::max(d, z);
            }
    }
    bool sees(const glm::dvec3& p) const
    {
        const int x = int((p[u] - lo[u]) / px), y = int((p[v] - lo[v]) / px);
        double nearest = std::numeric_limits<double>::infinity();
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                const int xx = x + dx, yy = y + dy;
                if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
                const double d = depth[size_t(yy) * w + xx];
                if (std::isfinite(d)) nearest = std::min(nearest, d);
            }
        return !std::isfinite(nearest) || key(p) + 2 * px >= nearest;
    }
    double facing(const glm::dvec3& n) const { return sign * n[axis]; }
};

} // namespace

int main(int argc, char** argv)
{
    if (argc < 2) {
        std::fprintf(stderr, "usage: visibility_bound OFFSET_MESH [PIXEL]\n");
        return 2;
    }
    const Mesh m = load_mesh(argv[1]).mesh;
    const Box box = bounding_box(m);
    const double pixel = argc > 2 ? std::atof(argv[2]) : box.diagonal() / 2000;
    std::vector<DepthMap> views;
    for (int axis = 0; axis < 3; ++axis)
        for (int sign : {1, -1}) views.emplace_back(axis, sign, box, pixel);
    for (auto& view : views)
        for (const auto& t : m.triangles) view.splat(m.positions[t[0]], m.positions[t[1]], m.positions[t[2]]);
    const Samples s = sample_surface(m, build_topology(m), {.spacing = 4 * pixel, .seed = 1});
    std::array<size_t, 6> per{};
    size_t seen = 0, counted = 0, testable = 0;
    for (size_t i = 0; i < s.size(); ++i) {
        // Face samples only, so that each has one normal; a view sees only what faces it (an
        // edge-on wall leaves its pixels empty, and an empty pixel must not count as a view).
        if (s.feature[i].kind != FeatureKind::face) continue;
        const auto& t = m.triangles[s.feature[i].entity];
        const glm::dvec3 nrm = glm::cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]);
        ++counted;
        bool any = false, tested = false;
        for (int k = 0; k < 6; ++k) {
            const double f = views[k].facing(nrm) / glm::length(nrm);
            if (f > 0 && views[k].sees(s.position[i])) ++per[k], any = true, tested |= f >= kTestable;
        }
        seen += any, testable += tested;
    }
    const double n = double(std::max<size_t>(1, counted));
    nlohmann::ordered_json j = {{"samples", counted}, {"seen", seen / n}, {"seen_judged", testable / n}, {"per_view", nlohmann::ordered_json::array()}};
    for (int k = 0; k < 6; ++k) j["per_view"].push_back(per[k] / n);
    std::printf("%s\n", j.dump().c_str());
    return 0;
}
