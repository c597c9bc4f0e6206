// The stages in the order of the paper (DESIGN.md pipeline table).

#include <nlohmann/json.hpp>
#include "pipeline.h"

#include <chrono>
#include <cmath>
#include <memory>
#include <fstream>
#include <tuple>
#include <sstream>

#include "cloud/assign_normals.h"
#include "cloud/clear_sheets.h"
#include "check/check_offset.h"
#include "index/point_grid.h"
#include "mesh/ball_pivot_interior.h"
#include "error.h"
#include "index/triangle_tree.h"
#include "cloud/local_spacing.h"
#include "cloud/offset_sheets.h"
#include "mesh/patch_holes.h"
#include "cloud/poisson_decimate.h"
#include "cloud/sample_surface.h"
#include "input/solid.h"
#include "cloud/spacing.h"
#include "cloud/trim_exact.h"
#include "cloud/trim_points.h"
#include "types/topology.h"
#include "parallel.h"

namespace meshoffset {
namespace {

// Bisection to the crease stops at this fraction of the tolerance ("well below t").
constexpr double kCreasePrecisionOfTolerance = 1e-3;
// A crease point lies within the bisection precision of the boundary, so the other sheet is
// within d + precision of it; a little more than that gathers every sheet meeting there.
constexpr double kGatherOfPrecision = 4;
// Crease points found are thinned to this fraction of the spacing before they are followed to
// corners: half the decimation's crease spacing (r / 3), so it still chooses.
constexpr double kCreaseThinOfSpacing = 1.0 / 6;
// Creases that turn by less than this times t / r are meshed straight across, not searched
// for: a triangle spans at most twice the ball radius, 3 r, so a chord across such a crease
// lies within 3 r * angle / 4 <= 0.75 * this * t of it, and a typical one (about r) within a
// third of that.
constexpr double kShallowCreaseOfTolerance = 0.5;
// Points of one edge or vertex sample closer than this fraction of its dense spacing to one it
// emitted before are left out after the prefilter: nearly tangent sheets there (a smooth,
// finely tessellated part), where the decimation keeps one point in many. Their normals differ
// by less than 0.5 dense / d = r / (4 d) = 0.23 t / r (r = 0.68 sqrt(2 d t)), below the turn of
// a shallow crease (kShallowCreaseOfTolerance), which is meshed straight across in any case.
constexpr double kRepeatOfSpacing = 0.5;
// Parts of faces with nothing in front of them within d + kCoarseMarginOfSpacing r are sampled at
// kClearCoarsening times the dense spacing: their sheet is flat and no crease comes nearer than
// about r (with the trim's own certificate instead, d + gather, coarse points came up to creases
// and the crease error of the CAD parts at 2 % grew by 0.02 t on average, part 0.32 -> 0.41 t);
// the decimation still has two points to choose from for each it keeps.
constexpr double kClearCoarsening = 1.41421356237309515;
constexpr double kCoarseMarginOfSpacing = 1;
// Sheet points made and trimmed at a time, where no prefilter needs the whole cloud.
constexpr size_t kSheetBlockPoints = size_t(1) << 19;
// Hole patching closes a long loop when its patch stays within this fraction of t of it.
constexpr double kThinHoleOfTolerance = 0.5;
// The last ball-pivoting pass uses this multiple of the first radius.
constexpr double kLastBallOfFirst = 2;
// In repair rounds the ball shrinks with the spacing, down to this fraction of the first.
constexpr double kSmallestBallOfFirst = 0.25;
// Repair: rounds of refinement after a failed check, each halving the spacing of the input
// faces whose sheets come within d + kRepairReachOfSpacing r of a failure, while the count of
// failing places at least halves, or does not grow while the refinement stays local (the round's
// sheet points at most kLocalRepairGrowth times the first round's).
constexpr size_t kRepairRounds = 3;
constexpr double kLocalRepairGrowth = 1.5;
constexpr double kRepairShrink = 0.5;
constexpr double kRepairReachOfSpacing = 1;
constexpr double kUnlimited = 1e300;
// Times crossing triangles are taken out and their hole patched again (the first with no
// neighbours, then with one ring more each time).
constexpr int kUnfoldTries = 2;
// The mesh's test points off by more than t, moved onto the offset, join the cloud at most one
// to a cell of this fraction of the spacing: a fan around a cone's tip wants several a triangle.
constexpr double kProjectedOfSpacing = 0.25;
constexpr size_t kMoreBalls = 3;

size_t peak_rss_kb()
{
    std::ifstream in("/proc/self/status");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("VmHWM:", 0) == 0) return std::stoul(line.substr(6));
    return 0;
}

class StageTimer {
public:
    StageTimer(OffsetStats& stats, Progress* progress) : stats_(stats), progress_(progress) {}
    void begin(const std::string& name)
    {
        name_ = name;
        if (progress_) progress_->stage(name);
        t0_ = std::chrono::steady_clock::now();
    }
    //! \param elsewhere seconds of this stage's work done outside begin() .. end()
    void end(size_t points, const std::string& summary, double elsewhere = 0)
    {
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count() + elsewhere;
        stats_.stages.push_back({name_, s, points, peak_rss_kb()});
        stats_.seconds += s;
        if (progress_) progress_->done(summary);
    }

private:
    OffsetStats& stats_;
    Progress* progress_;
    std::string name_;
    std::chrono::steady_clock::time_point t0_;
};

} // namespace

