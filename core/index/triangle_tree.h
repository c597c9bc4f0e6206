#pragma once
// Bounding-volume hierarchy over the triangles of a mesh, for distance queries within a radius.
// Paper §3.3 uses a voxel grid of offset-distance resolution. A grid visits every triangle in
// the 27 cells around a query: on a finely tessellated part that is thousands of triangles per
// query when d is large against the faces (rocker arm at 5 %: 7.6 us per trimmed point), while
// the tree visits only the boxes within the radius: a few triangles next to the foot point of a
// sheet point. bench/results/triangle-index.md has the measurement that replaced the grid.

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "geom/point_triangle.h"
#include "types/mesh.h"

namespace meshoffset {

class TriangleTree {
public:
    static constexpr uint32_t kNoTriangle = 0xffffffffu;

    //! Keeps a reference to \p mesh, which must outlive the tree and not change.
    explicit TriangleTree(const Mesh& mesh);

    //! True if some triangle is strictly closer to \p p than \p radius (early exit).
    bool any_closer(const glm::dvec3& p, double radius) const;
    //! Squared distance to the nearest triangle within \p radius, or +inf when none is.
    double distance2_within(const glm::dvec3& p, double radius) const;
    //! The closest point of the nearest triangle within \p radius (the first met of equally
    //! near ones); distance2 +inf when none is.
    ClosestPoint closest_within(const glm::dvec3& p, double radius) const;
    //! One pass for the validity rule: false as soon as a triangle is closer than \p limit;
    //! otherwise false if two triangles within \p radius (>= limit) are reached in nearly
    //! opposite directions ((p - c1).(p - c2) < -cos_limit |p - c1| |p - c2|: p lies between
    //! two facing walls); true else.
    //! \param witness if given, set on a false answer: the triangle found closer than \p limit,
    //! or kNoTriangle where two walls face each other (a search line asks it first next time).
    //! \param behind if given, set on a true answer to behind_within(p, radius), from the same walk
    //! \param within if given, the triangles within \p radius and their closest points, in the
    //! order for_each_within(p, radius) meets them: all of them on a true answer
    bool clear_and_unopposed(const glm::dvec3& p, double limit, double radius, double cos_limit,
                             uint32_t* witness = nullptr, bool* behind = nullptr,
                             std::vector<std::pair<uint32_t, ClosestPoint>>* within = nullptr) const;
    //! distance2_within(p, radius), and in the same pass whether two triangles within \p facing
    //! (<= radius) are reached in nearly opposite directions, as clear_and_unopposed has it
    //! (distance2_and_facing_group() of one point).
    double distance2_and_facing(const glm::dvec3& p, double radius, double facing, double cos_limit, bool& opposed) const;
    //! Points that distance2_and_facing_group() takes at once.
    static constexpr int kGroup = 16;
    //! distance2_and_facing() of each of \p n <= kGroup points, into d2[i] and opposed[i], in one
    //! pass down the tree: points near one another (the check's test points of one triangle)
    //! share the boxes they open, most of a query's work.
    void distance2_and_facing_group(const glm::dvec3* p, int n, double radius, double facing, double cos_limit,
                                    double* d2, uint8_t* opposed) const;
    //! The closest point of triangle \p t to \p p, as every query here computes it.
    ClosestPoint closest_on(const glm::dvec3& p, uint32_t t) const;
    //! The trim's three-way test in one pass: 0 if a triangle is closer than \p deep, else 1
    //! if one is closer than \p limit or two within \p radius face each other, else 2. With 2,
    //! \p is_behind (if given) says behind_within(p, behind). With 1, \p witness (if given) is
    //! the first triangle met closer than \p limit, or kNoTriangle where two facing walls came
    //! first (trim_class_group() of one point).
    int trim_class(const glm::dvec3& p, double deep, double limit, double radius, double cos_limit,
                   double behind = 0, bool* is_behind = nullptr, uint32_t* witness = nullptr) const;
    //! trim_class() of each of \p n <= kGroup points in one pass down the tree, into cls[i],
    //! is_behind[i] and witness[i] (both optional). Each point's class and flag are what it gets
    //! alone; its witness may differ, the order in which triangles are met being the group's.
    void trim_class_group(const glm::dvec3* p, int n, double deep, double limit, double radius, double cos_limit,
                          double behind, int* cls, uint8_t* is_behind = nullptr, uint32_t* witness = nullptr) const;
    //! True if a triangle strictly closer than \p radius has \p p behind its plane (on the side
    //! its normal turns away from): the nearest triangle does so for every point inside a
    //! consistently oriented solid, and none within the distance of the nearest point of M does
    //! for a point outside it.
    bool behind_within(const glm::dvec3& p, double radius) const;
    //! Whether \p p is behind the plane of triangle \p t, \p cp its closest point on it, as
    //! behind_within() judges each triangle.
    bool behind_plane(uint32_t t, const glm::dvec3& p, const ClosestPoint& cp) const;
    //! True if a triangle other than \p except is strictly closer than \p radius to the closed
    //! triangle \p s (early exit; exact up to the rounding of the distance). With \p behind, a
    //! plane (unit normal, offset), triangles with no corner above it (n.c > offset) do not count;
    //! where front_margin >= 0, only those of them whose own plane has every corner of \p s in
    //! front of it by more than front_margin (and its rounding).
    struct Plane3 {
        glm::dvec3 normal;
        double offset;
        double front_margin = -1;
    };
    bool any_near_triangle(const std::array<glm::dvec3, 3>& s, double radius, uint32_t except,
                           const Plane3* behind = nullptr) const;
    //! Calls fn(triangle, closest) for every triangle whose distance to \p p is <= radius.
    void for_each_within(const glm::dvec3& p, double radius,
                         const std::function<void(uint32_t, const ClosestPoint&)>& fn) const;

