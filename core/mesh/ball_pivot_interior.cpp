// Paper §4.1-4.2, Algorithm 4; pivoting as in Bernardini et al. 1999 and Digne 2014 (paper ref.
// [10]). The cloud's normals are negated internally, so that the textbook rule "the ball lies
// on the side the normals point to" rolls it inside; triangles are reversed on output.
// Parallel as in §4.4: slabs, then a seam pass over the whole cloud.
#include "mesh/ball_pivot_interior.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>

#include <glm/geometric.hpp>

#include "index/key_set.h"
#include "error.h"
#include "index/point_grid.h"
#include "parallel.h"

namespace meshoffset {
namespace {

// Points closer to the ball centre than rho * (1 - kInside) are inside it. Relative, so that
// points exactly on the sphere (co-spherical samples) do not block each other.
constexpr double kInside = 1e-9;
// Normal compatibility (paper §4.2): each vertex normal must agree with the triangle normal.
constexpr double kMinNormalDot = 0.0;
// A sheet point's normal is the surface's, so a triangle through it must be within 75 degrees
// of it (on a radius-d sheet a triangle under a ball of radius rho <= 0.75 d tilts at most
// asin(0.75) = 49 degrees). "> 0" alone let triangles bridge a groove 2e-3 wide between two
// cylinders at 87 degrees to their vertices (slot at d = 0.099: 1.21 t, now 0.73 t). Crease and
// corner points carry a mean of several sheets' normals and keep the paper's test.
constexpr double kMinSheetNormalDot = 0.26;
// A point inside the ball does not block it if it faces away from the triangle (facing_away)
// and its normal is more than 60 degrees off each vertex's.
constexpr double kFacingAwayDot = 0.5;
// Slabs of about this many points are pivoted in parallel; fewer, larger slabs leave fewer seams.
// From this many points on there are at least two, so that two threads share the pivoting (the
// sample part at 2 %, 36 k points: 0.33 -> 0.19 s on 2 threads; slabs of 8000 had left homer
// at 1 % with 246 failed edges, so not more than that).
constexpr size_t kPointsPerSlab = 20000;
constexpr size_t kMaxSlabs = 64;
// Half-width of the unused strip between slabs, in ball radii (a pivot reaches 2 rho).
constexpr double kSeamGap = 1.0;

//! Centre of the ball of radius rho through a, b, c on the side of the normal (b-a)x(c-a).
std::optional<glm::dvec3> ball_centre(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, double rho)
{
    const glm::dvec3 ab = b - a, ac = c - a, n = glm::cross(ab, ac);
    const double n2 = glm::dot(n, n);
    if (n2 <= 1e-30 * glm::dot(ab, ab) * glm::dot(ac, ac)) return std::nullopt; // collinear
    const glm::dvec3 to_cc = (glm::cross(n, ab) * glm::dot(ac, ac) + glm::cross(ac, n) * glm::dot(ab, ab)) / (2 * n2);
    const double h2 = rho * rho - glm::dot(to_cc, to_cc);
    if (h2 <= 0) return std::nullopt;
    return a + to_cc + std::sqrt(h2) * n / std::sqrt(n2);
}

class Pivoter {
public:
    //! \param only the points this pivoter may make triangles of (a slab), or null for all. The
    //!        ball still sees every point: a pivot that first touches a point outside fails, and
    //!        the edge is left to the seam pass.
    Pivoter(const OrientedCloud& cloud, const std::vector<glm::dvec3>& inner_normals, const PointGrid& grid,
            const BallPivotOptions& o, const std::vector<uint32_t>* only)
        : p_(cloud.position), n_(inner_normals), crease_(cloud.is_crease), o_(o), grid_(grid)
    {
        used_.assign(cloud.size(), 0);
        boundary_count_.assign(cloud.size(), 0);
        allowed_.assign(cloud.size(), only ? 0 : 1);
        // About two triangles a point, three directed edges each.
        directed_.reserve(6 * (only ? only->size() : cloud.size()));
        if (only) {
            order_ = *only;
            for (uint32_t i : *only) allowed_[i] = 1;
        } else {
            order_.resize(cloud.size());
            for (uint32_t i = 0; i < cloud.size(); ++i) order_[i] = i;
        }
    }

