#include "check/evaluate.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include <glm/geometric.hpp>


#include <nlohmann/json.hpp>
#include "cloud/assign_normals.h"
#include "geom/intersect.h"
#include "index/point_grid.h"
#include "index/triangle_tree.h"
#include "cloud/offset_sheets.h"
#include "parallel.h"
#include "random.h"
#include "cloud/sample_surface.h"
#include "input/solid.h"
#include "cloud/spacing.h"
#include "cloud/trim_exact.h"
#include "cloud/trim_points.h"
#include "types/topology.h"
#include "input/validate_mesh.h"

namespace meshoffset {
namespace {

// Reference and output samples this far apart (of the diagonal) resolve errors of 1e-4 of it.
constexpr double kDefaultSpacingOfDiagonal = 2.5e-3;
// Reference crease points are bisected to this fraction of the sample spacing.
constexpr double kReferencePrecision = 1e-4;
// Same as the pipeline's gather (4 x its crease precision of 1e-3 t).
constexpr double kGatherOfTolerance = 4e-3;
// A reference point is on the offset when its distance to M is d within this fraction of d.
constexpr double kReferenceSlack = 1e-9;
// Every point of the true offset lies within this many reference spacings of a reference
// sample: measured at most 1.77 (1.25-1.77 over part, rotor, spool, spot, homer, cheburashka,
// double torus: the largest distance from a good output's samples to the reference).
constexpr double kReferenceCover = 2.5;

} // namespace

size_t count_self_intersections(const Mesh& m)
{
    if (m.triangles.empty()) return 0;
    // Candidates: triangles within one box diagonal of a triangle's centroid.
    double max_size = 0;
    std::vector<glm::dvec3> lo(m.triangles.size()), hi(m.triangles.size());
    for (size_t i = 0; i < m.triangles.size(); ++i) {
        const auto& t = m.triangles[i];
        lo[i] = glm::min(m.positions[t[0]], glm::min(m.positions[t[1]], m.positions[t[2]]));
        hi[i] = glm::max(m.positions[t[0]], glm::max(m.positions[t[1]], m.positions[t[2]]));
        max_size = std::max(max_size, glm::length(hi[i] - lo[i]));
    }
    const TriangleTree grid(m);
    std::vector<size_t> hits(m.triangles.size(), 0);
    parallel_for(m.triangles.size(), [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
            const auto& t = m.triangles[i];
            const glm::dvec3 A = m.positions[t[0]], B = m.positions[t[1]], C = m.positions[t[2]];
            const glm::dvec3 centre = (A + B + C) / 3.0;
            const double reach = glm::length(hi[i] - lo[i]);
            grid.for_each_within(centre, reach, [&](uint32_t j, const ClosestPoint&) {
                // Its own candidates (a tree, not the check's cell grid), the same exact rule:
                // a fold at a shared vertex counts too.
                if (j > i && faces_cross(m.positions, t, m.triangles[j])) ++hits[i];
            });
        }
    });
    size_t n = 0;
    for (size_t h : hits) n += h;
    return n;
}

namespace {

EvalResult evaluate_outward(const Mesh& input, const Mesh& offset, const EvalOptions& o, bool complement);

} // namespace

EvalResult evaluate_offset(const Mesh& input, const Mesh& offset, const EvalOptions& o)
{
    if (o.distance < 0) {
        // The reference of an inward offset is the outward one of the complement (pipeline.cpp).
        EvalOptions outward = o;
        outward.distance = -o.distance;
        EvalResult r = evaluate_outward(without_walls_inside(reversed(input)), reversed(offset), outward, true);
        r.volume = -r.volume;
        return r;
    }
    return evaluate_outward(input, offset, o, false);
}

