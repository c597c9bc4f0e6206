#pragma once
// Dense sampling of the input surface. Paper §3.1: quasi-random points inside each triangle,
// count proportional to area, plus samples along every edge and at every vertex, so that regions
// of slivers and tiny triangles are as dense as the rest.

#include <cstdint>
#include <vector>

#include "cloud/clear_sheets.h"
#include "types/mesh.h"
#include "types/topology.h"

namespace meshoffset {

enum class FeatureKind : uint8_t { face, edge, vertex };

struct FeatureRef {
    FeatureKind kind = FeatureKind::face;
    uint32_t entity = 0; // face, edge (MeshTopology numbering) or vertex index
};

//! Invariant: position and feature have the same length; position lies on its feature.
struct Samples {
    std::vector<glm::dvec3> position;
    std::vector<FeatureRef> feature;
    size_t size() const { return position.size(); }
};

struct SampleOptions {
    double spacing = 0; // mean distance between neighbouring samples, world units; > 0
    const std::vector<double>* face_spacing = nullptr; // per face, overrides spacing (<= it)
    const std::vector<double>* edge_spacing = nullptr; // per edge, a further bound on edges
    //! Where given, the parts of faces it certifies clear are sampled at clear_coarsening
    //! times the face's spacing instead (their own R2 sequence), the rest as before.
    const ClearSheets* clear = nullptr;
    double clear_coarsening = 1;
    uint64_t seed = 1;  // offsets the R2 sequence per face; same seed -> same samples
};

//! \throw InputError if spacing <= 0 or the sample count would exceed kMaxSamples.
Samples sample_surface(const Mesh& mesh, const MeshTopology& topo, const SampleOptions& options);

//! Above this a run would need tens of GiB; the user should raise the tolerance instead.
inline constexpr double kMaxSamples = 2e8;

} // namespace meshoffset