    const Mesh& mesh() const { return mesh_; }

private:
    //! Calls f(triangle, closest) for triangles whose box is within sqrt(r2) of \p p, nearer
    //! boxes first, until f returns true (then returns true); f may shrink r2 as it goes.
    template <class F> bool visit(const glm::dvec3& p, double& r2, F&& f) const;
    //! visit() for \p n <= kGroup points at once: a box is opened for the points whose own r2
    //! reaches it; f(i, triangle, closest) for point i, which may shrink r2[i].
    template <class F> void visit_group(const glm::dvec3* p, int n, double* r2, F&& f) const;
    //! Whether the plane, the edge lines and the disc of slot \p k leave it within sqrt(r2) of \p p.
    bool may_reach(size_t k, const glm::dvec3& p, double r2) const;

    struct Node {
        glm::dvec3 lo, hi;
        uint32_t first = 0; // inner: index of the left child (the right one follows); leaf: first slot in order_
        uint32_t count = 0; // 0: inner node; else triangles in the leaf
        uint32_t frame = kNoTriangle; // index into frames_, or kNoTriangle where the node has none
    };
    //! A box in the frame of a node's mean normal, for nodes of at most kFrameTriangles
    //! triangles: on a finely tessellated sheet a small node's axis-aligned box is about as thick
    //! as it is wide, its patch nearly flat, and a query at distance d above the sheet reached
    //! the boxes of every patch within about sqrt(d * size) beside its foot. Used only to pass
    //! nodes over (a lower bound on the distance to each of their triangles), never to order
    //! them, so that every query meets the same triangles in the same order as without.
    struct Frame {
        glm::dvec3 axis[3];
        double lo[3], hi[3];
    };
    std::vector<Frame> frames_;
    //! Squared distance from \p p to frame \p f's box (<= the distance to its triangles).
    double frame_distance2(uint32_t f, const glm::dvec3& p) const;
    const Mesh& mesh_;
    std::vector<Node> nodes_;
    std::vector<uint32_t> order_;     // triangle ids, leaf by leaf
    std::vector<glm::dvec3> corners_; // three per slot of order_, copied for locality
    //! Per slot: the unit normal, the plane's offset along it and how far the triangle may
    //! stray from that plane by rounding (all zero for a degenerate triangle). The distance
    //! to the plane bounds the distance to the triangle from below: a triangle whose plane is
    //! out of reach is passed over without its closest point.
    struct Plane {
        glm::dvec3 normal;
        double offset, slack;
    };
    std::vector<Plane> planes_;
    //! Per slot: the centroid and the radius of a disc in the plane that holds the triangle.
    //! Past the plane test, most triangles a query reaches are beside it, not above it (a
    //! finely tessellated sheet: 17 closest points a query, 2.6 of them within its radius).
    struct Disc {
        glm::dvec3 centre;
        double radius;
    };
    std::vector<Disc> discs_;
    //! Per slot: the unit normals in its plane of the triangle's three edges, outward, and the
    //! edges' offsets along them from the disc's centre (all zero where the plane is not
    //! trusted). A point beside a large triangle (coarse CAD faces: 72 % of the closest points
    //! a check query computed on the sample part were beyond its radius) is at least as far
    //! from it as past the farthest edge line.
    struct Edges {
        glm::dvec3 normal[3];
        double offset[3];
    };
    std::vector<Edges> edges_;
};

} // namespace meshoffset
