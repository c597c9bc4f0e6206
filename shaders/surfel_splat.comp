#version 450
// The surfel prefilter's visibility rule (render/surfel_prefilter.cpp) on one tile of one view,
// in four passes over the tile's discs, each pass one dispatch:
//   0: best1[px]  = max depth bound of any disc
//   1: sheet1[px] = smallest sheet id among the discs reaching best1 (ties keep a defined sheet)
//   2: best2[px]  = max depth bound of discs of sheets other than sheet1
//   3: a tested point is accepted when its depth >= (bound of the sheets other than its own) - eps
// If pass 1 ever found no disc equal to best1 (sheet1 stays ~0), pass 2 takes every sheet and
// best2 = best1: the result can only lose recall, never accept more.
// Depth bounds are stored as order-preserving uint keys, so atomicMax/atomicMin on 32-bit
// storage buffers is all that is needed (no int64 or float atomics), and the result does not
// depend on the order the invocations ran.
layout(local_size_x = 64) in;

// Two geometry arrays rather than one of pairs: lavapipe caps a storage buffer at 128 MiB.
layout(std430, set = 0, binding = 0) readonly buffer Geometry0 { vec4 geo0[]; };
layout(std430, set = 0, binding = 1) readonly buffer Geometry1 { vec4 geo1[]; };
layout(std430, set = 0, binding = 2) readonly buffer Meta { ivec4 meta[]; }; // pixel x, pixel y, sheet, tested
layout(std430, set = 0, binding = 3) readonly buffer List { uint list[]; };  // the tile's discs
layout(std430, set = 0, binding = 4) buffer Best1 { uint best1[]; };
layout(std430, set = 0, binding = 5) buffer Sheet1 { uint sheet1[]; };
layout(std430, set = 0, binding = 6) buffer Best2 { uint best2[]; };
layout(std430, set = 0, binding = 7) buffer Accept { uint accept[]; };
// Each sheet's extent as kClipEdges half-planes in global pixel coordinates (surfel_rule.h);
// unused edges are (0, 0, 1). Pixel centres are exact in float (< 2^16), the test's rounding
// stays below 0.01 px, inside the 0.05 px the extents were grown by beyond the half diagonal.
const uint kClipEdges = 10u;
layout(std430, set = 0, binding = 8) readonly buffer Clip { vec4 clip[]; };

layout(push_constant) uniform Push {
    uint pass;
    uint count; // entries in list
    int ox, oy; // tile origin, pixels
    int tw, th; // tile size, pixels
    float reach; // disc footprint radius, pixels
    float eps;   // eps_depth less the float rounding margin (see surfel_vulkan.cpp)
} pc;

uint key_of(float f)
{
    uint u = floatBitsToUint(f);
    return (u & 0x80000000u) != 0u ? ~u : (u | 0x80000000u);
}

float float_of(uint k) { return uintBitsToFloat((k & 0x80000000u) != 0u ? (k & 0x7fffffffu) : ~k); }

void main()
{
    if (gl_GlobalInvocationID.x >= pc.count) return;
    uint i = list[gl_GlobalInvocationID.x];
    // geo0: fractional pixel position (a, b) within the pixel meta.xy, depth s0, ga;
    // geo1: gb, slope bound, highest depth of the disc.
    vec4 g0 = geo0[i], g1 = geo1[i];
    ivec4 m = meta[i];
    int cx = m.x - pc.ox, cy = m.y - pc.oy;
    uint sheet = uint(m.z);

    if (pc.pass == 3u) {
        if (m.w == 0 || cx < 0 || cy < 0 || cx >= pc.tw || cy >= pc.th) return;
        uint px = uint(cy * pc.tw + cx);
        uint front = sheet1[px] != sheet ? best1[px] : best2[px];
        if (front == 0u || g0.z >= float_of(front) - pc.eps) accept[i] = 1u;
        return;
    }

    int r = int(ceil(pc.reach)) + 1;
    int x0 = max(cx - r, 0), x1 = min(cx + r, pc.tw - 1);
    int y0 = max(cy - r, 0), y1 = min(cy + r, pc.th - 1);
    float rr = pc.reach * pc.reach;
    vec4 h[kClipEdges];
    uint edges = 0u;
    for (uint e = 0u; e < kClipEdges; ++e) {
        vec4 v = clip[sheet * kClipEdges + e];
        if (v.x != 0.0 || v.y != 0.0) h[edges++] = v;
    }
    for (int y = y0; y <= y1; ++y) {
        float db = float(y - cy) + 0.5 - g0.y;
        for (int x = x0; x <= x1; ++x) {
            float da = float(x - cx) + 0.5 - g0.x;
            if (da * da + db * db > rr) continue;
            vec2 c = vec2(float(x + pc.ox) + 0.5, float(y + pc.oy) + 0.5);
            bool inside = true;
            for (uint e = 0u; e < edges; ++e)
                if (h[e].x * c.x + h[e].y * c.y + h[e].z < 0.0) inside = false;
            if (!inside) continue;
            precise float bound = min(g0.z + g0.w * da + g1.x * db + g1.y, g1.z);
            uint k = key_of(bound);
            uint px = uint(y * pc.tw + x);
            if (pc.pass == 0u) {
                atomicMax(best1[px], k);
            } else if (pc.pass == 1u) {
                if (k == best1[px]) atomicMin(sheet1[px], sheet);
            } else if (sheet != sheet1[px]) {
                atomicMax(best2[px], k);
            }
        }
    }
}
