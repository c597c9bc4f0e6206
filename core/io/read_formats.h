#pragma once
// Bytes of an STL, OBJ, PLY or OFF file -> Mesh. Our own readers, not OpenMesh's: these take
// what the formats allow (comments and blank lines where OFF and OBJ allow them, per-vertex and
// per-face extras of any type, PLY in ASCII and both endiannesses with any extra element, OBJ
// `v/vt/vn` faces and negative indices, binary STL whose header begins with "solid"), never
// allocate more than the bytes can hold, and say what is wrong ("header says 1000000 triangles,
// the file holds 1 (truncated)"). They are the fuzzed surface (fuzz/).

#include <string>
#include <string_view>

#include "types/mesh.h"

namespace meshoffset {

//! Larger coordinates are refused: squared distances of such points overflow doubles.
inline constexpr double kMaxCoordinate = 1e150;

//! Parse \p bytes as \p format ("stl", "obj", "ply", "off"). Polygons are fan-triangulated;
//! faces with fewer than three corners are skipped. Vertices are returned as the file lists
//! them (STL: three per triangle, unshared).
//! \param name  the file's name, prefixed to every message.
//! \throw InputError input_corrupt (malformed, truncated, no triangles, index out of range,
//!        unknown format) or input_nonfinite (NaN or Inf coordinates, or beyond kMaxCoordinate).
Mesh parse_mesh(std::string_view bytes, std::string_view format, const std::string& name);

} // namespace meshoffset
