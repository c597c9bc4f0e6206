#pragma once
// Face sheets certified clear (issue 16, "exact trim at memory speed"): the parts of a face's
// offset plane that no other triangle comes within d + gather of. Every sheet point there is
// what the exact trim would find it, valid (its own face at d, nothing else within the trim's
// radii, so no wall faces it and nothing is behind it), and skips the trim. Each tried face is
// split into four like triangles, recursively, where the test fails. A part touching the face's
// boundary would never pass (its neighbours reach its sheet at distance d there): the part tried
// is the face less a thin band along its edges, whose points the trim takes, as it takes those
// of the leaves a trim boundary crosses.

#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "index/triangle_tree.h"
#include "types/mesh.h"

namespace meshoffset {

struct ClearSheetOptions {
    double distance = 0; // d, world units; > 0
    double gather = 0;   // the trim's reach beyond d (walls facing each other), world units
    double spacing = 0;  // dense sample spacing, world units, where face_spacing is not given
    const std::vector<double>* face_spacing = nullptr; // per face, dense sample spacing
    const std::vector<glm::dvec3>* normals = nullptr;  // unit face normals (face_normals()); required
};

struct ClearSheets {
    static constexpr uint32_t kNone = 0xffffffffu;
    std::vector<uint32_t> root;  // per face: kNone (not tried), or its node in nodes
    //! Per node: kNotClear, kClear, or the first of its four children (corner 0, 1, 2, middle).
    std::vector<uint32_t> nodes;
    static constexpr uint32_t kNotClear = 0, kClear = 1;
    //! Per face: the part tried, the face scaled by \p scale about \p centre (barycentric u, v).
    struct Inset {
        glm::dvec2 centre{0};
        double scale = 0;
    };
    std::vector<Inset> inset;
    size_t tried_faces = 0, tests = 0;

    //! Whether \p base, a point of face \p face of \p mesh, lies in a part certified clear.
    bool contains(const Mesh& mesh, uint32_t face, const glm::dvec3& base) const;
};

//! \param tree the tree of \p mesh
ClearSheets clear_sheets(const Mesh& mesh, const TriangleTree& tree, const ClearSheetOptions& options);

} // namespace meshoffset
