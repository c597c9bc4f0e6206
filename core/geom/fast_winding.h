#pragma once
// Fast generalized winding number (Barill et al. 2018, order 2): a tree over the triangles
// whose nodes keep their vector area, its centre and its second moment; a node that subtends a
// small angle from the query point counts as a dipole and its first correction, the rest is
// summed exactly. Within 0.03 of a turn (0.019 measured, tests/check_test.cpp) with kFarRatio =
// 2.5: the inside test asks for better than 1/2. (Order 1 needed 3 radii for 0.025, and summed
// 1.45x the exact triangles on cat_01.stl at -2 %: 1384 a query against 957.)

#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "types/mesh.h"

namespace meshoffset {

class FastWinding {
public:
    //! \param mesh read while the tree is built, not kept
    explicit FastWinding(const Mesh& mesh);

    //! The winding number of the mesh at \p q (1 inside a closed outward mesh, 0 outside).
    double operator()(const glm::dvec3& q) const;

    //! Nodes a node must be this many of its radii away to count as a dipole.
    static constexpr double kFarRatio = 2.5;

private:
    //! What the walk reads at every node it meets (a query near the surface opens some 120
    //! inner nodes and 55 leaves for 67 dipoles on a finely tessellated part): the far test,
    //! where the children or the leaf's corners are. The dipole's terms are apart, in Far.
    struct Node {
        glm::dvec3 centre{0}; // area-weighted centroid
        double far = 0;       // kFarRatio times the radius of a ball about centre holding every corner
        uint32_t right = 0;   // inner: the right child (the left one is the next node)
        uint16_t count = 0;   // leaf: its triangles, slots [first, first + count); 0: inner
        uint16_t corners = 0; // leaf: its distinct corners, corner_[corner, corner + corners)
        uint32_t first = 0, corner = 0;
    };
    struct Far {
        glm::dvec3 area{0};                                                   // sum of area-weighted normals
        glm::dvec3 moment[3] = {glm::dvec3(0), glm::dvec3(0), glm::dvec3(0)}; // [i][j]: sum of area normal_i (centroid - centre)_j
        double trace = 0;                                                     // moment[0].x + moment[1].y + moment[2].z
    };
    uint32_t build(const Mesh& mesh, std::vector<uint32_t>& order, const std::vector<glm::dvec3>& centroid, uint32_t first,
                   uint32_t count);

    std::vector<Node> nodes_;
    std::vector<Far> far_;
    //! Per leaf, its distinct corners (a leaf's 8 triangles share some 10 of their 24), so that
    //! each corner's offset and length from the query are computed once; per slot, the three
    //! corners as indices into the leaf's.
    std::vector<glm::dvec3> corner_;
    std::vector<std::array<uint8_t, 3>> tri_;
};

} // namespace meshoffset
