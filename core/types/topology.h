#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "types/mesh.h"

namespace meshoffset {



//! Edge/face/vertex adjacency of a Mesh.
//! Invariants: edges are unique undirected (v[0] < v[1]); face_edges[f][i] is the edge from
//! triangles[f][i] to triangles[f][(i+1)%3]; an edge used by more than two faces keeps its first
//! two in `faces` and its true count in `face_count`.
struct MeshTopology {
    struct Edge {
        std::array<uint32_t, 2> v{kNone, kNone};
        std::array<uint32_t, 2> faces{kNone, kNone};
        uint32_t face_count = 0;
    };
    std::vector<Edge> edges;
    std::vector<std::array<uint32_t, 3>> face_edges;
    // Faces around each vertex, CSR: faces of v are vertex_faces[vertex_offsets[v] .. [v+1]).
    std::vector<uint32_t> vertex_offsets;
    std::vector<uint32_t> vertex_faces;

    bool is_boundary(uint32_t e) const { return edges[e].face_count == 1; }
    bool is_manifold_edge(uint32_t e) const { return edges[e].face_count == 2; }
};

//! Build adjacency. Triangles with a repeated index are skipped for edges.
MeshTopology build_topology(const Mesh& mesh);

//! The faces around each vertex alone (no edges: a fraction of build_topology's work), CSR in
//! face order: faces of v are faces[offsets[v] .. offsets[v + 1]), a face with a repeated
//! index listed once.
struct VertexFaces {
    std::vector<uint32_t> offsets, faces;
};
VertexFaces vertex_faces(const Mesh& mesh);

//! The faces around \p v (slots vf.offsets[v] .. vf.offsets[v + 1]) in the plain case: each
//! holds v once, and along every edge at v exactly one of them leaves v and one enters it, so
//! that they join into fans across those edges alone. Then \p next[k] is the slot of the face
//! entering v along the edge on which face k leaves it, and \p corner[k] is v's place in face k;
//! false otherwise, or with more than kPlainFan faces (the general reading decides).
constexpr uint32_t kPlainFan = 32;
bool plain_fan(const Mesh& mesh, const VertexFaces& vf, uint32_t v, uint32_t* next, uint8_t* corner);

//! Vertices whose faces do not form one fan, or that end an edge without exactly two faces:
//! their neighbourhood is no disk, and they get whole spheres (offset_sheets).
std::vector<uint8_t> generous_vertices(const Mesh& mesh, const MeshTopology& topo);

//! What validate_mesh() counts of a mesh's surface, and only that, from the faces around each
//! vertex: no table of every edge (validate_mesh was two thirds of the offset's hole-patching
//! stage). Each count as validate_mesh has it.
struct SurfaceCounts {
    size_t boundary_edges = 0;       // edges with one half-edge
    size_t nonmanifold_edges = 0;    // edges with more than two
    size_t nonmanifold_vertices = 0; // faces around the vertex in more than one fan (joined across two-face edges)
    size_t components = 0;           // edge-connected
};
SurfaceCounts surface_counts(const Mesh& mesh);

//! Vertex-connected components: an id per triangle, 0..count-1 in order of first triangle.
std::vector<uint32_t> face_components(const Mesh& mesh, size_t& count);

} // namespace meshoffset
