#pragma once
// atan2 as a polynomial: where many angles are summed and only the whole turns or the side of a
// threshold count (a fan's wedges, a winding number's solid angles), libm's atan2 was the
// largest single cost (cat_01.stl at -2 %: 15 % of the run in the winding numbers' atan2).

#include <algorithm>
#include <cmath>

namespace meshoffset {

//! atan2(y, x) within 1e-5 (a polynomial in the octant's tangent; 1.7e-6 measured); 0 at the origin.
inline double fast_angle(double y, double x)
{
    const double ax = std::abs(x), ay = std::abs(y), big = std::max(ax, ay);
    if (!(big > 0)) return 0;
    const double z = std::min(ax, ay) / big, z2 = z * z;
    double a = z * (0.99997726 + z2 * (-0.33262347 + z2 * (0.19354346 + z2 * (-0.11643287 + z2 * (0.05265332 - 0.01172120 * z2)))));
    if (ay > ax) a = 1.5707963267948966 - a;
    if (x < 0) a = 3.141592653589793 - a;
    return y < 0 ? -a : a;
}

} // namespace meshoffset
