#pragma once
// Point clouds flowing between the stages, as struct-of-arrays.

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

namespace meshoffset {

enum class SheetKind : uint8_t {
    plane = 0,    // a face moved by d along its normal; entity = face
    cylinder = 1, // around a convex edge; entity = edge (MeshTopology numbering)
    sphere = 2,   // around a convex vertex; entity = vertex
};

struct SheetRef {
    SheetKind kind = SheetKind::plane;
    uint32_t entity = 0;
};

//! Points on the untrimmed offset sheets.
//! Invariants: all arrays have size(); position[i] == base[i] + d * normal[i] where base[i] is
//! the point's foot on its source entity and normal[i] the unit outward sheet normal.
struct OffsetCloud {
    std::vector<glm::dvec3> position;
    std::vector<glm::dvec3> base;
    std::vector<glm::dvec3> normal;
    std::vector<SheetRef> sheet;

    size_t size() const { return position.size(); }
    void push(const glm::dvec3& b, const glm::dvec3& n, double d, SheetRef s)
    {
        base.push_back(b);
        normal.push_back(n);
        position.push_back(b + d * n);
        sheet.push_back(s);
    }
};

//! One byte per point (not vector<bool>) so that threads may write distinct entries.
using ValidMask = std::vector<uint8_t>;

//! Points on the trim boundary (the concave creases of the offset).
struct TrimPoints {
    std::vector<glm::dvec3> position;
    std::vector<SheetRef> sheet; // the sheet the point was searched along
    // Optional, one per point when set: sum and count of the sheet directions meeting there
    // (meeting_normals at radius d + gather), so the normal stage need not find them again.
    std::vector<glm::dvec3> meet_sum;
    std::vector<uint8_t> meet_count;
    // Optional, one per point when set: TriangleTree::behind_within(point, d + gather), found
    // by the same walk.
    std::vector<uint8_t> behind;
    //! The sheets meeting at a point as the walk that found it valid met them (meeting_normals
    //! at radius d + gather): the first triangle of each direction where there are one or two
    //! (count 1 or 2; 0 where not known), and whether the point is behind a triangle within it.
    struct Met {
        uint32_t triangle[2];
        uint8_t count = 0, behind = 0;
    };
    // Optional, one per point when set (the crease search's, for the corner search).
    std::vector<Met> met;
    size_t size() const { return position.size(); }
};

//! The cloud the triangulation takes: valid sheet points plus crease points, with normals.
//! Invariants: arrays have size(); normals are unit and point out of the offset solid.
struct OrientedCloud {
    std::vector<glm::dvec3> position;
    std::vector<glm::dvec3> normal;
    std::vector<uint8_t> is_crease; // 0 sheet point, 1 crease point, 2 corner (three sheets meet)
    std::vector<double> spacing;    // Poisson-disk spacing wanted around the point, world units
    size_t size() const { return position.size(); }
    void reserve(size_t n)
    {
        position.reserve(n), normal.reserve(n), is_crease.reserve(n), spacing.reserve(n);
    }
    void push(const glm::dvec3& p, const glm::dvec3& n, uint8_t crease, double r)
    {
        position.push_back(p);
        normal.push_back(n);
        is_crease.push_back(crease);
        spacing.push_back(r);
    }
};

} // namespace meshoffset
