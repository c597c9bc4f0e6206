#version 450
// The surfel prefilter's visibility rule (render/surfel_prefilter.cpp, surfel_rule.h) for one
// view: one invocation per listed point; a tested point is accepted unless another sheet with a
// listed point within the surfel radius of its image position meets the line p + t dir inside
// its extent at t > eps. In double, with the same expressions as sheet_in_front(), so that the
// argument's margins (kGrow, eps below the slack) hold as they do on the CPU.
layout(local_size_x = 64) in;

// One band of cell rows of one view (render/surfel_vulkan.cpp): its queries' points, and the
// entries of its rows and the rows around them.
layout(std430, set = 0, binding = 0) readonly buffer Position { dvec4 position[]; }; // per query
// Four per sheet: (o, kind), (e1, nb_begin), (e2, nb_end), (n, known): surfel_rule.h SheetGeometry.
layout(std430, set = 0, binding = 1) readonly buffer Sheets { dvec4 geo[]; };
layout(std430, set = 0, binding = 2) readonly buffer Neighbours { dvec4 nb[]; };
layout(std430, set = 0, binding = 3) readonly buffer Image { dvec2 ab[]; };       // entries in cell order
layout(std430, set = 0, binding = 4) readonly buffer Meta { uvec4 meta[]; };      // sheet, judged << 31, cell x, y
layout(std430, set = 0, binding = 5) readonly buffer Start { uint start[]; };
layout(std430, set = 0, binding = 6) writeonly buffer Accept { uint accept[]; };   // per query

layout(push_constant) uniform Push {
    dvec4 dir;
    double d, eps, radius;
    uint first, count; // queries: entries first .. first + count
    int W, H;
} pc;

const double kGrow = 1e-9;
const uint kTested = 0x80000000u;

// surfel_rule.h exit_root(): the larger root of a t^2 + 2 b t + c, near-tangent lines touching.
double exit_root(double a, double b, double c, double ar2)
{
    double disc = b * b - a * c;
    if (disc < -1e-9 * ar2) return -1e300;
    double q = sqrt(max(disc, 0.0));
    return b <= 0.0 ? (q - b) / a : c / (-b - q);
}

bool in_front(uint s, dvec3 p)
{
    dvec4 g0 = geo[4u * s], g1 = geo[4u * s + 1u], g2 = geo[4u * s + 2u], g3 = geo[4u * s + 3u];
    if (g3.w == 0.0) return true;
    dvec3 o = g0.xyz, e1 = g1.xyz, e2 = g2.xyz, n = g3.xyz, dir = pc.dir.xyz;
    double d = pc.d;
    int kind = int(g0.w);
    if (kind == 0) { // plane
        double nd = dot(n, dir), h = dot(n, o) + d - dot(n, p);
        if (nd < 1e-12) return nd > -1e-12 && abs(h) < kGrow * d;
        double t = h / nd;
        if (!(t > pc.eps)) return false;
        dvec3 r = p + t * dir - d * n - o, c = cross(e1, e2);
        double cc = dot(c, c);
        double l1 = dot(cross(r, e2), c) / cc, l2 = dot(cross(e1, r), c) / cc;
        return l1 >= -kGrow && l2 >= -kGrow && 1.0 - l1 - l2 >= -kGrow;
    }
    if (kind == 1) { // cylinder: e2, n hold the two faces' directions from the edge
        double ll = dot(e1, e1);
        dvec3 r0 = p - o;
        dvec3 pr = r0 - dot(r0, e1) / ll * e1, pd = dir - dot(dir, e1) / ll * e1;
        double a = dot(pd, pd), b = dot(pr, pd), c = dot(pr, pr) - d * d;
        double t;
        if (a < 1e-12) {
            if (abs(sqrt(max(0.0, c + d * d)) - d) > kGrow * d) return false;
            t = max(-dot(r0, dir), dot(e1 - r0, dir));
        } else {
            t = exit_root(a, b, c, a * d * d);
        }
        if (!(t > pc.eps)) return false;
        dvec3 r = r0 + t * dir;
        double s = dot(r, e1) / ll;
        if (s < -kGrow || s > 1.0 + kGrow) return false;
        dvec3 m = r - s * e1;
        return dot(m, e2) <= kGrow * d * length(e2) && dot(m, n) <= kGrow * d * length(n);
    }
    // sphere
    dvec3 r0 = p - o;
    double t = exit_root(1.0, dot(r0, dir), dot(r0, r0) - d * d, d * d);
    if (!(t > pc.eps)) return false;
    dvec3 m = r0 + t * dir;
    for (uint k = uint(g1.w); k < uint(g2.w); ++k) {
        dvec3 w = nb[k].xyz;
        if (dot(m, w) > kGrow * d * length(w)) return false;
    }
    return true;
}

//! Entries of cells x0 .. x1 of row y (contiguous: entries are in cell order).
uint span(int y, int x0, int x1) { return start[uint(y * pc.W + x1 + 1)] - start[uint(y * pc.W + x0)]; }

void main()
{
    uint query = gl_GlobalInvocationID.x;
    if (query >= pc.count) return;
    uint k = pc.first + query;
    uvec4 mk = meta[k];
    if ((mk.y & kTested) == 0u) return;
    dvec2 q = ab[k];
    dvec3 p = position[query].xyz;
    int cx = int(mk.z), cy = int(mk.w);
    int x0 = max(0, cx - 1), x1 = min(pc.W - 1, cx + 1);
    double rr = pc.radius * pc.radius;
    // lavapipe ends a shader's loops after 65535 iterations in all (LP_MAX_TGSI_LOOP_ITERATIONS,
    // shared by every loop) and runs on after them: a scan cut short would accept a point it
    // never finished judging. So the entries looked at are counted, and a point is accepted only
    // when that is all of them; the loops are kept few (one per row of cells, sheets already
    // asked compared as four vectors).
    uvec4 seen[4] = uvec4[4](uvec4(0xffffffffu), uvec4(0xffffffffu), uvec4(0xffffffffu), uvec4(0xffffffffu));
    int y0 = max(0, cy - 1), y1 = min(pc.H - 1, cy + 1);
    uint expected = span(y0, x0, x1); // counted without a loop, which the limit could cut too
    if (y0 + 1 <= y1) expected += span(y0 + 1, x0, x1);
    if (y0 + 2 <= y1) expected += span(y0 + 2, x0, x1);
    uint nseen = 0u, looked = 0u;
    for (int y = y0; y <= y1; ++y) {
        uint j0 = start[uint(y * pc.W + x0)], j1 = start[uint(y * pc.W + x1 + 1)];
        for (uint j = j0; j < j1; ++j) {
            ++looked;
            uint sheet = meta[j].x;
            dvec2 dq = ab[j] - q;
            if (sheet != mk.x && dot(dq, dq) <= rr) {
                uvec4 s4 = uvec4(sheet);
                bool asked = any(equal(seen[0], s4)) || any(equal(seen[1], s4)) || any(equal(seen[2], s4)) ||
                             any(equal(seen[3], s4));
                if (!asked) {
                    if (nseen < 16u) {
                        seen[nseen >> 2u][nseen & 3u] = sheet;
                        ++nseen;
                    }
                    if (in_front(sheet, p)) return;
                }
            }
        }
    }
    if (looked != expected) return;
    accept[query] = 1u;
}
