// Paper §3.4, Algorithm 3. Deviations: segments are limited to the sheet's own domain (a plane
// point stays over its face, a cylinder point over its edge), so a search never "finds" a
// boundary beyond where the sheet ends; and since the cylinders and spheres cover exactly their
// normal cones (offset_sheets.cpp), a face point at a convex edge or vertex also searches into
// that cylinder or sphere, and a cylinder point at a vertex into its sphere, for creases that
// lie on the junction.
#include "cloud/trim_points.h"

#include <algorithm>
#include <cmath>
#include <mutex>

#include <glm/geometric.hpp>

#include "cloud/assign_normals.h"
#include "cloud/local_spacing.h"
#include "cloud/offset_sheets.h"
#include "cloud/poisson_decimate.h"
#include "parallel.h"

namespace meshoffset {
namespace {

void frame(const glm::dvec3& n, glm::dvec3& e1, glm::dvec3& e2)
{
    const glm::dvec3 h = std::abs(n.x) < 0.6 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    e1 = glm::normalize(glm::cross(n, h));
    e2 = glm::cross(n, e1);
}

//! How far the ray p + s dir (p on the face, dir in its plane) stays on the face, at most
//! \p len: where it first leaves an edge's side, a point on an edge counting as inside (a slack
//! relative to the face's area). In closed form: a 40-step bisection on a point-in-triangle test
//! had been a fifth of the crease search on the golf stand-in (0.71 -> 0.56 s), whose faces are
//! smaller than the search.
double along_face(const glm::dvec3& p, const glm::dvec3& dir, const glm::dvec3& a, const glm::dvec3& b,
                  const glm::dvec3& c, const glm::dvec3& n, double len)
{
    const double eps = -1e-12 * glm::dot(glm::cross(b - a, c - a), n);
    const glm::dvec3 from[3] = {a, b, c}, to[3] = {b, c, a};
    for (int k = 0; k < 3; ++k) {
        // x is on the inner side of this edge where dot(cross(to - from, x - from), n) >= eps:
        // affine along the ray, g + s rate.
        const glm::dvec3 inward = glm::cross(n, to[k] - from[k]);
        const double g = glm::dot(inward, p - from[k]), rate = glm::dot(inward, dir);
        if (rate < 0) len = std::min(len, std::max(0.0, (g - eps) / -rate));
    }
    return len;
}

//! The validity rule along search lines, and the bisection to where it changes.
class BoundarySearch {
public:
    //! The last walk that found a point valid: every triangle within d + gather of it and its
    //! closest point, in the order met (what meeting_at() needs there).
    struct Walked {
        glm::dvec3 at{0};
        std::vector<std::pair<uint32_t, ClosestPoint>> within;
        bool set = false;
    };

