#pragma once
// Fast generalized winding number (Barill et al. 2018, order 1): a tree over the triangles
// whose nodes keep their vector area and its centre; a node that subtends a small angle from the
// query point counts as a dipole, the rest is summed exactly. Within 0.04 of a turn (0.025
// measured, tests/check_test.cpp) with kFarRatio = 3: the inside test asks for better than 1/2.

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
    static constexpr double kFarRatio = 3;

private:
    struct Node {
        glm::dvec3 centre{0}, area{0}; // area-weighted centroid; sum of area-weighted normals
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