namespace {

EvalResult evaluate_outward(const Mesh& input, const Mesh& offset, const EvalOptions& o, bool complement)
{
    EvalResult r;
    r.diagonal = bounding_box(input).diagonal();
    const double d = o.distance;
    const double s = o.spacing > 0 ? o.spacing : kDefaultSpacingOfDiagonal * r.diagonal;

    const MeshReport rep = validate_mesh(offset);
    r.boundary_edges = rep.boundary_edges, r.nonmanifold_edges = rep.nonmanifold_edges;
    r.nonmanifold_vertices = rep.nonmanifold_vertices, r.inconsistent_edges = rep.inconsistent_edges;
    r.components = rep.components, r.euler = rep.euler, r.genus = rep.genus, r.volume = rep.signed_volume;
    r.self_intersections = count_self_intersections(offset);
    r.min_angle_deg = 180;
    for (const auto& t : offset.triangles) {
        const glm::dvec3 p[3] = {offset.positions[t[0]], offset.positions[t[1]], offset.positions[t[2]]};
        double smallest = 180;
        for (int k = 0; k < 3; ++k) {
            const glm::dvec3 u = p[(k + 1) % 3] - p[k], v = p[(k + 2) % 3] - p[k];
            const double lu = glm::length(u), lv = glm::length(v);
            if (lu == 0 || lv == 0) {
                smallest = 0;
                continue;
            }
            smallest = std::min(smallest, std::acos(std::clamp(glm::dot(u, v) / (lu * lv), -1.0, 1.0)) * 180 / std::numbers::pi);
        }
        r.min_angle_deg = std::min(r.min_angle_deg, smallest);
        r.slivers += smallest < kSliverAngleDeg;
    }

    // Output -> true: |dist(p, M) - d| over the output's own dense samples.
    const TriangleTree in_grid(input);
    const MeshTopology out_topo = build_topology(offset);
    const Samples out_samples = sample_surface(offset, out_topo, {.spacing = s, .seed = o.seed});
    r.output_samples = out_samples.size();
    std::vector<double> err(out_samples.size()), dist_in(out_samples.size()); // dist_in: +inf beyond 2d
    parallel_for(out_samples.size(), [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
            dist_in[i] = std::sqrt(in_grid.distance2_within(out_samples.position[i], 2 * d));
            err[i] = std::isfinite(dist_in[i]) ? std::abs(dist_in[i] - d) : d;
        }
    });
    for (size_t i = 0; i < err.size(); ++i) {
        if (err[i] > r.out_to_true) r.out_to_true = err[i], r.worst_output = out_samples.position[i];
        r.mean_abs_error += err[i];
    }
    if (!err.empty()) r.mean_abs_error /= double(err.size());

    // True -> output: exact samples of the trimmed sheets and of the creases.
    const MeshTopology in_topo = build_topology(input);
    const Samples ref_samples = sample_surface(input, in_topo, {.spacing = s, .seed = o.seed});
    const OffsetCloud sheets = make_offset_sheets(input, in_topo, ref_samples, {.distance = d, .spacing = s}).cloud;
    const double slack = kReferenceSlack * d;
    // The same rule as the pipeline for walls that face each other at distance d (a slit
    // narrower than the gather is closed): a reference with a tighter rule would demand walls
    // of a slit thinner than any tolerance.
    const double t = o.tolerance > 0 ? o.tolerance : 1e-3 * r.diagonal;
    const double gather = kGatherOfTolerance * t;
    TrimResult trim = trim_exact(in_grid, sheets, {}, {.distance = d, .slack = slack, .search = 2 * s, .gather = gather});
    // The same solid as the pipeline's: outside the winding number's, not only far from M.
    const Solid solid(input, in_topo, {.complement = complement});
    keep_outside(solid, sheets.position, sheets.sheet, trim.valid, &trim.closer);
    const TrimPointResult creases = find_trim_points(input, in_topo, in_grid, sheets, trim,
                                                     {.distance = d, .slack = slack, .search = 2 * s,
                                                      .precision = kReferencePrecision * s, .gather = gather});
    // Only real creases count for the crease error: where distinct sheets meet.
    std::vector<glm::dvec3> crease_ref;
    // Crease points next to a wall they are behind ask the winding number, as the sheet points
    // do (a vertex's sphere reaches past its normal cone: at a slot's end its points lie inside
    // the solid, at d from the vertex; cat_01.stl at 1 %: 20 t of reference inside the solid).
    std::vector<uint8_t> crease_outside(creases.points.size(), 1);
    const std::vector<uint8_t> crease_behind = behind_a_closer_wall(in_grid, creases.points.position, d);
    keep_outside(solid, creases.points.position, creases.points.sheet, crease_outside, &crease_behind);
    for (size_t i = 0; i < creases.points.size(); ++i) {
        const glm::dvec3& p = creases.points.position[i];
        if (crease_outside[i] && meeting_normals(in_grid, p, d + 1e-6 * d).size() >= 2) crease_ref.push_back(p);
    }
    r.crease_samples = crease_ref.size();
    std::vector<glm::dvec3> ref;
    for (size_t i = 0; i < sheets.size(); ++i)
        if (trim.valid[i]) ref.push_back(sheets.position[i]);
    r.reference_samples = ref.size();

