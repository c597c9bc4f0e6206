#include "geom/predicates.h"

#include <cmath>
#include <initializer_list>
#include <limits>

namespace meshoffset {
namespace {

// Shewchuk's o3derrboundA: (7 + 56 eps) eps with eps = 2^-53. A determinant larger than this
// times the permanent has the sign its floating-point value shows.
constexpr double kEps = 1.1102230246251565e-16;
constexpr double kOrient3dBound = (7.0 + 56.0 * kEps) * kEps;

// An expansion: a sum of doubles, non-overlapping, ordered by increasing magnitude, no zeros
// (Shewchuk 1997), in a fixed buffer: orient3d needs at most 192 terms, and the exact path
// is taken often on flat parts of an offset (coplanar triangles), so no allocation.
struct Expansion {
    double v[192];
    int n = 0;
    void push(double x)
    {
        if (x != 0) v[n++] = x;
    }
};

void two_sum(double a, double b, double& x, double& y)
{
    x = a + b;
    const double bv = x - a, av = x - bv;
    y = (a - av) + (b - bv);
}

void two_product(double a, double b, double& x, double& y)
{
    x = a * b;
    y = std::fma(a, b, -x);
}

//! Fast-Expansion-Sum with zero elimination (Shewchuk's Linear-Expansion-Sum would do too):
//! merge by magnitude, then one pass of two_sum.
Expansion add(const Expansion& e, const Expansion& f)
{
    Expansion h;
    if (e.n == 0) return f;
    if (f.n == 0) return e;
    double g[192];
    g[0] = 0; // always overwritten (e.n, f.n > 0); said for the compiler's flow analysis
    int i = 0, j = 0, k = 0;
    while (i < e.n && j < f.n) g[k++] = std::abs(e.v[i]) < std::abs(f.v[j]) ? e.v[i++] : f.v[j++];
    while (i < e.n) g[k++] = e.v[i++];
    while (j < f.n) g[k++] = f.v[j++];
    double q = g[0];
    for (int m = 1; m < k; ++m) {
        double x, y;
        two_sum(q, g[m], x, y);
        h.push(y);
        q = x;
    }
    h.push(q);
    return h;
}

Expansion scale(const Expansion& e, double b)
{
    Expansion h;
    if (e.n == 0 || b == 0) return h;
    double q, lo;
    two_product(e.v[0], b, q, lo);
    h.push(lo);
    for (int i = 1; i < e.n; ++i) {
        double p1, p0, s, t;
        two_product(e.v[i], b, p1, p0);
        two_sum(q, p0, s, t);
        h.push(t);
        two_sum(p1, s, q, t);
        h.push(t);
    }
    h.push(q);
    return h;
}

Expansion mul(const Expansion& e, const Expansion& f)
{
    Expansion h;
    for (int i = 0; i < f.n; ++i) h = add(h, scale(e, f.v[i]));
    return h;
}

Expansion diff(double a, double b)
{
    double x, y;
    two_sum(a, -b, x, y);
    Expansion e;
    e.push(y);
    e.push(x);
    return e;
}

Expansion negate(Expansion e)
{
    for (int i = 0; i < e.n; ++i) e.v[i] = -e.v[i];
    return e;
}

int sign(const Expansion& e) { return e.n == 0 ? 0 : (e.v[e.n - 1] > 0 ? 1 : -1); }

int orient3d_exact(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3& d)
{
    const Expansion adx = diff(a.x, d.x), ady = diff(a.y, d.y), adz = diff(a.z, d.z);
    const Expansion bdx = diff(b.x, d.x), bdy = diff(b.y, d.y), bdz = diff(b.z, d.z);
    const Expansion cdx = diff(c.x, d.x), cdy = diff(c.y, d.y), cdz = diff(c.z, d.z);
    const Expansion m1 = add(mul(bdy, cdz), negate(mul(bdz, cdy)));
    const Expansion m2 = add(mul(bdz, cdx), negate(mul(bdx, cdz)));
    const Expansion m3 = add(mul(bdx, cdy), negate(mul(bdy, cdx)));
    return sign(add(add(mul(adx, m1), mul(ady, m2)), mul(adz, m3)));
}

} // namespace

int orient3d(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const glm::dvec3& d)
{
    const double adx = a.x - d.x, ady = a.y - d.y, adz = a.z - d.z;
    const double bdx = b.x - d.x, bdy = b.y - d.y, bdz = b.z - d.z;
    const double cdx = c.x - d.x, cdy = c.y - d.y, cdz = c.z - d.z;
    const double bc = bdy * cdz - bdz * cdy, ca = bdz * cdx - bdx * cdz, ab = bdx * cdy - bdy * cdx;
    const double det = adx * bc + ady * ca + adz * ab;
    const double permanent = std::abs(adx) * (std::abs(bdy * cdz) + std::abs(bdz * cdy)) +
                             std::abs(ady) * (std::abs(bdz * cdx) + std::abs(bdx * cdz)) +
                             std::abs(adz) * (std::abs(bdx * cdy) + std::abs(bdy * cdx));
    const double bound = kOrient3dBound * permanent;
    if (det > bound) return 1;
    if (det < -bound) return -1;
    // Shared corners (triangles of one mesh) make the determinant exactly zero, and so do
    // points of one axis-aligned sheet (equal coordinates): every product is then zero, unless
    // it underflowed, which differences above 1e-150 rule out.
    if (d == a || d == b || d == c || a == b || b == c || c == a) return 0;
    if (permanent == 0) {
        bool tiny = false;
        for (double x : {adx, ady, adz, bdx, bdy, bdz, cdx, cdy, cdz}) tiny |= x != 0 && std::abs(x) < 1e-150;
        if (!tiny) return 0;
    }
    // Points of one flat sheet of an offset are coplanar to rounding, so the first filter fails
    // often there; the same bound in 64-bit-mantissa arithmetic decides most of those.
    if constexpr (std::numeric_limits<long double>::digits >= 64) {
        using L = long double;
        const L ax = L(a.x) - d.x, ay = L(a.y) - d.y, az = L(a.z) - d.z;
        const L bx = L(b.x) - d.x, by = L(b.y) - d.y, bz = L(b.z) - d.z;
        const L cx = L(c.x) - d.x, cy = L(c.y) - d.y, cz = L(c.z) - d.z;
        const L det_l = ax * (by * cz - bz * cy) + ay * (bz * cx - bx * cz) + az * (bx * cy - by * cx);
        const L eps = std::numeric_limits<long double>::epsilon() / 2;
        const L bound_l = (7 + 56 * eps) * eps * (L(permanent) * (1 + 8 * kEps));
        if (det_l > bound_l) return 1;
        if (det_l < -bound_l) return -1;
    }
    return orient3d_exact(a, b, c, d);
}

} // namespace meshoffset
