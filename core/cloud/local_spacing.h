#pragma once
// Local spacing where the offset bends tighter than d. A concave region of the input with
// curvature radius R just above d offsets to radius R - d (offset-cloud issue §1): there the
// spacing must follow sqrt(2 (R - d) t), or the accuracy promise breaks. Measured on a washer
// with a 64-gon hole: R - d = d/5 gave 2.7 t at the global spacing, R - d = d/20 gave 15 t.
//
// For a tessellated surface the curvature sits at its edges: across a concave edge with turning
// angle theta between faces of width w (their heights over the edge), R ~ w / theta. Likewise a
// chain of convex edges that bends towards its cylinders' normals (the rim of a hole) sweeps
// cylinders that meet on the inside of the bend, at radius about R - d with R ~ length / turn.

#include <vector>

#include "types/clouds.h"
#include "types/mesh.h"
#include "types/topology.h"

namespace meshoffset {

struct LocalSpacingOptions {
    double distance = 0;   // d, world units
    double tolerance = 0;  // t, world units
    double spacing = 0;    // r, the global spacing, world units
    double min_fraction = 0.125; // no face gets a spacing below this fraction of r (cost bound)
};

struct LocalSpacingResult {
    std::vector<double> face;   // spacing of each face's offset sheet, world units, <= r
    std::vector<double> edge;   // of each convex edge's cylinder sheet (r elsewhere)
    std::vector<double> vertex; // of each vertex's sphere sheet (always r: spheres have radius d)
    size_t refined_faces = 0;
    double finest = 0;
};

LocalSpacingResult local_spacing(const Mesh& mesh, const MeshTopology& topo, const LocalSpacingOptions& options);

//! The spacing of sheet \p s from the arrays above (LocalSpacingResult's face, edge, vertex),
//! or \p otherwise where its array is not given.
inline double sheet_spacing(const SheetRef& s, const std::vector<double>* face, const std::vector<double>* edge,
                            const std::vector<double>* vertex, double otherwise)
{
    const std::vector<double>* v = s.kind == SheetKind::plane ? face : s.kind == SheetKind::cylinder ? edge : vertex;
    return v ? (*v)[s.entity] : otherwise;
}

} // namespace meshoffset
