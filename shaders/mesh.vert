#version 450
// Result images: flat-shaded triangles, colour per vertex, orthographic camera.
layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec4 in_color;

layout(push_constant) uniform Push {
    mat4 view_proj;
    vec4 light_dir; // world space, towards the light
} pc;

layout(location = 0) out vec3 out_normal;
layout(location = 1) out vec4 out_color;

void main()
{
    gl_Position = pc.view_proj * vec4(in_position, 1.0);
    out_normal = in_normal;
    out_color = in_color;
}
