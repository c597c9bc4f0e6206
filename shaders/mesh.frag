#version 450
layout(location = 0) in vec3 in_normal;
layout(location = 1) in vec4 in_color;

layout(push_constant) uniform Push {
    mat4 view_proj;
    vec4 light_dir;
} pc;

layout(location = 0) out vec4 out_color;

void main()
{
    vec3 n = normalize(in_normal);
    // Two-sided headlight plus a key light: readable on any part without tuning.
    float key = max(dot(n, normalize(pc.light_dir.xyz)), 0.0);
    float fill = abs(n.z) * 0.25;
    float shade = 0.25 + 0.65 * key + fill;
    out_color = vec4(in_color.rgb * shade, in_color.a);
}