    //! Take triangles found elsewhere (another slab) as they are; their open edges join the front.
    //! As add_triangle() of each in turn, except that the front gets only the edges still open
    //! at the end (in the order add_triangle() leaves them): an edge whose reverse comes later is
    //! not pushed only to be skipped.
    void load(const std::vector<std::array<uint32_t, 3>>& tris)
    {
        for (const auto& t : tris) {
            tris_.push_back(t);
            for (int i = 0; i < 3; ++i) directed_.insert(dkey(t[i], t[(i + 1) % 3])), used_[t[i]] = 1;
        }
        for (const auto& t : tris)
            for (int i = 0; i < 3; ++i) {
                const uint32_t x = t[i], y = t[(i + 1) % 3];
                if (has(y, x)) continue;
                ++boundary_count_[x], ++boundary_count_[y];
                front_.push_back({x, y, t[(i + 2) % 3]});
            }
    }

    //! The first pass at the base radius: the front first (loaded seams), then new seeds.
    void first_pass()
    {
        rho_ = o_.radius;
        expand();
        seed_all();
    }

    //! Later passes: a larger ball over the edges that failed (paper §4.1).
    void later_passes()
    {
        const int passes = o_.max_radius > o_.radius ? std::max(1, o_.passes) : 1;
        for (int k = 1; k < passes; ++k) {
            rho_ = o_.radius * std::pow(o_.max_radius / o_.radius, double(k) / (passes - 1));
            std::vector<FrontEdge> retry;
            retry.swap(failed_);
            for (auto& e : retry)
                if (is_boundary(e.a, e.b)) front_.push_back(e);
            expand();
            seed_all();
        }
    }

    const std::vector<std::array<uint32_t, 3>>& triangles() const { return tris_; }
    size_t seeds() const { return seeds_; }

    BallPivotResult result() const
    {
        BallPivotResult res;
        res.seeds = seeds_;
        for (const auto& e : failed_) res.failed_edges += is_boundary(e.a, e.b);
        for (uint8_t u : used_) res.unused_points += !u;
        res.mesh.positions = p_;
        res.mesh.triangles.reserve(tris_.size());
        for (const auto& t : tris_) res.mesh.triangles.push_back({t[0], t[2], t[1]}); // back to outward
        return res;
    }

private:
    struct FrontEdge {
        uint32_t a, b, opposite; // directed a->b as in its triangle (a, b, opposite)
    };

    static uint64_t dkey(uint32_t a, uint32_t b) { return (uint64_t(a) << 32) | b; }
    bool has(uint32_t a, uint32_t b) const { return directed_.count(dkey(a, b)); }
    bool is_boundary(uint32_t a, uint32_t b) const { return has(a, b) && !has(b, a); }

    bool compatible(uint32_t a, uint32_t b, uint32_t c) const
    {
        const glm::dvec3 n = glm::cross(p_[b] - p_[a], p_[c] - p_[a]);
        const double len = glm::length(n);
        auto ok = [&](uint32_t v) {
            const double dn = glm::dot(n, n_[v]);
            return dn > kMinNormalDot && (crease_[v] || dn > kMinSheetNormalDot * len);
        };
        return ok(a) && ok(b) && ok(c);
    }