std::string OffsetStats::json() const
{
    nlohmann::ordered_json j = {
        {"distance", distance}, {"tolerance", tolerance}, {"spacing", spacing}, {"dense_spacing", dense_spacing},
        {"ball_radius", ball_radius}, {"spacing_capped", spacing_capped}, {"refined_faces", refined_faces},
        {"finest_spacing", finest_spacing}, {"dense_points", dense_points}, {"repeat_points", repeat_points}, {"valid_points", valid_points},
        {"clear_points", clear_points}, {"clear_tests", clear_tests},
        {"near_points", near_points}, {"crease_points", crease_points}, {"crease_seeds", crease_seeds},
        {"crease_bisections", crease_bisections}, {"shallow_seeds", shallow_seeds}, {"dropped_opposed", dropped_opposed},
        {"solid_faces_off", solid_faces_off}, {"solid_faces_crossed", solid_faces_crossed},
        {"closer_points", closer_points}, {"inside_points", inside_points}, {"own_face_points", own_face_points}, {"cloud_points", cloud_points}, {"prefilter", prefilter},
        {"prefilter_valid", prefilter_valid}, {"triangles", triangles}, {"failed_edges", failed_edges},
        {"holes_patched", holes_patched}, {"largest_hole", largest_hole}, {"patch_splits", patch_splits},
        {"vertices_split", vertices_split}, {"boundary_edges", boundary_edges}, {"components", components},
        {"nonmanifold_edges", nonmanifold_edges}, {"nonmanifold_vertices", nonmanifold_vertices},
        {"checked", checked}, {"check_passed", check_passed}, {"check_deviation", check_deviation},
        {"check_deviation_of_tolerance", tolerance > 0 ? check_deviation / tolerance : 0.0},
        {"check_output_deviation", check_output_deviation}, {"check_reference_deviation", check_reference_deviation},
        {"check_where", {check_where[0], check_where[1], check_where[2]}}, {"crossing_pairs", crossing_pairs}, {"interior_points", interior_points},
        {"inside_shells_dropped", inside_shells_dropped}, {"repatched_faces", repatched_faces}, {"points_inserted", points_inserted}, {"repair_rounds", repair_rounds}, {"kept_round", kept_round},
        {"reference_points", reference_points}, {"seconds", seconds}, {"stages", nlohmann::ordered_json::array()}};
    for (const auto& st : stages)
        j["stages"].push_back({{"name", st.name}, {"seconds", st.seconds}, {"points", st.points}, {"peak_rss_kb", st.peak_rss_kb}});
    return j.dump(2) + "\n";
}

SheetCloud make_sheet_cloud(const Mesh& mesh, const OffsetOptions& o)
{
    return make_offset_cloud(mesh, o, {}, true).sheets;
}

