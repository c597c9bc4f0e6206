#pragma once
// Shared angular rule for where offset sheets meet.

namespace meshoffset {

//! Sheet directions closer than this are one sheet; a crease is sharper than it. A coplanar
//! neighbour of the closest triangle, reached within the gather distance g, fakes a direction
//! up to sqrt(2 g / d) away: 2 degrees is above that for g = 4e-3 t and t <= 0.1 d, and a real
//! crease that shallow costs at most r * 0.035 / 4 of accuracy.
inline constexpr double kMinCreaseAngle = 2.0 * 3.14159265358979323846 / 180;

} // namespace meshoffset