    //! Point i lies beyond the plane of triangle (a, b, c) (inner normal n: towards the ball's
    //! centre) on another sheet that faces back at it across the outside: its normal is
    //! incompatible with the triangle and far from each vertex's. The ball's cap stands
    //! rc^2 / (2 rho) out beyond the triangle (~r / 3), past the far wall of any slit narrower than
    //! that, which would otherwise block every triangle of the near wall. A crease or corner point
    //! of the triangle's own surface stays a blocker: its normal is near a vertex's (homer: a
    //! corner 34 degrees off one; ignoring it let a triangle cover it and cross its fan).
    bool facing_away(uint32_t i, const glm::dvec3& n, uint32_t a, uint32_t b, uint32_t c) const
    {
        return glm::dot(n_[i], n) <= kMinNormalDot && glm::dot(p_[i] - p_[a], n) < 0 &&
               glm::dot(n_[i], n_[a]) < kFacingAwayDot && glm::dot(n_[i], n_[b]) < kFacingAwayDot &&
               glm::dot(n_[i], n_[c]) < kFacingAwayDot;
    }

    //! No point inside the ball but those of a sheet facing away (above).
    bool empty_ball(const glm::dvec3& z, double rho, uint32_t a, uint32_t b, uint32_t c) const
    {
        bool empty = true;
        const double lim = rho * rho * (1 - kInside);
        glm::dvec3 n = glm::cross(p_[b] - p_[a], p_[c] - p_[a]);
        if (glm::dot(n, z - p_[a]) < 0) n = -n; // towards the ball's centre: the inner side
        grid_.within(z, rho, [&](uint32_t i) {
            if (i == a || i == b || i == c) return;
            const glm::dvec3 v = p_[i] - z;
            if (glm::dot(v, v) >= lim) return;
            if (facing_away(i, n, a, b, c)) return;
            empty = false;
        });
        return empty;
    }

    //! Larger balls than the first can span a curved region (elephant: a 0.03 long triangle
    //! between two corners cut 3e-3 into the solid, 2.2 t), so their triangles must stay on it.
    bool close_enough(uint32_t a, uint32_t b, uint32_t c) const
    {
        if (rho_ <= o_.radius || !o_.deviation) return true;
        const glm::dvec3 A = p_[a], B = p_[b], C = p_[c];
        for (const glm::dvec3& q : {(A + B + C) / 3.0, 0.5 * (A + B), 0.5 * (B + C), 0.5 * (C + A)})
            if (o_.deviation(q) > o_.max_deviation) return false;
        return true;
    }

    //! A vertex may take a new triangle unless it is already surrounded (interior).
    bool available(uint32_t v) const { return !used_[v] || boundary_count_[v] > 0; }

    //! The new triangle's directed edges must not exist yet (manifold, consistent).
    bool can_add(uint32_t a, uint32_t b, uint32_t c) const { return !has(a, b) && !has(b, c) && !has(c, a); }

    void add_triangle(uint32_t a, uint32_t b, uint32_t c)
    {
        tris_.push_back({a, b, c});
        const uint32_t v[3] = {a, b, c};
        for (int i = 0; i < 3; ++i) {
            const uint32_t x = v[i], y = v[(i + 1) % 3];
            directed_.insert(dkey(x, y));
            used_[x] = 1;
            if (has(y, x)) { // glued: the reverse was on the front
                --boundary_count_[x];
                --boundary_count_[y];
            } else {
                ++boundary_count_[x];
                ++boundary_count_[y];
                front_.push_back({x, y, v[(i + 2) % 3]});
            }
        }
    }

    void seed_all()
    {
        for (uint32_t s : order_)
            if (!used_[s] && seed(s)) {
                ++seeds_;
                expand();
            }
    }

    double scaled(uint32_t a, uint32_t b) const
    {
        return o_.scale ? rho_ * std::min((*o_.scale)[a], (*o_.scale)[b]) : rho_;
    }

