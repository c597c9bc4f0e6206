#pragma once
// Test shapes as code: closed, outward-oriented meshes with known geometry and topology.
// Blocky shapes are unions of grid cells, so concave edges and corners are exact.

#include <string>
#include <vector>

#include "types/mesh.h"

namespace meshoffset::shapes {

Mesh cube(double edge = 1.0);                 // [0, edge]^3
Mesh box(glm::dvec3 lo, glm::dvec3 hi);
Mesh box_with_hole();                         // 1 x 1 x 0.4 frame, 0.4 x 0.4 through hole: genus 1
Mesh l_block();                               // one concave edge along y at x = z = 0.5
Mesh staircase();                             // 3 steps each way: concave edges and corners
Mesh slot_block(double width);                // 0.4 + width + 0.4 wide, slot 0.5 deep, 1 long
Mesh two_cubes(double gap);                   // unit cubes side by side along x, `gap` apart
Mesh box_with_cavity();                       // unit cube with a centred 1/3-size cavity
Mesh cylinder(int segments = 48, double radius = 0.5, double height = 1.0);
Mesh icosphere(int subdivisions = 3, double radius = 0.5);
Mesh torus(double major = 0.5, double minor = 0.2, int nu = 48, int nv = 24);
//! Ring of outer radius `outer`, inner (concave) radius `inner`, height h, n segments, axis z.
Mesh washer(double outer = 0.5, double inner = 0.2, double height = 0.3, int segments = 64);
//! Tube of radius `tube` around the (p, q) torus knot on the torus of radii 0.5 and 0.2.
Mesh torus_knot(int p = 2, int q = 3, double tube = 0.06, int nu = 192, int nv = 16);
//! Stand-in for a finely tessellated real part (a golf ball): a geodesic sphere of radius 0.5
//! with 20 frequency^2 faces whose vertices inside `dimples` spherical caps (Fibonacci centres)
//! are pushed down onto the dimple spheres: slightly concave edges everywhere, sharper at rims.
Mesh golf_ball(int dimples = 2000, int frequency = 55);
Mesh cube_fans(int k = 16);                   // unit cube, each face a fan of long thin triangles
Mesh cube_nonuniform();                       // unit cube, triangle sizes over three decades

//! Grid solid: the union of occupied cells of the grid with node coordinates xs, ys, zs.
//! occupied has size (nx-1)*(ny-1)*(nz-1), index i + (nx-1)*(j + (ny-1)*k).
Mesh grid_solid(const std::vector<double>& xs, const std::vector<double>& ys, const std::vector<double>& zs,
                const std::vector<char>& occupied);

//! Names accepted by by_name(), e.g. for `meshoffset shape NAME OUT`.
std::vector<std::string> names();
//! \throw InputError(usage) for an unknown name.
Mesh by_name(const std::string& name);

} // namespace meshoffset::shapes
