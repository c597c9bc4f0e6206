#pragma once
// Offset sheets (paper §3, DESIGN.md "Facts"): face samples moved by d along the face normal,
// cylinder patches around convex edges over the arc between the two face normals, sphere patches
// at vertices with a convex edge over the cap of their face normals; exact trimming removes what
// lies closer than d.

#include <cstdint>
#include <vector>

#include "cloud/sample_surface.h"
#include "types/clouds.h"
#include "types/mesh.h"
#include "types/topology.h"

namespace meshoffset {

struct SheetOptions {
    double distance = 0; // d, world units; > 0
    double spacing = 0;  // arc-length spacing of patch samples, world units (the dense spacing)
    const std::vector<double>* edge_spacing = nullptr;   // per edge, finer arcs where set
    const std::vector<double>* vertex_spacing = nullptr; // per vertex, finer caps where set
    // A point of an edge or vertex sample within this fraction of the sample's own spacing of
    // one the same sample emitted before it is marked a repeat (SheetResult::repeat); 0 marks none.
    double repeat = 0;
    //! Only the samples first .. last - 1 (the pipeline makes and trims the sheets block by
    //! block, so that the points the trim finds deep are never all held at once).
    size_t first = 0, last = SIZE_MAX;
    //! Where given, each sample's count of points (sheet_counts()), not counted again.
    const std::vector<uint32_t>* counts = nullptr;
};

struct SheetResult {
    OffsetCloud cloud;
    //! One byte per point: 1 where the point repeats one before it (SheetOptions::repeat). The
    //! sheets of a vertex or edge sample on a smooth, finely tessellated part are nearly tangent
    //! there, and their points nearly coincide: a dozen where the decimation keeps one in many.
    //! The whole cloud stays for the surfel prefilter, whose coverage premise is per sheet.
    std::vector<uint8_t> repeat;
    size_t repeats = 0;
    size_t plane_points = 0, cylinder_points = 0, sphere_points = 0;
    size_t convex_edges = 0, convex_vertices = 0;
};

//! The cloud less the points marked in \p drop (and the matching entries of \p mask, when it has
//! one per point), order kept.
void drop_points(OffsetCloud& cloud, const std::vector<uint8_t>& drop, ValidMask& mask);

//! Unit face normals (right-hand rule, outward for a CCW mesh).
//! A fold: the edge's two faces are the same triangle facing opposite ways (where a thickened
//! sheet meets its reversed copy, make_two_sided()). Folds count as convex (a half cylinder).
bool is_fold(const Mesh& mesh, const MeshTopology& topo, const std::vector<glm::dvec3>& normals, uint32_t edge);
//! The direction across a fold away from its faces, in their plane.
glm::dvec3 fold_outward(const Mesh& mesh, const MeshTopology& topo, const std::vector<glm::dvec3>& normals, uint32_t edge);

std::vector<glm::dvec3> face_normals(const Mesh& mesh);

//! The normals of an edge's cylinder: n(phi) = cos(phi) u + sin(phi) w for phi in [0, alpha];
//! n(0) is the normal of the edge's first face, n(alpha) of its second. alpha = 0: no cylinder
//! (a flat or concave edge); 2 pi: a full one (an edge without exactly two faces).
struct Arc {
    glm::dvec3 u{0}, w{0};
    double alpha = 0;
};
std::vector<Arc> edge_arcs(const Mesh& mesh, const MeshTopology& topo, const std::vector<glm::dvec3>& normals);

//! The normals of a vertex's sphere: the cone of half-angle `angle` around `axis` that holds its
//! faces' normals (angle 0: no sphere, the vertex is on no convex edge; full: the whole sphere,
//! where the faces around do not make one fan).
struct Cap {
    glm::dvec3 axis{0}, e1{0}, e2{0};
    double angle = 0;
    bool full = false;
};
std::vector<Cap> vertex_caps(const Mesh& mesh, const MeshTopology& topo, const std::vector<glm::dvec3>& normals,
                             const std::vector<Arc>& arcs);

//! What every block of samples shares: the face normals, edge arcs and vertex caps.
struct SheetGeometry {
    std::vector<glm::dvec3> normals;
    std::vector<Arc> arcs;
    std::vector<Cap> caps;
};
SheetGeometry sheet_geometry(const Mesh& mesh, const MeshTopology& topo);

//! How many points each sample puts on its sheets (before repeats are left out).
std::vector<uint32_t> sheet_counts(const Mesh& mesh, const MeshTopology& topo, const Samples& samples,
                                   const SheetOptions& options, const SheetGeometry& geometry);

//! \param geometry sheet_geometry(mesh, topo), or null to compute it here
SheetResult make_offset_sheets(const Mesh& mesh, const MeshTopology& topo, const Samples& samples,
                               const SheetOptions& options, const SheetGeometry* geometry = nullptr);

//! True where the dihedral angle at the edge is convex seen from outside (the two face normals
//! diverge). Flat edges (to kFlatSine) are not convex.
std::vector<uint8_t> convex_edges(const Mesh& mesh, const MeshTopology& topo, const std::vector<glm::dvec3>& normals);

//! Sine of the dihedral deviation below which an edge counts as flat.
inline constexpr double kFlatSine = 1e-9;

} // namespace meshoffset