    bool seed(uint32_t s)
    {
        const double rho = scaled(s, s);
        std::vector<uint32_t> nb;
        grid_.within(p_[s], 2 * rho, [&](uint32_t i) {
            if (i != s && !used_[i] && allowed_[i]) nb.push_back(i);
        });
        std::sort(nb.begin(), nb.end(), [&](uint32_t x, uint32_t y) {
            const double dx = glm::dot(p_[x] - p_[s], p_[x] - p_[s]), dy = glm::dot(p_[y] - p_[s], p_[y] - p_[s]);
            return dx != dy ? dx < dy : x < y;
        });
        for (size_t i = 0; i < nb.size(); ++i)
            for (size_t j = i + 1; j < nb.size(); ++j) {
                uint32_t a = s, b = nb[i], c = nb[j];
                if (glm::dot(glm::cross(p_[b] - p_[a], p_[c] - p_[a]), n_[a]) < 0) std::swap(b, c);
                if (!compatible(a, b, c)) continue;
                const auto z = ball_centre(p_[a], p_[b], p_[c], rho);
                if (!z || !empty_ball(*z, rho, a, b, c) || !close_enough(a, b, c)) continue;
                add_triangle(a, b, c);
                return true;
            }
        return false;
    }

    //! The first point the ball touches when it rolls over edge a->b away from `opposite`.
    std::optional<uint32_t> pivot(const FrontEdge& e) const
    {
        const glm::dvec3 A = p_[e.a], B = p_[e.b], m = 0.5 * (A + B);
        double rho = scaled(e.a, e.b);
        auto z0 = ball_centre(A, B, p_[e.opposite], rho);
        if (!z0 && rho < rho_) z0 = ball_centre(A, B, p_[e.opposite], rho = rho_);
        if (!z0) return std::nullopt;
        const glm::dvec3 axis = glm::normalize(B - A);
        glm::dvec3 x = *z0 - m;
        x = glm::normalize(x - glm::dot(x, axis) * axis);
        const glm::dvec3 y = glm::cross(axis, x); // rolling away from `opposite`
        double best = 1e300;
        std::optional<uint32_t> hit;
        grid_.within(m, 2 * rho, [&](uint32_t k) {
            if (k == e.a || k == e.b || k == e.opposite) return;
            // New triangle (b, a, k): the edge reversed.
            const auto z = ball_centre(B, A, p_[k], rho);
            if (!z) return;
            const glm::dvec3 v = *z - m;
            double ang = std::atan2(glm::dot(v, y), glm::dot(v, x));
            if (ang < 0) ang += 2 * std::numbers::pi;
            if (ang < best || (ang == best && k < *hit)) {
                if (!compatible(e.b, e.a, k)) return;
                best = ang;
                hit = k;
            }
        });
        if (!hit || !allowed_[*hit]) return std::nullopt;
        const auto z = ball_centre(B, A, p_[*hit], rho);
        if (!empty_ball(*z, rho, e.a, e.b, *hit)) return std::nullopt;
        return hit;
    }

    void expand()
    {
        while (!front_.empty()) {
            const FrontEdge e = front_.back();
            front_.pop_back();
            if (!is_boundary(e.a, e.b)) continue;
            const auto k = pivot(e);
            if (k && available(*k) && can_add(e.b, e.a, *k) && close_enough(e.b, e.a, *k)) {
                add_triangle(e.b, e.a, *k);
            } else {
                failed_.push_back(e);
            }
        }
    }