namespace {

//! The points, in order, less each one within \p cell of one kept before it.
std::vector<glm::dvec3> one_per_cell(const std::vector<glm::dvec3>& points, double cell)
{
    std::vector<glm::dvec3> kept;
    const PointGrid cells(points, cell);
    std::vector<uint8_t> covered(points.size(), 0);
    for (size_t i = 0; i < points.size(); ++i) {
        if (covered[i]) continue;
        kept.push_back(points[i]);
        cells.within(points[i], cell, [&](uint32_t j) { covered[j] = 1; });
    }
    return kept;
}

//! Plane points on parts of their face certified clear skip the trim: it would find each valid,
//! with nothing behind it (clear_sheets.h). A mask over all of \p c, set in b .. e - 1.
ValidMask clear_mask(const Mesh& mesh, const ClearSheets& clear, const OffsetCloud& c, size_t b, size_t e)
{
    ValidMask mask(c.size(), 0);
    parallel_for(e - b, [&](size_t i0, size_t i1) {
        for (size_t i = b + i0; i < b + i1; ++i)
            mask[i] = c.sheet[i].kind == SheetKind::plane && clear.contains(mesh, c.sheet[i].entity, c.base[i]);
    });
    return mask;
}

//! The sheet points left out before the trim: the repeats, and the points of full spheres and
//! cylinders that a face at their own vertex or edge makes invalid (the trim would say so, and
//! no crease is found from there), these counted into \p own.
std::vector<uint8_t> left_out(const Mesh& mesh, const MeshTopology& topo, const std::vector<uint8_t>& full_vertex,
                              const OffsetCloud& cloud, const std::vector<uint8_t>& repeat, const TrimOptions& trim_options,
                              size_t& own)
{
    std::vector<uint8_t> drop = invalid_by_own_faces(mesh, topo, full_vertex, cloud, trim_options);
    for (size_t i = 0; i < drop.size(); ++i) {
        own += drop[i] && !repeat[i];
        drop[i] |= repeat[i];
    }
    return drop;
}

//! What sheets_trimmed_in_blocks() kept.
struct TrimmedSheets {
    OffsetCloud cloud; // the sheet points the trim did not find deep, in sample order
    TrimResult trim;   // of those points
    size_t made = 0, repeats = 0, clear = 0, own_faces = 0;
    double trim_seconds = 0; // of the work, the trim's share
};

//! Appends points b .. e - 1 of \p from to \p to.
void append_points(OffsetCloud& to, const OffsetCloud& from, size_t b, size_t e)
{
    to.position.insert(to.position.end(), from.position.begin() + b, from.position.begin() + e);
    to.base.insert(to.base.end(), from.base.begin() + b, from.base.begin() + e);
    to.normal.insert(to.normal.end(), from.normal.begin() + b, from.normal.begin() + e);
    to.sheet.insert(to.sheet.end(), from.sheet.begin() + b, from.sheet.begin() + e);
}

//! The offset sheets of every sample, made and trimmed in blocks of about kSheetBlockPoints
//! points, keeping only the points the trim does not find deep (cat_01.stl at 2 %: 6.4 M of its
//! 10.6 M sheet points, 80 bytes each). The trim's groups of 16 run across the blocks' ends (a
//! block's last few wait for the next), so every answer is what the whole cloud gets.
TrimmedSheets sheets_trimmed_in_blocks(const Mesh& mesh, const MeshTopology& topo, const Samples& samples,
                                       const SheetOptions& sheet_options, const TriangleTree& tree,
                                       const TrimOptions& trim_options, const ClearSheets& clear)
{
    TrimmedSheets out;
    OffsetCloud& cloud = out.cloud;
    TrimResult& trim = out.trim;
    const SheetGeometry geometry = sheet_geometry(mesh, topo);
    std::vector<uint8_t> full_vertex(geometry.caps.size());
    for (size_t v = 0; v < full_vertex.size(); ++v) full_vertex[v] = geometry.caps[v].full;
    const std::vector<uint32_t> counts = sheet_counts(mesh, topo, samples, sheet_options, geometry);
    size_t total = 0;
    for (const uint32_t c : counts) total += c;
    OffsetCloud carry; // the last few of a block, whose group of 16 the next block completes
    auto clear_points = [&](const OffsetCloud& c, size_t b, size_t e) {
        ValidMask mask = clear_mask(mesh, clear, c, b, e);
        for (size_t i = b; i < e; ++i) out.clear += mask[i];
        return mask;
    };
    // Keeps the points of \p from that \p part (its trim from point \p at on) did not find deep.
    // The arrays grow side by side and are filled chunk by chunk in parallel: touching their
    // fresh pages is most of the work (0.15 s, one thread, on the golf stand-in at 2 %).
    auto keep_trimmed = [&](const OffsetCloud& from, const TrimResult& part, size_t at) {
        const size_t base = cloud.size();
        auto grow = [&](size_t kept) {
            if (cloud.position.capacity() < base + kept) {
                // Room for what the rest will likely keep, at the rate so far: one move of the
                // arrays instead of one at every doubling.
                const double rate = double(base + kept) / double(std::max<size_t>(out.made, 1));
                const size_t want = std::max(base + kept, size_t(1.1 * rate * double(total)));
                cloud.position.reserve(want), cloud.base.reserve(want), cloud.normal.reserve(want), cloud.sheet.reserve(want);
                trim.valid.reserve(want), trim.state.reserve(want), trim.closer.reserve(want), trim.by.reserve(want);
            }
            const size_t n = base + kept;
            parallel_jobs({[&] { cloud.position.resize(n); }, [&] { cloud.base.resize(n); }, [&] { cloud.normal.resize(n); },
                           [&] { cloud.sheet.resize(n); }, [&] { trim.valid.resize(n); }, [&] { trim.state.resize(n); },
                           [&] { trim.closer.resize(n); }, [&] { trim.by.resize(n); }});
        };
        parallel_compact(
            part.state.size(), [&](size_t i) { return part.state[i] != TrimState::deep; }, grow,
            [&](size_t i, size_t kept) {
                const size_t k = at + i, to = base + kept;
                cloud.position[to] = from.position[k], cloud.base[to] = from.base[k];
                cloud.normal[to] = from.normal[k], cloud.sheet[to] = from.sheet[k];
                trim.valid[to] = part.valid[i], trim.state[to] = part.state[i];
                trim.closer[to] = part.closer[i], trim.by[to] = part.by[i];
            });
        trim.valid_count += part.valid_count, trim.near_count += part.near_count;
    };
    for (size_t first = 0; first < samples.size();) {
        // Blocks by count: a vertex's cap makes hundreds of points, a face sample one.
        size_t last = first, points = 0;
        while (last < samples.size() && (points == 0 || points + counts[last] <= kSheetBlockPoints)) points += counts[last++];
        SheetOptions block = sheet_options;
        block.first = first, block.last = last, block.counts = &counts;
        SheetResult sheets = make_offset_sheets(mesh, topo, samples, block, &geometry);
        first = last, out.made += points, out.repeats += sheets.repeats;
        ValidMask no_mask;
        drop_points(sheets.cloud, left_out(mesh, topo, full_vertex, sheets.cloud, sheets.repeat, trim_options, out.own_faces), no_mask);
        const auto t0 = std::chrono::steady_clock::now();
        const OffsetCloud& block_cloud = sheets.cloud;
        const bool last_block = first >= samples.size();
        // The group the last block left open, completed from this one's first points.
        const size_t lead = carry.size() == 0 ? 0 : std::min(block_cloud.size(), TriangleTree::kGroup - carry.size());
        append_points(carry, block_cloud, 0, lead);
        if (carry.size() == size_t(TriangleTree::kGroup) || (last_block && carry.size() > 0)) {
            keep_trimmed(carry, trim_exact(tree, carry, clear_points(carry, 0, carry.size()), trim_options), 0);
            carry = {};
        }
        // Whole groups from there; the rest waits for the next block.
        const size_t body = last_block ? block_cloud.size() - lead
                                       : (block_cloud.size() - lead) / TriangleTree::kGroup * TriangleTree::kGroup;
        keep_trimmed(block_cloud, trim_exact(tree, block_cloud, clear_points(block_cloud, lead, lead + body), trim_options, lead, lead + body), lead);
        append_points(carry, block_cloud, lead + body, block_cloud.size());
        out.trim_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    return out;
}

} // namespace

CloudResult make_offset_cloud(const Mesh& mesh, const OffsetOptions& o, const Hooks& hooks)
{
    if (o.distance < 0) {
        // As in offset_mesh(): the complement's outward cloud, its normals turned to face out of
        // the inward offset solid.
        OffsetOptions outward = o;
        outward.distance = -o.distance;
        CloudResult r = make_offset_cloud(without_walls_inside(reversed(mesh)), outward, hooks, false, {}, true);
        for (auto& n : r.cloud.normal) n = -n;
        r.stats.distance = o.distance;
        return r;
    }
    return make_offset_cloud(mesh, o, hooks, false);
}

CloudResult make_offset_cloud(const Mesh& mesh, const OffsetOptions& o, const Hooks& hooks, bool sheets_only,
                              const Refinement& refine, bool complement, const TriangleTree* tree)
{
    CloudResult res;
    OffsetStats& st = res.stats;
    StageTimer timer(st, hooks.progress);
    const Spacing s = choose_spacing({.distance = o.distance, .tolerance = o.tolerance, .resolution = o.resolution});
    st.distance = s.distance, st.tolerance = s.tolerance, st.spacing = s.final, st.dense_spacing = s.dense;
    st.ball_radius = s.ball, st.spacing_capped = s.capped;
    const double gather = kGatherOfPrecision * kCreasePrecisionOfTolerance * s.tolerance;
    res.sheets = {{}, s.distance, s.dense, s.trim_slack, s.final, gather};

    // The caller's tree of the mesh where it has one (offset_mesh() keeps one for the check and
    // the repair rounds: built a second time here, it was 25 ms of the golf stand-in's wall).
    std::unique_ptr<TriangleTree> own_tree;
    auto tree_of_mesh = [&]() -> const TriangleTree& {
        if (!tree) own_tree = std::make_unique<TriangleTree>(mesh), tree = own_tree.get();
        return *tree;
    };
    timer.begin("local spacing");
    const MeshTopology topo = build_topology(mesh);
    LocalSpacingResult local =
        local_spacing(mesh, topo, {.distance = s.distance, .tolerance = s.tolerance, .spacing = s.final});
    auto cap = [&](std::vector<double>& v, const std::vector<double>& by) {
        for (size_t i = 0; i < by.size() && i < v.size(); ++i) v[i] = std::min(v[i], by[i]);
        for (double x : v) local.finest = std::min(local.finest, x);
    };
    cap(local.face, refine.face), cap(local.edge, refine.edge), cap(local.vertex, refine.vertex);
    local.refined_faces = 0;
    for (double x : local.face) local.refined_faces += x < s.final;
    st.refined_faces = local.refined_faces, st.finest_spacing = local.finest;
    auto dense_of = [](std::vector<double> v) {
        for (double& x : v) x /= kDenseFactor;
        return v;
    };
    const std::vector<double> dense_face = dense_of(local.face), dense_edge = dense_of(local.edge),
                              dense_vertex = dense_of(local.vertex);
    timer.end(local.refined_faces, std::to_string(local.refined_faces) + " faces refined");

    // Parts of faces whose sheets no other triangle comes near (clear_sheets.h): clear of
    // everything within d + gather, their points skip the trim; clear of everything in front of
    // the face within d + r (tried only on faces with a clear part), they are sampled at the
    // coarser spacing. Not for the sheets alone, which the evaluation and the prefilter profile
    // take as the dense cloud.
    ClearSheets clear, coarse;
    if (!sheets_only) {
        timer.begin("clear face sheets");
        const std::vector<glm::dvec3> normals = face_normals(mesh);
        clear = clear_sheets(mesh, tree_of_mesh(), {.distance = s.distance, .gather = gather, .spacing = s.dense,
                                                    .face_spacing = &dense_face, .normals = &normals});
        coarse = clear_sheets(mesh, tree_of_mesh(), {.distance = s.distance, .gather = kCoarseMarginOfSpacing * s.final,
                                                     .spacing = s.dense, .face_spacing = &dense_face, .normals = &normals,
                                                     .ignore_behind = true, .within = &clear});
        st.clear_tests = clear.tests + coarse.tests;
        timer.end(st.clear_tests, std::to_string(clear.tried_faces) + " faces tried, " + std::to_string(st.clear_tests) + " tests");
    }
    timer.begin("dense sampling");
    Samples samples = sample_surface(mesh, topo,
                                     {.spacing = s.dense, .face_spacing = &dense_face, .edge_spacing = &dense_edge,
                                      .clear = sheets_only ? nullptr : &coarse, .clear_coarsening = kClearCoarsening,
                                      .seed = o.seed});
    timer.end(samples.size(), std::to_string(samples.size()) + " surface samples");

    const Prefilter prefilter = hooks.prefilter         ? hooks.prefilter
                                : hooks.prefilter_later ? hooks.prefilter_later()
                                                        : Prefilter{};
    timer.begin("offset sheets");
    const SheetOptions sheet_options{.distance = s.distance, .spacing = s.dense, .edge_spacing = &dense_edge,
                                     .vertex_spacing = &dense_vertex, .repeat = kRepeatOfSpacing};
    const TrimOptions trim_options{.distance = s.distance, .slack = s.trim_slack, .search = s.final, .gather = gather};
    OffsetCloud cloud;
    TrimResult trim;
    double trim_seconds = 0;
    if (sheets_only || prefilter) {
        SheetResult sheets = make_offset_sheets(mesh, topo, samples, sheet_options);
        st.dense_points = sheets.cloud.size(), st.repeat_points = sheets.repeats;
        timer.end(st.dense_points, std::to_string(st.dense_points) + " sheet points, " + std::to_string(st.repeat_points) + " repeats");
        if (sheets_only) {
            res.sheets.cloud = std::move(sheets.cloud);
            return res;
        }
        cloud = std::move(sheets.cloud);
        ValidMask surely;
        timer.begin("surfel prefilter");
        PrefilterOutcome pf = prefilter(
            cloud, {.distance = s.distance, .spacing = s.dense, .slack = s.trim_slack, .mesh = &mesh, .topology = &topo});
        if (pf.error.empty() && pf.surely_valid.size() == cloud.size()) {
            surely = std::move(pf.surely_valid);
            st.prefilter = pf.backend;
        } else {
            st.prefilter = "none (" + (pf.error.empty() ? std::string("wrong mask size") : pf.error) + ")";
        }
        for (uint8_t b : surely) st.prefilter_valid += b;
        if (surely.empty()) surely.assign(cloud.size(), 0);
        const ValidMask is_clear = clear_mask(mesh, clear, cloud, 0, cloud.size());
        for (size_t i = 0; i < cloud.size(); ++i) {
            st.clear_points += is_clear[i] && !surely[i];
            surely[i] |= is_clear[i];
        }
        timer.end(st.prefilter_valid, std::to_string(st.prefilter_valid) + " points surely valid");
        drop_points(cloud, left_out(mesh, topo, generous_vertices(mesh, topo), cloud, sheets.repeat, trim_options, st.own_face_points), surely);
        timer.begin("exact trim");
        trim = trim_exact(tree_of_mesh(), cloud, surely, trim_options);
    } else {
        st.prefilter = "none";
        const auto t0 = std::chrono::steady_clock::now();
        tree_of_mesh();
        trim_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        TrimmedSheets sheets = sheets_trimmed_in_blocks(mesh, topo, samples, sheet_options, *tree, trim_options, clear);
        st.clear_points = sheets.clear;
        cloud = std::move(sheets.cloud), trim = std::move(sheets.trim);
        st.dense_points = sheets.made, st.repeat_points = sheets.repeats, trim_seconds += sheets.trim_seconds;
        st.own_face_points = sheets.own_faces;
        timer.end(st.dense_points, std::to_string(st.dense_points) + " sheet points, " + std::to_string(st.repeat_points) +
                                       " repeats", -trim_seconds);
        timer.begin("exact trim");
    }
    // What a stage no longer needs is freed before the next allocates: with glibc keeping freed
    // memory for reuse, a block freed early is a block not touched afresh (first touches cost
    // most of a run's page faults; docs/design-notes.md, "Memory").
    samples = Samples{};
    const TriangleTree& grid = *tree;
    // Valid by distance is not enough where shells overlap or nest: outside the solid too.
    const Solid solid(mesh, topo, {.complement = complement});
    st.solid_faces_off = solid.faces_off, st.solid_faces_crossed = solid.faces_crossed;
    // Valid points and crease points keep at least this distance to M.
    const double clearance = s.distance - s.trim_slack - kCreasePrecisionOfTolerance * s.tolerance;
    st.inside_points = keep_outside(solid, cloud.position, cloud.sheet, trim.valid, &trim.closer, clearance);
    if (st.inside_points) {
        for (size_t i = 0; i < trim.valid.size(); ++i)
            if (!trim.valid[i] && trim.state[i] == TrimState::valid) trim.state[i] = TrimState::deep;
        trim.valid_count -= st.inside_points;
    }
    st.valid_points = trim.valid_count, st.near_points = trim.near_count;
    for (uint8_t c : trim.closer) st.closer_points += c;
    timer.end(trim.valid_count,
              std::to_string(trim.valid_count) + " valid points" +
                  (st.inside_points ? ", " + std::to_string(st.inside_points) + " inside the solid" : ""),
              trim_seconds);

    timer.begin("trim-boundary points");
    TrimPointResult creases =
        find_trim_points(mesh, topo, grid, cloud, trim,
                         {.distance = s.distance, .slack = s.trim_slack, .search = s.final,
                          .precision = kCreasePrecisionOfTolerance * s.tolerance, .gather = gather,
                          .thin = kCreaseThinOfSpacing, .shallow = kShallowCreaseOfTolerance * s.tolerance / s.final,
                          .face_spacing = &local.face, .edge_spacing = &local.edge,
                          .vertex_spacing = &local.vertex, .seed = o.seed});
    TrimPoints crease_points = std::move(creases.points);
    st.crease_seeds = creases.searched, st.crease_bisections = creases.bisections, st.shallow_seeds = creases.shallow.size();
    timer.end(crease_points.size(), std::to_string(crease_points.size()) + " crease points");
    // The crease search was the last to need the sheet points' bases and the trim's details.
    std::vector<glm::dvec3>().swap(cloud.base);
    std::vector<uint32_t>().swap(trim.by);
    std::vector<TrimState>().swap(trim.state);
    std::vector<uint8_t>().swap(trim.closer);

    timer.begin("crease corners");
    TrimPoints corners = find_corner_points(grid, crease_points,
                                                  {.distance = s.distance, .slack = s.trim_slack, .search = s.final,
                                                   .precision = kCreasePrecisionOfTolerance * s.tolerance, .gather = gather});
    crease_points.position.insert(crease_points.position.end(), corners.position.begin(), corners.position.end());
    crease_points.sheet.insert(crease_points.sheet.end(), corners.sheet.begin(), corners.sheet.end());
    crease_points.meet_sum.insert(crease_points.meet_sum.end(), corners.meet_sum.begin(), corners.meet_sum.end());
    crease_points.meet_count.insert(crease_points.meet_count.end(), corners.meet_count.begin(), corners.meet_count.end());
    crease_points.behind.insert(crease_points.behind.end(), corners.behind.begin(), corners.behind.end());
    {
        std::vector<uint8_t> keep(crease_points.size(), 1);
        // Within the gather distance: a corner is solved to d from its three sheets, and those
        // may be the ones it is in front of, while the wall it is behind is a hair farther. The
        // corner search found which lie behind a wall that near in the same walk as their
        // meeting sheets (a walk of its own had been a fifth of the stage).
        MO_ASSERT(crease_points.behind.size() == crease_points.size());
        keep_outside(solid, crease_points.position, crease_points.sheet, keep, &crease_points.behind, clearance);
        std::vector<uint8_t>().swap(crease_points.behind);
        size_t at = 0;
        for (size_t i = 0; i < keep.size(); ++i)
            if (keep[i]) {
                crease_points.position[at] = crease_points.position[i], crease_points.sheet[at] = crease_points.sheet[i];
                if (crease_points.meet_sum.size() == keep.size())
                    crease_points.meet_sum[at] = crease_points.meet_sum[i], crease_points.meet_count[at] = crease_points.meet_count[i];
                ++at;
            }
        crease_points.position.resize(at), crease_points.sheet.resize(at);
        if (crease_points.meet_sum.size() == keep.size()) crease_points.meet_sum.resize(at), crease_points.meet_count.resize(at);
    }
    timer.end(crease_points.size(), std::to_string(corners.size()) + " corner and fill points, " +
                                        std::to_string(crease_points.size()) + " kept in all");

    timer.begin("normals");
    NormalResult oriented = assign_normals(grid, cloud, trim.valid, crease_points,
                                           {.distance = s.distance, .gather = gather, .spacing = s.final, .face_spacing = &local.face,
                                            .edge_spacing = &local.edge, .vertex_spacing = &local.vertex});
    st.crease_points = oriented.crease_points, st.dropped_opposed = oriented.dropped_opposed;
    timer.end(oriented.cloud.size(), std::to_string(oriented.crease_points) + " crease normals");
    // What the check holds the mesh to: every point known to lie on the offset (the oriented
    // cloud, taken over once the decimation is done with it: a copy of its arrays cost the
    // golf stand-in 0.27 s in page faults), which way it faces, and these.
    OffsetPoints held;
    if (o.check) {
        timer.begin("points for the check");
        // The creases not searched for are held to t all the same: the points of the offset
        // nearest to their seeds, one to a cell of r, lie next to them.
        std::vector<glm::dvec3> shallow;
        for (const uint32_t i : creases.shallow) shallow.push_back(cloud.position[i]);
        const OffsetPoints near_shallow = onto_offset(grid, one_per_cell(shallow, s.final),
                                                      {.distance = s.distance, .slack = s.trim_slack, .search = s.final, .gather = gather});
        // Valid by distance, and outside the solid: asked where a wall of M is behind the point
        // (a slit cut into the solid) or where shells overlap or faces are off the solid.
        // (Which lie behind such a wall, onto_offset's walk found.)
        const std::vector<uint8_t>& behind = near_shallow.behind;
        std::vector<uint8_t> outside(near_shallow.position.size(), 1);
        parallel_for(outside.size(), [&](size_t b, size_t e) {
            for (size_t k = b; k < e; ++k)
                if (!solid.trivial() || behind[k]) outside[k] = !solid.inside(near_shallow.position[k]);
        });
        for (size_t k = 0; k < outside.size(); ++k)
            if (outside[k]) held.position.push_back(near_shallow.position[k]), held.normal.push_back(near_shallow.normal[k]);
        timer.end(held.position.size(), std::to_string(held.position.size()) + " points next to shallow creases");
    }
    cloud = OffsetCloud{}, trim = TrimResult{}, creases = TrimPointResult{}, crease_points = TrimPoints{}, corners = TrimPoints{};
    res.face_spacing = std::move(local.face), res.edge_spacing = std::move(local.edge);
    res.vertex_spacing = std::move(local.vertex);

    timer.begin("poisson-disk decimation");
    PoissonResult even = poisson_decimate(oriented.cloud, {.spacing = s.final, .seed = o.seed});
    res.cloud = std::move(even.cloud);
    st.cloud_points = res.cloud.size();
    timer.end(res.cloud.size(), std::to_string(res.cloud.size()) + " points at spacing r");
    if (o.check) {
        res.reference_corner.reserve(oriented.cloud.size() + held.position.size());
        for (const uint8_t c : oriented.cloud.is_crease) res.reference_corner.push_back(c == 2);
        res.reference_corner.resize(oriented.cloud.size() + held.position.size(), 0);
        res.reference = std::move(oriented.cloud.position);
        res.reference_normal = std::move(oriented.cloud.normal);
        res.reference.insert(res.reference.end(), held.position.begin(), held.position.end());
        res.reference_normal.insert(res.reference_normal.end(), held.normal.begin(), held.normal.end());
    }
    return res;
}

namespace {

//! How far a point is off the offset, |dist(p, M) - d|: ball pivoting's larger balls and hole
//! patching's choice of fill are checked against it.
std::function<double(const glm::dvec3&)> off_offset_of(const TriangleTree& grid, double d)
{
    return [&grid, d](const glm::dvec3& p) {
        const double d2 = grid.distance2_within(p, 2 * d);
        return std::isfinite(d2) ? std::abs(std::sqrt(d2) - d) : d;
    };
}

//! Hole patching of a mesh of the offset, and what it leaves into the stats.
PatchResult close_holes(const Mesh& mesh, const TriangleTree& grid, OffsetStats& st)
{
    const auto off_offset = off_offset_of(grid, st.distance);
    // A loop longer than the limit is still closed where its patch stays within t/2 of it: a
    // strip of the offset narrower than that between two crease lines (a slot a hair wider
    // than 2d), which no ball of radius rho can span with its slivers.
    // A fill that still strays more than t (a loop with long edges over a curved part of the
    // offset) is refined onto it: a point moved along its closest-point direction to distance
    // d from M lies on the offset.
    auto onto_offset = [&](const glm::dvec3& p) {
        const ClosestPoint c = grid.closest_within(p, 2 * st.distance);
        return c.distance2 > 0 && std::isfinite(c.distance2) ? c.point + st.distance * (p - c.point) / std::sqrt(c.distance2) : p;
    };
    PatchResult closed = patch_holes(mesh, {.thin = kThinHoleOfTolerance * st.tolerance, .deviation = off_offset,
                                                .project = onto_offset, .max_deviation = st.tolerance});
    st.holes_patched = closed.holes_patched, st.largest_hole = closed.largest_patched;
    st.vertices_split = closed.vertices_split, st.patch_splits = closed.refined;
    weld_unreferenced(closed.mesh);
    const SurfaceCounts rep = surface_counts(closed.mesh);
    st.triangles = closed.mesh.num_triangles();
    st.boundary_edges = rep.boundary_edges, st.nonmanifold_edges = rep.nonmanifold_edges;
    st.nonmanifold_vertices = rep.nonmanifold_vertices, st.components = rep.components;
    // Binary STL and PLY store floats: every mesh that goes to the check is rounded to them
    // here (a re-patched one too), so that the check judges the coordinates that are written.
    // Far below any tolerance: 6e-8 of them.
    for (auto& p : closed.mesh.positions) p = glm::dvec3(glm::vec3(p));
    return closed;
}

//! Interior ball pivoting and hole patching of one cloud (the cloud's stats carried on).
//! With \p small_balls (a repair round) the ball is smaller where the cloud was sampled finer:
//! a window between two walls a little less than 2d apart, narrower than the ball, is spanned
//! by it (a membrane inside the solid) however fine the points there.
OffsetResult triangulate(OrientedCloud cloud, OffsetStats stats, const TriangleTree& grid, const Hooks& hooks,
                         bool small_balls = false)
{
    OffsetResult res;
    res.stats = std::move(stats);
    OffsetStats& st = res.stats;
    StageTimer timer(st, hooks.progress);

    timer.begin("interior ball pivoting");
    const auto off_offset = off_offset_of(grid, st.distance);
    std::vector<double> scale;
    if (small_balls)
        for (double r : cloud.spacing) scale.push_back(std::clamp(r / st.spacing, kSmallestBallOfFirst, 1.0));
    // Later passes grow the ball to twice its radius, not to 0.75 d: the large balls made big,
    // badly placed triangles and left twisted holes (double torus: 1 crossing pair and a 20-edge
    // hole before, none and 8 edges after); what they miss, hole patching closes better.
    const BallPivotResult bpa = ball_pivot_interior(
        cloud, {.radius = st.ball_radius, .max_radius = std::min(kMaxBallOfDistance * st.distance, kLastBallOfFirst * st.ball_radius), .passes = 3,
                      .deviation = off_offset, .max_deviation = st.tolerance, .scale = small_balls ? &scale : nullptr});
    st.failed_edges = bpa.failed_edges;
    timer.end(bpa.mesh.num_triangles(), std::to_string(bpa.mesh.num_triangles()) + " triangles, " +
                                            std::to_string(bpa.failed_edges) + " failed edges");

    timer.begin("hole patching");
    PatchResult closed = close_holes(bpa.mesh, grid, st);
    timer.end(st.triangles, std::to_string(closed.holes_patched) + " holes patched, " +
                                std::to_string(st.boundary_edges) + " boundary edges left");
    res.mesh = std::move(closed.mesh);
    res.cloud = std::move(cloud);
    return res;
}

//! Records the check in the stats.
void record_check(const CheckResult& c, double tolerance, OffsetStats& st)
{
    st.checked = true;
    st.check_passed = c.passed(tolerance);
    st.check_deviation = c.deviation();
    st.check_output_deviation = c.output_deviation, st.check_reference_deviation = c.reference_deviation;
    const glm::dvec3 w = c.where();
    st.check_where[0] = w.x, st.check_where[1] = w.y, st.check_where[2] = w.z;
    st.crossing_pairs = c.crossing_pairs, st.interior_points = c.interior_points;
}

//! Spacing caps for the next round: the input faces whose sheets can reach a failure (within
//! d plus kRepairReachOfSpacing r of it), with their edges and vertices, get kRepairShrink of the
//! spacing they had. The deviation of a chord goes with the square of its length, and a
//! narrow feature needs points across it; the global cost bound does not apply here.
Refinement refine_at(const Mesh& mesh, const TriangleTree& grid, const CloudResult& cloud, const std::vector<glm::dvec3>& failures,
                     const OffsetStats& st, Refinement refine)
{
    const MeshTopology topo = build_topology(mesh);
    refine.face.resize(mesh.triangles.size(), kUnlimited);
    refine.edge.resize(topo.edges.size(), kUnlimited);
    refine.vertex.resize(mesh.positions.size(), kUnlimited);
    std::vector<uint8_t> hit(mesh.triangles.size(), 0);
    // One failure per cell of the spacing is enough to find the faces around it.
    for (const auto& p : one_per_cell(failures, st.spacing))
        grid.for_each_within(p, st.distance + kRepairReachOfSpacing * st.spacing, [&](uint32_t f, const ClosestPoint&) { hit[f] = 1; });
    for (uint32_t f = 0; f < mesh.triangles.size(); ++f) {
        if (!hit[f]) continue;
        refine.face[f] = std::min(refine.face[f], kRepairShrink * cloud.face_spacing[f]);
        for (uint32_t e : topo.face_edges[f]) refine.edge[e] = std::min(refine.edge[e], kRepairShrink * cloud.edge_spacing[e]);
        for (uint32_t v : mesh.triangles[f]) refine.vertex[v] = std::min(refine.vertex[v], kRepairShrink * cloud.vertex_spacing[v]);
    }
    return refine;
}

//! Pushes onto \p into the points of the offset nearest to \p points (onto_offset), from at
//! most one of them per \p cell.
void push_onto_offset(const TriangleTree& grid, const std::vector<glm::dvec3>& points, const SheetCloud& s,
                      double cell, OrientedCloud& into)
{
    const OffsetPoints on = onto_offset(grid, one_per_cell(points, cell), {.distance = s.distance, .slack = s.trim_slack, .search = s.spacing, .gather = s.gather});
    for (size_t k = 0; k < on.position.size(); ++k) into.push(on.position[k], on.normal[k], 0, s.spacing);
}

//! The mesh without the given triangles and, \p rings times over, those sharing a vertex
//! with what is taken out (vertices kept, so that a patch can reuse them).
Mesh without_faces_around(const Mesh& m, const std::vector<uint32_t>& faces, int rings)
{
    std::vector<uint8_t> out(m.triangles.size(), 0), at(m.positions.size(), 0);
    for (uint32_t f : faces) out[f] = 1;
    for (int ring = 0; ring < rings; ++ring) {
        for (size_t f = 0; f < m.triangles.size(); ++f)
            if (out[f])
                for (uint32_t v : m.triangles[f]) at[v] = 1;
        for (size_t f = 0; f < m.triangles.size(); ++f)
            for (uint32_t v : m.triangles[f]) out[f] |= at[v];
    }
    Mesh cut;
    cut.positions = m.positions;
    for (size_t f = 0; f < m.triangles.size(); ++f)
        if (!out[f]) cut.triangles.push_back(m.triangles[f]);
    return cut;
}

//! The outward offset of the solid bounded by \p mesh (with \p complement: of the complement
//! of the part that the reversed \p mesh bounds), checked and repaired.
OffsetResult offset_outward(const Mesh& mesh, const OffsetOptions& o, const Hooks& hooks, bool complement)
{
    // Better is: passes, then watertight, then fewer crossing pairs, then a smaller deviation.
    auto rank = [](const OffsetResult& r) {
        return std::make_tuple(!r.ok(), !r.watertight(), r.stats.crossing_pairs, r.stats.check_deviation);
    };
    Refinement refine;
    std::vector<StageStats> stages;
    double seconds = 0;
    size_t last_failures = SIZE_MAX, first_points = 0;
    double last_deviation = kUnlimited;
    OffsetResult best;
    // The input's index, for the trim, the crease searches, the check and every repair round:
    // its own line, so that the stages' seconds add up to the run (60 ms of the golf-ball
    // stand-in's were counted nowhere).
    const auto t0 = std::chrono::steady_clock::now();
    const TriangleTree grid(mesh);
    const double tree_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    stages.push_back({"triangle tree", tree_seconds, mesh.num_triangles(), peak_rss_kb()});
    seconds += tree_seconds;
    for (size_t round = 0;; ++round) {
        CloudResult cloud = make_offset_cloud(mesh, o, hooks, false, refine, complement, &grid);
        OffsetResult res = triangulate(std::move(cloud.cloud), std::move(cloud.stats), grid, hooks, round > 0);
        OffsetStats& st = res.stats;
        size_t failures = 0;
        std::vector<glm::dvec3> last_check_failures;
        if (o.check) {
            StageTimer timer(st, hooks.progress);
            timer.begin("check");
            const CheckOptions co{.distance = st.distance, .tolerance = st.tolerance, .complement = complement,
                                  .reference = &cloud.reference, .reference_normal = &cloud.reference_normal,
                                  .reference_corner = &cloud.reference_corner,
                                  .gather = cloud.sheets.gather, .reference_gap = cloud.sheets.dense_spacing};
            st.reference_points = cloud.reference.size();
            CheckResult c = check_offset(mesh, grid, res.mesh, co);
            if (!c.inside_components.empty()) {
                // A closed shell inside the solid is no part of its offset's boundary.
                st.inside_shells_dropped = c.inside_components.size();
                res.mesh = without_components(res.mesh, c.component_of, c.inside_components);
                c = check_offset(mesh, grid, res.mesh, co);
                st.triangles = res.mesh.num_triangles(), st.components = surface_counts(res.mesh).components;
            }
            auto summary = [&](const CheckResult& r) {
                std::ostringstream msg;
                msg.precision(3);
                msg << "deviation " << r.deviation() / st.tolerance << " t, " << r.crossing_pairs << " crossing pairs";
                if (!r.passed(st.tolerance)) msg << ", " << r.failures.size() << " failing places";
                return msg.str();
            };
            timer.end(c.failures.size(), summary(c));
            // What follows repairs at the check's failures (each try checked again): its own line,
            // so that the check's seconds are the check's.
            const bool repair = c.crossing_pairs > 0 ||
                                (!c.passed(st.tolerance) && (!c.missed_reference.empty() || !c.off_output.empty()));
            if (repair) timer.begin("local repair");
            // Crossing triangles are mostly slivers folded over one another among the crease
            // points of a hole's patch (homer at 1 %: four triangles 1e-4 across); sampling
            // again only moves them. They are taken out, with a ring of their neighbours the
            // second time, and the hole patched again; kept where the check then finds fewer
            // crossings and no larger deviation beyond t.
            for (int rings = 0; rings < kUnfoldTries && c.crossing_pairs > 0; ++rings) {
                OffsetStats trial = st;
                const Mesh cut = without_faces_around(res.mesh, c.crossing_faces, rings);
                PatchResult again = close_holes(cut, grid, trial);
                if (trial.boundary_edges || trial.nonmanifold_edges) continue;
                CheckResult c2 = check_offset(mesh, grid, again.mesh, co);
                if (c2.crossing_pairs >= c.crossing_pairs || !c2.inside_components.empty() ||
                    c2.deviation() > std::max(c.deviation(), st.tolerance))
                    continue;
                st.repatched_faces += res.mesh.num_triangles() - cut.num_triangles();
                res.mesh = std::move(again.mesh), c = std::move(c2);
                st.triangles = trial.triangles, st.components = trial.components;
                st.nonmanifold_vertices = trial.nonmanifold_vertices;
            }
            // Reference points that the mesh misses by more than t lie on the offset, where a
            // ball bridged past them (a shallow crease between far-apart parts of the part); so
            // do the offset's points nearest to the mesh's test points that are off by more than
            // t, where a triangle bridges past the offset (a fan too coarse around the tip of a
            // cone where many sheets meet: cheese at 5 %). They join the cloud and the ball rolls
            // again, kept while the check then finds less; each time the bridge at least halves
            // (a fan's chord error goes with the gap between its points).
            for (size_t more_round = 0; more_round < kMoreBalls && !c.passed(st.tolerance) &&
                                        (!c.missed_reference.empty() || !c.off_output.empty());
                 ++more_round) {
                OrientedCloud more = res.cloud;
                for (uint32_t i : c.missed_reference) more.push(cloud.reference[i], cloud.reference_normal[i], 0, st.spacing);
                push_onto_offset(grid, c.off_output, cloud.sheets, kProjectedOfSpacing * st.spacing, more);
                const size_t inserted = more.size() - res.cloud.size();
                // Quietly: its seconds count in the repair's line, which is open, and its stages
                // are not listed again.
                OffsetResult again = triangulate(std::move(more), st, grid, Hooks{.prefilter = hooks.prefilter}, round > 0);
                again.stats.stages = st.stages, again.stats.seconds = st.seconds;
                CheckResult c2 = check_offset(mesh, grid, again.mesh, co);
                if (!c2.inside_components.empty() || !again.watertight() || c2.crossing_pairs > c.crossing_pairs ||
                    c2.deviation() >= c.deviation())
                    break;
                again.stats.points_inserted = st.points_inserted + inserted;
                res = std::move(again), c = std::move(c2);
            }
            record_check(c, st.tolerance, st);
            failures = c.failures.size();
            if (repair) timer.end(failures, summary(c));
            last_check_failures = std::move(c.failures);
        }
        // Another round only after a failed check, and while the failures at least halve and
        // the largest deviation does not grow: refinement that does not help is cost (a round
        // costs a whole offset, and more: its refined regions hold 4x points). (A cube at a
        // spacing 50 times too coarse: the failing places of round 0's local repair were 16x
        // its check's, its deviation a tenth; round 1 had a fifth of those places and 3x the
        // deviation, and two more rounds followed, 40 s and more each.) A round that passed the
        // check but is not watertight would only be made again unchanged.
        // A local refinement is cheap enough to go on with while it does not make things worse
        // (handle.off at 5 %: a funnel's tip needs a quarter of the spacing; its three failures
        // stay three after the first halving, which adds a fifth to the points).
        if (round == 0) first_points = st.dense_points;
        const bool local = double(st.dense_points) <= kLocalRepairGrowth * double(first_points) && failures <= last_failures;
        const bool better = st.check_deviation <= last_deviation && (2 * failures <= last_failures || local);
        const bool again = o.check && !st.check_passed && round < kRepairRounds && better;
        if (again) refine = refine_at(mesh, grid, cloud, last_check_failures, st, std::move(refine));
        const std::string prefix = round ? "repair " + std::to_string(round) + ": " : "";
        for (auto& s : st.stages) stages.push_back({prefix + s.name, s.seconds, s.points, s.peak_rss_kb});
        seconds += st.seconds;
        if (round == 0 || rank(res) < rank(best)) best = std::move(res), best.stats.kept_round = round;
        last_failures = failures, last_deviation = st.check_deviation;
        if (!again) {
            best.stats.repair_rounds = round;
            break;
        }
    }
    best.stats.stages = std::move(stages);
    best.stats.seconds = seconds;
    return best;
}

} // namespace

OffsetResult offset_mesh(const Mesh& mesh, const OffsetOptions& o, const Hooks& hooks)
{
    if (o.distance < 0) {
        // Inward by D is outward by D from the complement, whose boundary is the mesh reversed:
        // its convex edges (cylinders) are the concave ones of the part, the ball rolls inside
        // the complement's offset solid, and the result faces the complement's way until it is
        // reversed back. Distances to M are unsigned, so the trim is unchanged.
        OffsetOptions inward = o;
        inward.distance = -o.distance;
        OffsetResult r = offset_outward(without_walls_inside(reversed(mesh)), inward, hooks, true);
        r.mesh = reversed(std::move(r.mesh));
        for (auto& n : r.cloud.normal) n = -n;
        r.stats.distance = o.distance;
        return r;
    }
    return offset_outward(mesh, o, hooks, false);
}

} // namespace meshoffset