    BoundarySearch(const TriangleTree& grid, const TrimOptions& rule)
        : grid_(grid), rule_(rule), limit2_((rule.distance - rule.slack) * (rule.distance - rule.slack))
    {
    }
    //! As if made afresh (the same answers from here on), the buffers kept.
    void restart()
    {
        std::fill(std::begin(cache_), std::end(cache_), TriangleTree::kNoTriangle);
        last_.set = false;
    }
    //! The last valid walk where it was at \p x, else null.
    const Walked* walked_at(const glm::dvec3& x) const { return last_.set && last_.at == x ? &last_ : nullptr; }
    //! TriangleTree::behind_within(w.at, d + gather), from the walk (asked only where needed:
    //! most valid walks are not the last of their search).
    bool behind(const Walked& w) const
    {
        const double radius = rule_.distance + rule_.gather, r2 = radius * radius;
        for (const auto& [t, cp] : w.within)
            if (cp.distance2 < r2 && grid_.behind_plane(t, w.at, cp)) return true;
        return false;
    }
    //! on_offset(); where \p x is closer than the limit to a triangle, \p by is that triangle
    //! (kNoTriangle where walls facing each other made it invalid).
    bool valid(const glm::dvec3& x, uint32_t& by)
    {
        for (int k = 0; k < kCache; ++k)
            if (cache_[k] != TriangleTree::kNoTriangle && grid_.closest_on(x, cache_[k]).distance2 < limit2_) {
                by = cache_[k];
                std::rotate(cache_, cache_ + k, cache_ + k + 1);
                return false;
            }
        uint32_t w = TriangleTree::kNoTriangle;
        if (on_offset(grid_, x, rule_, &w, nullptr, &scratch_)) {
            std::swap(scratch_, last_.within);
            last_.at = x, last_.set = true;
            return true;
        }
        by = w;
        if (w != TriangleTree::kNoTriangle) {
            std::rotate(cache_, cache_ + kCache - 1, cache_ + kCache);
            cache_[0] = w;
        }
        return false;
    }
    //! What valid(x, by) does for a point known invalid, \p by a triangle closer than the limit
    //! (kNoTriangle: facing walls).
    void invalid_by(uint32_t by)
    {
        if (by == TriangleTree::kNoTriangle) return;
        std::rotate(cache_, cache_ + kCache - 1, cache_ + kCache);
        cache_[0] = by;
    }
    bool valid(const glm::dvec3& x)
    {
        uint32_t by = TriangleTree::kNoTriangle;
        return valid(x, by);
    }
    //! at(v) is valid and at(u) invalid (closer than the limit to triangle \p by where known):
    //! both move to the boundary until |v - u| * length <= precision. Where the triangle that
    //! makes u invalid is known, the point where it stops being closer than the limit is found
    //! first, one closest point a step, and only that point is tested in full: mostly it is
    //! valid, and one query replaces the half of the steps that a plain bisection finds valid.
    //! On return \p by is what makes u invalid, where known.
    template <class At> void narrow(At&& at, double& v, double& u, uint32_t& by, double length, double precision)
    {
        while (std::abs(v - u) * length > precision) {
            if (by == TriangleTree::kNoTriangle) {
                const double mid = 0.5 * (u + v);
                (valid(at(mid), by) ? v : u) = mid;
                continue;
            }
            double a = u, b = v; // at(a) closer than the limit to `by`
            while (std::abs(b - a) * length > precision) {
                const double mid = 0.5 * (a + b);
                (grid_.closest_on(at(mid), by).distance2 < limit2_ ? a : b) = mid;
            }
            u = a;
            if (b == v) return;
            if (valid(at(b), by)) {
                v = b;
                return;
            }
            u = b;
        }
    }

private:
    const TriangleTree& grid_;
    TrimOptions rule_;
    double limit2_;
    // The triangles that made recent queries invalid, latest first: a seed's segments point
    // different ways, and each is mostly made invalid by one of a few triangles. Kept for one
    // seed only, so that the answers do not depend on the order of the seeds.
    static constexpr int kCache = 4;
    uint32_t cache_[kCache] = {TriangleTree::kNoTriangle, TriangleTree::kNoTriangle, TriangleTree::kNoTriangle,
                               TriangleTree::kNoTriangle};
    Walked last_;
    std::vector<std::pair<uint32_t, ClosestPoint>> scratch_;
};

//! A bound on the turning angle of the crease that the invalid seed \p x, on a plane sheet of
//! normal \p n, finds against the triangle \p by that makes it invalid; above pi where there is
//! none. At the seed the two sheets' normals are n and the direction from by's closest point.
//! Where that point is on an edge or corner of by, the direction turns on the way to the
//! crease, by up to distance / d, and the crease is about depth / sin(angle) away (depth: how
//! much closer than d by is), at most \p search.
double shallow_crease(const TriangleTree& grid, const glm::dvec3& x, const glm::dvec3& n, uint32_t by, double d,
                      double search)
{
    if (by == TriangleTree::kNoTriangle) return 4;
    const ClosestPoint c = grid.closest_on(x, by);
    const double r = std::sqrt(c.distance2);
    if (!(r > 0)) return 4;
    const double angle = std::acos(std::clamp(glm::dot(n, (x - c.point) / r), -1.0, 1.0));
    if (c.feature == TriangleFeature::face) return angle;
    return angle + std::min(search, std::max(0.0, d - r) / std::max(std::sin(angle), 1e-12)) / d;
}

} // namespace

namespace {

//! One search segment on a sheet, s in [0, 1]: a line, origin + s a, with the sheet normal b;
//! or an arc of radius d around origin, from angle phi0 turning by delta in the orthonormal
//! frame (a, b). s = 0 is the invalid seed; the bisection keeps lo invalid and hi valid.
struct Segment {
    glm::dvec3 origin, a, b;
    double phi0 = 0, delta = 0, length = 0;
    bool arc = false;
    double lo = 0, hi = 1;
    SheetRef sheet;
    uint32_t by = TriangleTree::kNoTriangle; // the triangle that makes at(lo) invalid, where known