    const std::vector<glm::dvec3>& p_;
    const std::vector<glm::dvec3>& n_;
    const std::vector<uint8_t>& crease_;
    BallPivotOptions o_;
    const PointGrid& grid_;
    std::vector<uint8_t> allowed_;
    double rho_ = 0;
    std::vector<uint8_t> used_;
    std::vector<int> boundary_count_;
    KeySet directed_;
    std::vector<std::array<uint32_t, 3>> tris_;
    std::vector<FrontEdge> front_, failed_;
    std::vector<uint32_t> order_; // the points this pivoter may seed from, in index order
    size_t seeds_ = 0;
};

} // namespace

BallPivotResult ball_pivot_interior(const OrientedCloud& cloud, const BallPivotOptions& options)
{
    if (!(options.radius > 0)) throw InputError(ExitCode::bad_distance, "ball radius must be > 0");
    // Paper §4.4: slabs along the major axis are triangulated independently, then one pivoter
    // over the whole cloud closes the seams. The slab count comes from the cloud, never from
    // the thread count, so the output is the same for any number of threads.
    const size_t n = cloud.size();
    // An even count: three slabs on two threads had them share the work 2 : 1 (the golf-ball
    // stand-in at 2 %, 70 k points: the slabs 1.50x faster on 2 threads than on one).
    const size_t pairs = (n + kPointsPerSlab) / (2 * kPointsPerSlab); // n / (2 per slab), rounded
    const size_t slabs = n < kPointsPerSlab ? 1 : std::clamp<size_t>(2 * pairs, 2, kMaxSlabs);
    // The grid and the slabs' order along the major axis at once (the order's sort in parallel
    // too): serial, the sort alone took 2.5 of the stage's 75 ms on two threads (the sample part
    // at 2 %).
    std::unique_ptr<PointGrid> grid_made;
    std::vector<uint32_t> order;
    int axis = 0;
    auto make_grid = [&] { grid_made = std::make_unique<PointGrid>(cloud.position, 2 * std::max(options.radius, options.max_radius)); };
    auto make_order = [&] {
        if (slabs < 2) return;
        Box box;
        for (const auto& p : cloud.position) box.extend(p);
        const glm::dvec3 ext = box.hi - box.lo;
        axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : ext.y >= ext.z ? 1 : 2;
        // By coordinate, then index: the keys order as the doubles do (-0 as +0), and are unique.
        std::vector<std::pair<uint64_t, uint64_t>> keyed(n);
        parallel_for(n, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) {
                const uint64_t bits = std::bit_cast<uint64_t>(cloud.position[i][axis] + 0.0);
                keyed[i] = {bits >> 63 ? ~bits : bits | (uint64_t(1) << 63), i};
            }
        });
        parallel_sort_pairs(keyed);
        order.resize(n);
        for (size_t i = 0; i < n; ++i) order[i] = uint32_t(keyed[i].second);
    };
    parallel_jobs({make_grid, make_order});
    const PointGrid& grid = *grid_made;
    std::vector<glm::dvec3> inner(n);
    for (size_t i = 0; i < n; ++i) inner[i] = -cloud.normal[i]; // ball on the inner side
    std::vector<std::vector<std::array<uint32_t, 3>>> slab_tris(slabs);
    size_t slab_seeds = 0;
    if (slabs > 1) {
        // Slabs stop short of each other: the strip between two slabs is left unused, so the
        // seam pass grows the two fronts into fresh points instead of stitching two finished
        // borders (which leaves narrow gaps, §4.4).
        const double gap = kSeamGap * std::max(options.radius, options.max_radius);
        std::vector<size_t> seeds(slabs, 0);
        parallel_for(slabs, [&](size_t b, size_t e) {
            for (size_t k = b; k < e; ++k) {
                const size_t first = k * n / slabs, last = (k + 1) * n / slabs;
                const double lo = k == 0 ? -1e300 : cloud.position[order[first]][axis] + gap;
                const double hi = k + 1 == slabs ? 1e300 : cloud.position[order[last - 1]][axis] - gap;
                std::vector<uint32_t> mine;
                for (size_t q = first; q < last; ++q) {
                    const double c = cloud.position[order[q]][axis];
                    if (c >= lo && c <= hi) mine.push_back(order[q]);
                }
                std::sort(mine.begin(), mine.end());
                Pivoter slab(cloud, inner, grid, options, &mine);
                slab.first_pass();
                slab_tris[k] = slab.triangles();
                seeds[k] = slab.seeds();
            }
        }, 1);
        for (size_t k : seeds) slab_seeds += k;
    }
    Pivoter all(cloud, inner, grid, options, nullptr);
    for (const auto& t : slab_tris) all.load(t);
    all.first_pass();
    all.later_passes();
    BallPivotResult res = all.result();
    res.seeds += slab_seeds;
    return res;
}

} // namespace meshoffset