    // The tree's search shrinks to the nearest triangle found, so one query of radius 2d costs
    // what a near one does where the output is there.
    const TriangleTree out_grid(offset);
    auto dist_to_output = [&](const std::vector<glm::dvec3>& pts, glm::dvec3* where) {
        std::vector<double> dist(pts.size());
        parallel_for(pts.size(), [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                const double d2 = out_grid.distance2_within(pts[i], 2 * d);
                dist[i] = std::isfinite(d2) ? std::sqrt(d2) : 2 * d;
            }
        });
        if (dist.empty()) return 0.0;
        const auto it = std::max_element(dist.begin(), dist.end());
        if (where) *where = pts[size_t(it - dist.begin())];
        return *it;
    };
    //! The shortest step h <= limit (tried doubling from |dist - d|) after which p, moved away from
    //! its nearest point of M, is at least d from M: then the offset passes within h of p.
    //! \p limit when there is none below min(limit, d), or p is inside the solid.
    auto offset_within = [&](const glm::dvec3& p, double dist, double limit) {
        if (!std::isfinite(dist) || dist <= 0 || solid.inside(p)) return limit;
        glm::dvec3 nearest{0};
        double best = 1e300;
        in_grid.for_each_within(p, dist * (1 + 1e-9) + 1e-300, [&](uint32_t, const ClosestPoint& c) {
            if (c.distance2 < best) best = c.distance2, nearest = c.point;
        });
        const glm::dvec3 away = p - nearest;
        if (glm::length(away) <= 0) return limit;
        const glm::dvec3 u = away / glm::length(away);
        // h < d: a step that crossed M (dist 0 there) could not reach dist >= d, so the whole
        // step stays outside the solid, whose boundary lies on M.
        for (double h = std::max(d - dist, 0.0) * (1 + 1e-9) + 1e-12 * d; h < std::min(limit, d); h *= 2) {
            const double q2 = in_grid.distance2_within(p + h * u, 2 * d);
            if (!std::isfinite(q2) || q2 >= d * d) return h;
        }
        return limit;
    };
    // Output -> true, second bound: |dist(p, M) - d| is only a lower bound of p's distance to
    // the offset surface; a triangle bridging through the solid between two sheets (a hole
    // patch across a tunnel of the offset) is far from every reference sample while its
    // |dist - d| stays small. Every point of the true offset lies within kReferenceCover * s of
    // a reference sample, so dist(p, reference) - kReferenceCover * s is a lower bound too.
    // The reference for this bound takes the pipeline's trim slack (t/100): with the strict one,
    // fans of nearly coplanar faces (the double torus's non-planar polygons) leave whole regions
    // without a sample, each point a hair (7e-8) inside a neighbour's sheet.
    {
        TrimResult loose = trim_exact(in_grid, sheets, {}, {.distance = d, .slack = kTrimSlackOfTolerance * t, .search = 2 * s, .gather = gather});
        keep_outside(solid, sheets.position, sheets.sheet, loose.valid, &loose.closer);
        std::vector<glm::dvec3> all = crease_ref;
        for (size_t i = 0; i < sheets.size(); ++i)
            if (loose.valid[i]) all.push_back(sheets.position[i]);
        const PointGrid bins(all, kReferenceCover * s);
        const double reach = std::min(2 * d, 16 * s);
        std::vector<double> far(out_samples.size());
        parallel_for(out_samples.size(), [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                far[i] = bins.nearest_within(out_samples.position[i], reach) - kReferenceCover * s;
                // The bound's premise (a reference sample near every point of the offset) fails
                // where the reference has gaps. An exact certificate overrides it: a point p
                // outside the solid whose step of length h away from its nearest point of M
                // reaches dist >= d has a point of the offset within h (dist is continuous, and
                // a point at distance d > 0 from the solid is on its offset).
                if (far[i] > err[i]) far[i] = std::min(far[i], offset_within(out_samples.position[i], dist_in[i], far[i]));
            }
        });
        for (size_t i = 0; i < far.size(); ++i) {
            if (far[i] > r.out_to_true) r.out_to_true = far[i], r.worst_output = out_samples.position[i];
        }
    }
    r.true_to_out = dist_to_output(ref, &r.worst_reference);
    glm::dvec3 crease_where;
    r.crease_error = dist_to_output(crease_ref, &crease_where);
    if (r.crease_error > r.true_to_out) r.true_to_out = r.crease_error, r.worst_reference = crease_where;
    return r;
}

} // namespace

std::string EvalResult::json() const
{
    auto rel = [&](double x) { return diagonal > 0 ? x / diagonal : 0.0; };
    auto vec = [](const glm::dvec3& p) { return nlohmann::ordered_json{p.x, p.y, p.z}; };
    const nlohmann::ordered_json j = {
        {"hausdorff", hausdorff()}, {"hausdorff_rel", rel(hausdorff())}, {"out_to_true", out_to_true},
        {"true_to_out", true_to_out}, {"crease_error", crease_error}, {"crease_error_rel", rel(crease_error)},
        {"mean_abs_error", mean_abs_error}, {"diagonal", diagonal}, {"worst_output", vec(worst_output)},
        {"worst_reference", vec(worst_reference)}, {"crease_samples", crease_samples},
        {"reference_samples", reference_samples}, {"output_samples", output_samples},
        {"boundary_edges", boundary_edges}, {"nonmanifold_edges", nonmanifold_edges},
        {"nonmanifold_vertices", nonmanifold_vertices}, {"inconsistent_edges", inconsistent_edges},
        {"outward", volume > 0}, {"self_intersections", self_intersections}, {"min_angle_deg", min_angle_deg},
        {"slivers", slivers}, {"components", components}, {"euler", euler}, {"genus", genus}, {"volume", volume}};
    return j.dump();
}

} // namespace meshoffset
