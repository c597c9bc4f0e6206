// Micro-benchmark of the spatial indexes (issue 16 item 3), single thread, answers compared:
// - triangles: the trim's query, trim_class, over the points of a part's dense offset cloud,
//   with the uniform grid of cell d that the pipeline used and the bounding-volume hierarchy
//   that replaced it (they must agree on every point);
// - points: ball pivoting's neighbourhood query (all points within 2 rho) over the same cloud,
//   with the unordered_map grid used before, the flat grid that replaced it, and nanoflann's
//   k-d tree (the three must find the same number of neighbours).
//
// Usage: triangle_index MESH DISTANCE_FRACTION [MAX_POINTS]
// Prints one JSON line of per-query microseconds, build milliseconds and disagreements.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <glm/geometric.hpp>

#include <nanoflann.hpp>

#include <nlohmann/json.hpp>

#include "geom/meeting.h"
#include "index/point_grid.h"
#include "point_grid_hashmap.h"
#include "triangle_grid.h"
#include "index/triangle_tree.h"
#include "io/load_mesh.h"
#include "pipeline.h"
#include "cloud/spacing.h"

using namespace meshoffset;

namespace {

struct CloudAdaptor {
    const std::vector<glm::dvec3>& p;
    size_t kdtree_get_point_count() const { return p.size(); }
    double kdtree_get_pt(size_t i, size_t dim) const { return p[i][int(dim)]; }
    template <class B> bool kdtree_get_bbox(B&) const { return false; }
};

} // namespace

int main(int argc, char** argv)
{
    if (argc < 3) {
        std::fprintf(stderr, "usage: triangle_index MESH DISTANCE_FRACTION [MAX_POINTS]\n");
        return 2;
    }
    const LoadResult in = load_mesh(argv[1]);
    const Box box = bounding_box(in.mesh);
    const double diag = glm::length(box.hi - box.lo);
    OffsetOptions o;
    o.distance = std::atof(argv[2]) * diag;
    o.tolerance = 1e-3 * diag;
    const size_t max_points = argc > 3 ? std::strtoul(argv[3], nullptr, 10) : 400000;
    const SheetCloud sheets = make_sheet_cloud(in.mesh, o);
    const size_t stride = std::max<size_t>(1, sheets.cloud.size() / max_points);
    const double limit = o.distance - sheets.trim_slack, deep = std::max(0.0, limit - sheets.spacing);
    const double radius = o.distance + sheets.gather, cos_limit = std::cos(kMinCreaseAngle);
    using clock = std::chrono::steady_clock;
    auto ms = [](clock::time_point a, clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); };

    const auto g0 = clock::now();
    const TriangleGrid grid(in.mesh, o.distance);
    const auto g1 = clock::now();
    const TriangleTree tree(in.mesh);
    const auto g2 = clock::now();
    std::vector<int> by_grid, by_tree;
    const auto q0 = clock::now();
    for (size_t i = 0; i < sheets.cloud.size(); i += stride)
        by_grid.push_back(grid.trim_class(sheets.cloud.position[i], deep, limit, radius, cos_limit));
    const auto q1 = clock::now();
    for (size_t i = 0; i < sheets.cloud.size(); i += stride)
        by_tree.push_back(tree.trim_class(sheets.cloud.position[i], deep, limit, radius, cos_limit));
    const auto q2 = clock::now();
    size_t disagree = 0;
    for (size_t i = 0; i < by_grid.size(); ++i) disagree += by_grid[i] != by_tree[i];
    const double n = double(by_grid.size());

    // Points: the cloud's positions, queries at every stride-th of them, radius 2 rho.
    const std::vector<glm::dvec3>& pts = sheets.cloud.position;
    const double reach = 2 * kBallOfSpacing * sheets.spacing;
    const size_t pstride = std::max<size_t>(1, pts.size() / (max_points / 8));
    const CloudAdaptor adaptor{pts};
    using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, CloudAdaptor>, CloudAdaptor, 3, uint32_t>;
    const auto b0 = clock::now();
    const HashMapPointGrid old_grid(pts, reach);
    const auto b1 = clock::now();
    const PointGrid flat_grid(pts, reach);
    const auto b2 = clock::now();
    KdTree kd(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    kd.buildIndex();
    const auto b3 = clock::now();
    size_t found_old = 0, found_flat = 0, found_kd = 0, queries = 0;
    const auto p0 = clock::now();
    for (size_t i = 0; i < pts.size(); i += pstride) old_grid.within(pts[i], reach, [&](uint32_t) { ++found_old; });
    const auto p1 = clock::now();
    for (size_t i = 0; i < pts.size(); i += pstride) flat_grid.within(pts[i], reach, [&](uint32_t) { ++found_flat; });
    const auto p2 = clock::now();
    std::vector<std::pair<uint32_t, double>> hits;
    for (size_t i = 0; i < pts.size(); i += pstride, ++queries) {
        const double q[3] = {pts[i].x, pts[i].y, pts[i].z};
        found_kd += kd.radiusSearch(q, reach * reach, hits, nanoflann::SearchParams(32, 0, false));
    }
    const auto p3 = clock::now();
    const size_t point_disagree = (found_old != found_flat) + (found_old != found_kd);
    if (point_disagree) std::fprintf(stderr, "neighbours found: hashmap %zu flat %zu kd-tree %zu\n", found_old, found_flat, found_kd);
    const double nq = double(queries);
    const nlohmann::ordered_json j = {
        {"mesh", argv[1]}, {"faces", in.mesh.triangles.size()}, {"d_of_diag", argv[2]}, {"points", by_grid.size()},
        {"grid_us", 1e3 * ms(q0, q1) / n}, {"tree_us", 1e3 * ms(q1, q2) / n}, {"grid_build_ms", ms(g0, g1)},
        {"tree_build_ms", ms(g1, g2)}, {"disagree", disagree}, {"cloud", pts.size()}, {"point_queries", queries},
        {"neighbours", double(found_flat) / nq}, {"hashmap_us", 1e3 * ms(p0, p1) / nq}, {"flat_us", 1e3 * ms(p1, p2) / nq},
        {"kdtree_us", 1e3 * ms(p2, p3) / nq}, {"hashmap_build_ms", ms(b0, b1)}, {"flat_build_ms", ms(b1, b2)},
        {"kdtree_build_ms", ms(b2, b3)}, {"point_disagree", point_disagree}};
    std::printf("%s\n", j.dump().c_str());
    return disagree || point_disagree ? 1 : 0;
}