    glm::dvec3 normal_at(double s) const
    {
        if (!arc) return b;
        const double phi = phi0 + s * delta;
        return std::cos(phi) * a + std::sin(phi) * b;
    }
    glm::dvec3 at(double s, double d) const { return arc ? origin + d * normal_at(s) : origin + s * a; }
};

//! Where a segment crossed the boundary: the point, its sheet's normal there, and the triangle
//! that ends the sheet (kNoTriangle where unknown). Kept instead of the segment: on the golf
//! stand-in at 5 % the 384 k segments with their chunks' copies were 205 MB of the peak.
struct Crossing {
    glm::dvec3 point, normal;
    SheetRef sheet;
    uint32_t by = TriangleTree::kNoTriangle;
    TrimPoints::Met met;
};

//! What the walk \p w says of the sheets meeting at its point, as a TrimPoints::Met: the
//! directions as meeting_normals() finds them from it, where there are one or two. Its merge
//! rule in place, stopping at a third direction: meeting_normals() itself, two vectors a crossing,
//! made the crease search 4-5 % slower on the golf stand-in.
TrimPoints::Met met_of(const BoundarySearch& search, const BoundarySearch::Walked& w)
{
    TrimPoints::Met m;
    glm::dvec3 dirs[2];
    int n = 0;
    for (const auto& [t, cp] : w.within) {
        const glm::dvec3 u = glm::normalize(w.at - cp.point);
        bool known = false;
        for (int k = 0; k < n && !known; ++k) known = one_sheet(u, dirs[k]);
        if (known) continue;
        if (n == 2) return m; // a third: not kept
        dirs[n] = u, m.triangle[n++] = t;
    }
    if (n == 0) return m;
    m.count = uint8_t(n), m.behind = search.behind(w);
    return m;
}

} // namespace

TrimPointResult find_trim_points(const Mesh& mesh, const MeshTopology& topo, const TriangleTree& grid,
                                 const OffsetCloud& cloud, const TrimResult& trim, const TrimPointOptions& o)
{
    const double d = o.distance;
    const TrimOptions rule{.distance = d, .slack = o.slack, .search = o.search, .gather = o.gather};
    const std::vector<glm::dvec3> normals = face_normals(mesh);
    const std::vector<Arc> arcs = edge_arcs(mesh, topo, normals);
    const std::vector<Cap> caps = vertex_caps(mesh, topo, normals, arcs);
    auto spacing_of = [&](const SheetRef& sh) {
        return sheet_spacing(sh, o.face_spacing, o.edge_spacing, o.vertex_spacing, o.search);
    };

    // Crossing segments chunk by chunk, put in seed order afterwards: the same at any thread count.
    struct Chunk {
        size_t begin = 0, searched = 0;
        std::vector<Crossing> found;
        std::vector<uint32_t> shallow;
    };
    std::vector<Chunk> chunks;
    std::mutex chunks_mutex;
    parallel_for(cloud.size(), [&](size_t b, size_t e) {
        Chunk out;
        out.begin = b;
        // One search a task, restarted per seed so that its buffers stay. Its last valid walk
        // gives each crossing the sheets meeting there (the corner search's first question).
        BoundarySearch search(grid, rule);
        for (size_t i = b; i < e; ++i) {
            if (trim.state[i] != TrimState::near) continue;
            // Fresh for each seed: which triangle the search names, and so where the bisection
            // ends, depends on what it tried before; carried from seed to seed it would
            // depend on how the work was split between threads.
            search.restart();
            const SheetRef sh = cloud.sheet[i];
            const glm::dvec3 base = cloud.base[i], n = cloud.normal[i];
            uint32_t seed_by = TriangleTree::kNoTriangle;
            bool seed_asked = false;
            // Plane seeds only: a cylinder or sphere seed is mostly invalid by a rounding error
            // at the seam where its patch meets a face's (their normal cones meet exactly), and
            // at the slot of exactly 2d the searches from such seeds found the corner where its
            // two folds meet (two of three seeds left a handle there without them).
            if (o.shallow > 0 && sh.kind == SheetKind::plane) {
                // The trim's walk met the triangle (or the facing walls) that makes it invalid.
                seed_asked = true;
                seed_by = trim.by[i];
                search.invalid_by(seed_by);
                if (shallow_crease(grid, cloud.position[i], n, seed_by, d, o.search) <= o.shallow) {
                    out.shallow.push_back(uint32_t(i));
                    continue;
                }
            }
            auto try_segment = [&](Segment g) {
                if (!search.valid(g.at(1.0, d))) return;
                // The seed is invalid (trim_exact said so); which triangle makes it so is asked
                // once, for the first segment that crosses.
                if (!seed_asked && search.valid(cloud.position[i], seed_by)) return;
                seed_asked = true;
                g.by = seed_by;
                search.narrow([&](double s) { return g.at(s, d); }, g.hi, g.lo, g.by, g.length, o.precision);
                const glm::dvec3 at = g.at(g.hi, d);
                const BoundarySearch::Walked* walked = search.walked_at(at);
                out.found.push_back({at, g.normal_at(g.hi), g.sheet, g.by, walked ? met_of(search, *walked) : TrimPoints::Met{}});
            };
            auto line = [&](const glm::dvec3& from, const glm::dvec3& step, const SheetRef& on) {
                Segment g{.origin = from, .a = step, .b = n, .length = glm::length(step), .sheet = on};
                try_segment(g);
            };
            auto arc = [&](const glm::dvec3& centre, const glm::dvec3& u, const glm::dvec3& w, double phi0, double delta,
                           const SheetRef& on) {
                Segment g{.origin = centre, .a = u, .b = w, .phi0 = phi0, .delta = delta, .length = d * std::abs(delta),
                          .arc = true, .sheet = on};
                try_segment(g);
            };
            // A point at a vertex is also on the rim of the vertex's sphere, and a face point at
            // a convex edge is the end of that edge's cylinder: where the point is invalid and
            // the sphere or cylinder next to it is not, the crease is the junction (the cusps
            // where the rim cylinders and corner spheres over a slot exactly 2d wide meet),
            // which only a search from the point into that patch finds.
            auto into_cap = [&](uint32_t v) {
                const Cap& cap = caps[v];
                if (!(cap.angle > 0) || cap.full || base != mesh.positions[v]) return;
                const glm::dvec3 k = glm::cross(n, cap.axis);
                const double theta = std::atan2(glm::length(k), glm::dot(n, cap.axis));
                if (theta < 1e-9) return;
                const glm::dvec3 axis = glm::normalize(k);
                arc(base, n, glm::cross(axis, n), 0, std::min(o.search / d, theta), sh);
            };
            auto into_arc = [&](uint32_t edge) {
                if (edge == kNone || !(arcs[edge].alpha > 0) || topo.edges[edge].face_count != 2) return;
                const glm::dvec3 P = mesh.positions[topo.edges[edge].v[0]], Q = mesh.positions[topo.edges[edge].v[1]];
                if (glm::length(glm::cross(Q - P, base - P)) > 1e-9 * glm::dot(Q - P, Q - P)) return;
                const Arc& ea = arcs[edge];
                const bool first = topo.edges[edge].faces[0] == sh.entity;
                const double span = std::min(o.search / d, ea.alpha);
                arc(base, ea.u, ea.w, first ? 0 : ea.alpha, first ? span : -span, sh);
            };
            if (sh.kind == SheetKind::plane) {
                const auto& t = mesh.triangles[sh.entity];
                const glm::dvec3 A = mesh.positions[t[0]], B = mesh.positions[t[1]], C = mesh.positions[t[2]];
                glm::dvec3 e1, e2;
                frame(n, e1, e2);
                for (const glm::dvec3 dir : {e1, -e1, e2, -e2}) {
                    // Clipped to the face so it stays on this sheet.
                    const double len = along_face(base, dir, A, B, C, n, o.search);
                    if (len <= o.precision) continue;
                    line(base + d * n, len * dir, sh);
                }
                for (const uint32_t edge : topo.face_edges[sh.entity]) into_arc(edge);
                for (const uint32_t v : t) into_cap(v);
            } else if (sh.kind == SheetKind::cylinder) {
                const auto& ed = topo.edges[sh.entity];
                const glm::dvec3 A = mesh.positions[ed.v[0]], B = mesh.positions[ed.v[1]];
                const double L = glm::length(B - A);
                const glm::dvec3 axis = (B - A) / L;
                const double at0 = glm::dot(base - A, axis);
                for (const double sgn : {1.0, -1.0}) {
                    const double len = std::min(o.search, sgn > 0 ? L - at0 : at0);
                    if (len > o.precision) line(base + d * n, (sgn * len) * axis, sh);
                    arc(base, n, glm::cross(axis, n), 0, sgn * o.search / d, sh);
                }
                into_cap(ed.v[0]), into_cap(ed.v[1]);
            } else {
                glm::dvec3 e1, e2;
                frame(n, e1, e2);
                const double ang = o.search / d;
                for (const glm::dvec3 axis : {e1, e2})
                    for (const double sgn : {1.0, -1.0}) arc(base, n, glm::cross(axis, n), 0, sgn * ang, sh);
            }
            ++out.searched;
        }
        const std::lock_guard<std::mutex> lock(chunks_mutex);
        chunks.push_back(std::move(out));
    });
    std::sort(chunks.begin(), chunks.end(), [](const Chunk& x, const Chunk& y) { return x.begin < y.begin; });
    TrimPointResult res;
    std::vector<Crossing> found;
    size_t total = 0;
    for (const Chunk& ch : chunks) total += ch.found.size();
    found.reserve(total);
    for (Chunk& ch : chunks) {
        res.searched += ch.searched;
        res.shallow.insert(res.shallow.end(), ch.shallow.begin(), ch.shallow.end());
        found.insert(found.end(), ch.found.begin(), ch.found.end());
        std::vector<Crossing>().swap(ch.found);
    }
    res.bisections = found.size();

    // Neighbouring seeds find the same crease many times over (on a finely tessellated part,
    // 7x what decimation keeps): the points are thinned to a fraction of the spacing, which the
    // decimation's crease spacing (r / 3) stays above, before corners are searched from them.
    // Each point faces along the mean of its sheet's normal and the direction from the triangle
    // that ends the sheet there, near the normal it will get, so that, as in the decimation, the
    // creases on the two walls of a slit, and the two rows of a fold, are kept apart.
    if (o.thin > 0 && !found.empty()) {
        // In place and in parallel, and the crossings freed before the decimation: on cheese at
        // 2 % the 1.9 M crossings (64 bytes each) and the cloud made of them set the run's peak.
        const size_t count = found.size();
        OrientedCloud at;
        at.position.resize(count), at.normal.resize(count), at.is_crease.assign(count, 1), at.spacing.resize(count);
        std::vector<SheetRef> sheet(count);
        std::vector<TrimPoints::Met> met(count);
        parallel_for(count, [&](size_t b, size_t e) {
            for (size_t k = b; k < e; ++k) {
                const Crossing& g = found[k];
                const glm::dvec3 p = g.point, n = g.normal;
                glm::dvec3 m = n;
                if (g.by != TriangleTree::kNoTriangle) {
                    const glm::dvec3 q = grid.closest_on(p, g.by).point;
                    if (glm::length(p - q) > 0) m = n + glm::normalize(p - q);
                }
                at.position[k] = p, at.normal[k] = glm::length(m) > 1e-9 ? glm::normalize(m) : n;
                at.spacing[k] = spacing_of(g.sheet), sheet[k] = g.sheet, met[k] = g.met;
            }
        });
        std::vector<Crossing>().swap(found);
        const std::vector<uint32_t> keep = poisson_decimate(at, {.spacing = o.search, .crease_spacing = o.thin * o.search, .seed = o.seed}).source;
        for (const uint32_t k : keep)
            res.points.position.push_back(at.position[k]), res.points.sheet.push_back(sheet[k]), res.points.met.push_back(met[k]);
    } else {
        for (const Crossing& g : found)
            res.points.position.push_back(g.point), res.points.sheet.push_back(g.sheet), res.points.met.push_back(g.met);
    }
    return res;
}

namespace {

//! The rest of meeting_at() once the first radius's directions (\p dirs, their first triangles in
//! \p triangles) are known: a sheet facing a lone one is looked for further out.
std::vector<glm::dvec3> with_facing(const TriangleTree& grid, const glm::dvec3& x, double d, double gather,
                                    std::vector<glm::dvec3> dirs, std::vector<uint32_t>* triangles)
{
    if (dirs.size() != 1) return dirs;
    std::vector<uint32_t> wider;
    const auto around = meeting_normals(grid, x, d + 2 * gather, &wider);
    for (size_t k = 0; k < around.size(); ++k)
        if (glm::dot(around[k], dirs[0]) < -std::cos(kMinCreaseAngle)) { // facing, as the opposed rule has it
            dirs.push_back(around[k]);
            if (triangles) triangles->push_back(wider[k]);
            break;
        }
    return dirs;
}

//! The sheets meeting at \p x: those within d + gather, and where only one is, a sheet facing it
//! within d + 2 gather. That is a fold, where the opposed rule ended both sheets (cylinders
//! tangent over a slot of exactly 2d): the bisection stops where the facing sheet is at
//! d + gather, so it falls just outside the first radius. Facing means what it means in that
//! rule: within kMinCreaseAngle of opposite.
//! \param search where given and its last valid walk was at \p x, the first radius is read from that walk
std::vector<glm::dvec3> meeting_at(const TriangleTree& grid, const glm::dvec3& x, double d, double gather,
                                   std::vector<uint32_t>* triangles = nullptr, bool* behind = nullptr,
                                   const BoundarySearch* search = nullptr)
{
    const BoundarySearch::Walked* walked = search ? search->walked_at(x) : nullptr;
    auto dirs = walked ? meeting_normals(x, walked->within, triangles) : meeting_normals(grid, x, d + gather, triangles, behind);
    if (walked && behind) *behind = search->behind(*walked);
    return with_facing(grid, x, d, gather, std::move(dirs), triangles);
}

//! The point at distance \p d from all three triangles, by Newton's method from \p x (each
//! distance has the unit direction from its closest point as gradient); false where the
//! directions are nearly coplanar or it does not converge within \p reach of \p x.
bool meet_of_three(const TriangleTree& grid, const uint32_t tri[3], double d, double precision, double reach,
                   glm::dvec3& x)
{
    const glm::dvec3 start = x;
    for (int it = 0; it < 12; ++it) {
        glm::dvec3 n[3];
        double f[3], worst = 0;
        for (int k = 0; k < 3; ++k) {
            const ClosestPoint cp = grid.closest_on(x, tri[k]);
            const double r = std::sqrt(cp.distance2);
            if (r <= 0) return false;
            n[k] = (x - cp.point) / r;
            f[k] = r - d;
            worst = std::max(worst, std::abs(f[k]));
        }
        if (worst <= precision) return true;
        // J has the rows n[k]; J^-1 the columns cross(n1, n2), cross(n2, n0), cross(n0, n1) / det.
        const glm::dvec3 c0 = glm::cross(n[1], n[2]), c1 = glm::cross(n[2], n[0]), c2 = glm::cross(n[0], n[1]);
        const double det = glm::dot(n[0], c0);
        if (std::abs(det) < std::pow(std::sin(kMinCreaseAngle), 2)) return false;
        x -= (f[0] * c0 + f[1] * c1 + f[2] * c2) / det;
        if (glm::length(x - start) > reach) return false;
    }
    return false;
}

void record_meet(const std::vector<glm::dvec3>& dirs, glm::dvec3& sum, uint8_t& count)
{
    sum = meeting_normal(dirs);
    count = uint8_t(std::min<size_t>(dirs.size(), 255));
}

} // namespace

// Creases that converge on a corner (the rim cylinders of a hole narrower than 2d, over its
// axis) end in sheets too narrow for the dense samples some way before it: the nearest crease
// point may be more than a spacing away.
constexpr double kCornerReachOfSearch = 3;

TrimPoints find_corner_points(const TriangleTree& grid, TrimPoints& creases, const TrimPointOptions& o)
{
    creases.meet_sum.assign(creases.size(), glm::dvec3(0));
    creases.meet_count.assign(creases.size(), 0);
    creases.behind.assign(creases.size(), 0);
    const double gather = o.gather;
    const TrimOptions rule{.distance = o.distance, .slack = o.slack, .search = o.search, .gather = o.gather};
    struct Found {
        glm::dvec3 p[4], sum[4];
        uint8_t count[4], behind[4];
        int n = 0;
    };
    std::vector<Found> found(creases.size());
    const double fill = 0.5 * o.search, reach = kCornerReachOfSearch * o.search;
    parallel_for(creases.size(), [&](size_t b, size_t e) {
        // Each point found valid is asked which sheets meet there next: the walk that found it
        // valid has met them all (a second walk had been a third of the stage, 2026-12-22).
        BoundarySearch search(grid, rule);
        for (size_t i = b; i < e; ++i) {
            search.restart(); // fresh for each point, as in find_trim_points
            const glm::dvec3 x = creases.position[i];
            std::vector<uint32_t> pair;
            bool behind = false;
            std::vector<glm::dvec3> dirs;
            const TrimPoints::Met* met = creases.met.size() == creases.size() && creases.met[i].count ? &creases.met[i] : nullptr;
            if (met) {
                // The same directions from the same closest points, without the walk.
                for (int k = 0; k < met->count; ++k) {
                    pair.push_back(met->triangle[k]);
                    dirs.push_back(glm::normalize(x - grid.closest_on(x, met->triangle[k]).point));
                }
                behind = met->behind;
                dirs = with_facing(grid, x, o.distance, gather, std::move(dirs), &pair);
            } else {
                dirs = meeting_at(grid, x, o.distance, gather, &pair, &behind);
            }
            creases.behind[i] = behind;
            record_meet(dirs, creases.meet_sum[i], creases.meet_count[i]);
            if (dirs.size() != 2) continue;
            const glm::dvec3 c = glm::cross(dirs[0], dirs[1]);
            if (glm::length(c) < std::sin(kMinCreaseAngle)) continue;
            const glm::dvec3 t = glm::normalize(c);
            for (const double sgn : {1.0, -1.0}) {
                // Fill: the point half a spacing along the crease, if it is still on it (two
                // sheets meet there; a curved crease leaves its tangent and fails this).
                const glm::dvec3 half = x + sgn * fill * t;
                if (search.valid(half)) {
                    bool behind = false;
                    const auto at_half = meeting_at(grid, half, o.distance, gather, nullptr, &behind, &search);
                    if (at_half.size() == 2) {
                        Found& f = found[i];
                        record_meet(at_half, f.sum[f.n], f.count[f.n]);
                        f.behind[f.n] = behind;
                        f.p[f.n++] = half;
                    }
                }
                const glm::dvec3 far = x + sgn * reach * t;
                uint32_t far_by = TriangleTree::kNoTriangle;
                if (search.valid(far, far_by)) continue;
                double lo = 0, hi = reach; // lo valid, hi invalid
                search.narrow([&](double s) { return x + sgn * s * t; }, lo, hi, far_by, 1.0, o.precision);
                // Only a corner if three sheets meet there; else the line just left the crease
                // (a curved crease, or the end of a sheet).
                glm::dvec3 q = x + sgn * lo * t;
                bool behind_q = false;
                auto at_q = meeting_at(grid, q, o.distance, gather, nullptr, &behind_q, &search);
                // A curved crease (two cylinders, a cylinder and a plane) leaves its tangent: the
                // line reaches the third sheet off the corner. Newton on the three finds it.
                const uint32_t three[3] = {pair[0], pair[1], far_by};
                glm::dvec3 m = q;
                if (at_q.size() < 3 && far_by != TriangleTree::kNoTriangle && far_by != pair[0] &&
                    far_by != pair[1] && meet_of_three(grid, three, o.distance, 0.1 * o.precision, o.search, m) &&
                    search.valid(m)) {
                    bool behind_m = false;
                    auto at_m = meeting_at(grid, m, o.distance, gather, nullptr, &behind_m, &search);
                    if (at_m.size() >= 3) q = m, at_q = std::move(at_m), behind_q = behind_m;
                }
                if (at_q.size() >= 3) {
                    Found& f = found[i];
                    record_meet(at_q, f.sum[f.n], f.count[f.n]);
                    f.behind[f.n] = behind_q;
                    f.p[f.n++] = q;
                }
            }
        }
    });
    std::vector<TrimPoints::Met>().swap(creases.met); // read; the points change hereafter
    TrimPoints out;
    for (size_t i = 0; i < creases.size(); ++i)
        for (int k = 0; k < found[i].n; ++k) {
            out.position.push_back(found[i].p[k]);
            out.sheet.push_back(creases.sheet[i]);
            out.meet_sum.push_back(found[i].sum[k]);
            out.meet_count.push_back(found[i].count[k]);
            out.behind.push_back(found[i].behind[k]);
        }
    return out;
}

} // namespace meshoffset
