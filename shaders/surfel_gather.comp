#version 450
// The surfel prefilter's visibility rule (render/surfel_prefilter.cpp, surfel_rule.h) for one
// view: one invocation per disc; a tested point is accepted unless a disc of another sheet,
// clipped to that sheet's extent, lies over its image position higher than its depth + eps.
// Discs are found through a grid of cells one disc radius wide (CSR: start, items).
layout(local_size_x = 64) in;

layout(std430, set = 0, binding = 0) readonly buffer Geometry0 { vec4 geo0[]; }; // a, b, s0, ga
layout(std430, set = 0, binding = 1) readonly buffer Geometry1 { vec4 geo1[]; }; // gb, top, depth, unused
layout(std430, set = 0, binding = 2) readonly buffer Meta { uvec2 meta[]; };     // sheet, tested
layout(std430, set = 0, binding = 3) readonly buffer Start { uint start[]; };
layout(std430, set = 0, binding = 4) readonly buffer Items { uint items[]; };
// Each sheet's extent as kClipEdges half-planes (nx, ny, c); unused edges are (0, 0, 1).
const uint kClipEdges = 10u;
layout(std430, set = 0, binding = 5) readonly buffer Clip { vec4 clip[]; };
layout(std430, set = 0, binding = 6) writeonly buffer Accept { uint accept[]; };
// Up to four more sheets the point lies on, skipped like its own (~0 = none; surfel_rule.h).
layout(std430, set = 0, binding = 7) readonly buffer Skip { uvec4 skip[]; };

layout(push_constant) uniform Push {
    uint count;
    int W, H;
    float radius; // disc radius, slightly enlarged against rounding (surfel_vulkan.cpp)
    float amin, bmin, cell;
    float eps; // eps_depth less the float rounding margin
} pc;

bool inside(uint sheet, vec2 p)
{
    for (uint e = 0u; e < kClipEdges; ++e) {
        vec4 h = clip[sheet * kClipEdges + e];
        if (h.x * p.x + h.y * p.y + h.z < 0.0) return false;
    }
    return true;
}

void main()
{
    uint k = gl_GlobalInvocationID.x;
    if (k >= pc.count) return;
    uvec2 m = meta[k];
    if (m.y == 0u) return;
    uvec4 also = skip[k];
    vec2 p = geo0[k].xy;
    float depth = geo1[k].z;
    int cx = clamp(int((p.x - pc.amin) / pc.cell), 0, pc.W - 1), cy = clamp(int((p.y - pc.bmin) / pc.cell), 0, pc.H - 1);
    float rr = pc.radius * pc.radius;
    for (int y = max(0, cy - 1); y <= min(pc.H - 1, cy + 1); ++y)
        for (int x = max(0, cx - 1); x <= min(pc.W - 1, cx + 1); ++x) {
            uint c = uint(y * pc.W + x);
            for (uint t = start[c]; t < start[c + 1u]; ++t) {
                uint j = items[t];
                uint sheet = meta[j].x;
                if (sheet == m.x) continue;
                vec4 g0 = geo0[j], g1 = geo1[j];
                float dx = p.x - g0.x, dy = p.y - g0.y;
                if (dx * dx + dy * dy > rr) continue;
                float bound = min(g0.z + g0.w * dx + g1.x * dy, g1.y);
                if (bound > depth + pc.eps && all(notEqual(also, uvec4(sheet))) && inside(sheet, p)) return;
            }
        }
    accept[k] = 1u;
}
