#pragma once
// Point spacing from the tolerance (DESIGN.md "Facts"): a flat triangle of circumradius rho on a
// surface of radius R deviates by about rho^2 / (2R); convex offset parts have R >= d and a
// Poisson-disk sample of spacing r has triangles of circumradius up to about r, so
// r = sqrt(2 d t), times a safety factor, capped so that the ball fits below d.

namespace meshoffset {

struct SpacingOptions {
    double distance = 0;   // d, world units; > 0
    double tolerance = 0;  // t, world units; > 0
    double resolution = 0; // r override in world units; 0 = from the tolerance
};

struct Spacing {
    double distance = 0;   // d
    double tolerance = 0;  // t
    double final = 0;      // r: Poisson-disk spacing of the cloud that is triangulated
    double dense = 0;      // spacing of the dense sampling (a few times denser than r)
    double ball = 0;       // rho: interior ball radius, r < rho < d
    double trim_slack = 0; // a point is valid iff dist(p, M) >= d - trim_slack
    bool capped = false;   // r was reduced so that rho fits below d
};

//! r = kSpacingSafety * sqrt(2 d t); dense = r / kDenseFactor; rho = kBallOfSpacing * r, and r is
//! reduced where rho would exceed kMaxBallOfDistance * d.
// Measured: Delaunay-like triangles of the decimated cloud reach a circumradius of ~1.36 r (the
// dense cloud leaves gaps up to r + dense/2), so sqrt(2 d t) is scaled by 1/1.36 and a margin.
inline constexpr double kSpacingSafety = 0.68;
inline constexpr double kDenseFactor = 2.0;    // 4x the final density gives decimation material
inline constexpr double kBallOfSpacing = 1.5;  // above the coverage radius of the decimated cloud (~r + dense/2)
inline constexpr double kMaxBallOfDistance = 0.75; // the inner ball must fit into the radius-d parts
inline constexpr double kTrimSlackOfTolerance = 0.01; // accepted points lie within t/100 of O

//! \throw InputError(bad_distance) for non-positive or non-finite d, t or resolution.
Spacing choose_spacing(const SpacingOptions& options);

} // namespace meshoffset
