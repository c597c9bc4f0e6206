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

struct ClearSheets;

struct ClearSheetOptions {
    double distance = 0; // d, world units; > 0
    double gather = 0;   // the trim's reach beyond d (walls facing each other), world units
    double spacing = 0;  // dense sample spacing, world units; faces sampled finer are not tried
    const std::vector<double>* face_spacing = nullptr; // per face, dense sample spacing
    const std::vector<glm::dvec3>* normals = nullptr;  // unit face normals (face_normals()); required
    //! Triangles wholly on or behind a face's plane never come nearer than d to its sheet and make
    //! no crease on it. Without this flag only those of them with the sheet's part in front of
    //! their own plane do not count (nothing of the part is behind them: what the trim finds);
    //! with it none of them count, though the trim may find a point behind one of them within d
    //! (at a convex edge): only for choosing where to sample coarsely.
    bool ignore_behind = false;
    //! Where given, only the faces with some part clear in it are tried.
    const ClearSheets* within = nullptr;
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
        double scale = 0, inverse = 0; // inverse = 1 / scale
    };
    std::vector<Inset> inset;
    std::vector<uint8_t> some_clear; // per face: 1 where some part is clear
    size_t tried_faces = 0, tests = 0;

    //! Whether \p base, a point of face \p face of \p mesh, lies in a part certified clear.
    bool contains(const Mesh& mesh, uint32_t face, const glm::dvec3& base) const;
    //! The same for the point at barycentric (u, v) of the face (a + u (b - a) + v (c - a)).
    bool contains_uv(uint32_t face, double u, double v) const;
};

//! \param tree the tree of \p mesh
ClearSheets clear_sheets(const Mesh& mesh, const TriangleTree& tree, const ClearSheetOptions& options);

} // namespace meshoffset
