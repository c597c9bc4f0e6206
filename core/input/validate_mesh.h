#pragma once
// Validation report of an input mesh (foundation issue §4): everything the offset needs to
// know before it starts, and what `meshoffset info` prints.

#include <cstddef>
#include <string>

#include "types/mesh.h"

namespace meshoffset {

struct MeshReport {
    size_t vertices = 0;          // referenced by at least one triangle
    size_t unreferenced_vertices = 0;
    size_t faces = 0;
    size_t edges = 0;
    Box box;
    size_t boundary_edges = 0;
    size_t nonmanifold_edges = 0;   // used by more than two faces
    size_t nonmanifold_vertices = 0;// faces around the vertex form more than one fan
    size_t inconsistent_edges = 0;  // two faces traverse the edge in the same direction
    size_t degenerate_faces = 0;    // area <= kDegenerateArea * diagonal^2, or repeated index
    size_t nonfinite_vertices = 0;
    size_t components = 0;          // face-connected
    long euler = 0;                 // V - E + F
    long genus = -1;                // sum over components, when closed and orientable; else -1
    double area = 0;
    double signed_volume = 0;       // > 0 when outward oriented

    bool closed() const { return boundary_edges == 0; }
    bool manifold() const { return nonmanifold_edges == 0 && nonmanifold_vertices == 0; }
    bool oriented() const { return inconsistent_edges == 0; }
};

//! Relative area below which a face counts as degenerate (its normal is then noise).
inline constexpr double kDegenerateArea = 1e-14;

MeshReport validate_mesh(const Mesh& mesh);

//! Human-readable multi-line report.
std::string format_report(const MeshReport& r);
//! JSON object.
std::string report_json(const MeshReport& r);

//! Throws InputError (non-finite or topology code) unless the mesh is a closed, 2-manifold,
//! consistently oriented surface without degenerate faces. The message names the counts.
void require_closed_manifold(const MeshReport& r);

//! The same for an open sheet (meshoffset thicken): a consistently oriented 2-manifold that has
//! a boundary.
void require_sheet(const MeshReport& r);

} // namespace meshoffset
