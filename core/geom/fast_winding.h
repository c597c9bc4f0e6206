#pragma once
// Fast generalized winding number (Barill et al. 2018, order 2): a tree over the triangles
// whose nodes keep their vector area, its centre and its second moment; a node that subtends a
// small angle from the query point counts as a dipole and its first correction, the rest is
// summed exactly. Within 0.03 of a turn (0.019 measured, tests/check_test.cpp) with kFarRatio =
// 2.5: the inside test asks for better than 1/2. (Order 1 needed 3 radii for 0.025, and summed
// 1.45x the exact triangles on cat_01.stl at -2 %: 1384 a query against 957.)

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "types/mesh.h"

namespace meshoffset {

class FastWinding {
public:
    //! \param mesh kept by reference; must outlive this
    explicit FastWinding(const Mesh& mesh);

    //! The winding number of the mesh at \p q (1 inside a closed outward mesh, 0 outside).
    double operator()(const glm::dvec3& q) const;

    //! Nodes a node must be this many of its radii away to count as a dipole.
    static constexpr double kFarRatio = 2.5;

private:
    struct Node {
        glm::dvec3 centre{0}, area{0}; // area-weighted centroid; sum of area-weighted normals
        glm::dvec3 moment[3] = {glm::dvec3(0), glm::dvec3(0), glm::dvec3(0)}; // [i][j]: sum of area normal_i (centroid - centre)_j
        double radius = 0;             // of a ball about centre holding every corner
        uint32_t first = 0, count = 0; // triangles order_[first, first + count) (leaf)
        uint32_t left = 0, right = 0;  // children (inner node: count == 0)
    };
    uint32_t build(uint32_t first, uint32_t count);

    const Mesh& mesh_;
    std::vector<uint32_t> order_;
    std::vector<glm::dvec3> centroid_;
    std::vector<Node> nodes_;
};

} // namespace meshoffset
