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
            double disc = b * b - a * c;
            if (disc < 0.0) return false;
            t = (-b + sqrt(disc)) / a;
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
    double b = dot(r0, dir), c = dot(r0, r0) - d * d, disc = b * b - c;
    if (disc < 0.0) return false;
    double t = -b + sqrt(disc);
    if (!(t > pc.eps)) return false;
    dvec3 m = r0 + t * dir;
    for (uint k = uint(g1.w); k < uint(g2.w); ++k) {
        dvec3 w = nb[k].xyz;
        if (dot(m, w) > kGrow * d * length(w)) return false;
    }
    return true;
}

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
    double rr = pc.radius * pc.radius;
    // Sheets already asked. Unused slots hold ~0 and every slot is compared: with a loop bounded
    // by the fill count, an earlier form of this shader skipped candidates on lavapipe (2 false
    // positives on the sample part); not reproduced since, cause not found.
    uint seen[16];
    for (uint s = 0u; s < 16u; ++s) seen[s] = 0xffffffffu;
    uint nseen = 0u;
    for (int y = max(0, cy - 1); y <= min(pc.H - 1, cy + 1); ++y)
        for (int x = max(0, cx - 1); x <= min(pc.W - 1, cx + 1); ++x) {
            uint c = uint(y * pc.W + x);
            for (uint j = start[c]; j < start[c + 1u]; ++j) {
                uint sheet = meta[j].x;
                if (sheet == mk.x) continue;
                dvec2 dq = ab[j] - q;
                if (dot(dq, dq) > rr) continue;
                bool asked = false;
                for (uint s = 0u; s < 16u; ++s) asked = asked || seen[s] == sheet;
                if (asked) continue;
                if (nseen < 16u) {
                    seen[nseen] = sheet;
                    ++nseen;
                }
                if (in_front(sheet, p)) return;
            }
        }
    accept[query] = 1u;
}
