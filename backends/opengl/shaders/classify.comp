// Lists the opaque spheres of a chunk that a point sprite cannot draw (larger on screen than the
// largest point size, or centred off screen), with the draw command for their quads.
layout(local_size_x = 64) in;

layout(std430, binding = 1) readonly buffer Packed {
    uvec4 packed_particle[];
};
layout(std430, binding = 3) readonly buffer Opacities {
    float item_opacity[];
};
layout(std430, binding = 4) writeonly buffer Large {
    uint large[];
};
layout(std430, binding = 6) buffer Command {
    uint vertex_count;  // DrawArraysIndirectCommand
    uint instance_count;
    uint first_vertex;
    uint base_instance;
};
uniform uint u_count;

void main() {
    const uint i = gl_GlobalInvocationID.x;
    if (i >= u_count) {
        return;
    }
    const uvec4 p = packed_particle[i];
    const float a = u_opacity_mode == 1 ? item_opacity[i] : u_opacity;
    vec2 c;
    vec2 h;
    if (in_this_pass(a) && sphere_bounds(uintBitsToFloat(p.xyz), particle_radius(p.w), c, h) &&
        on_screen(c, h) && needs_quad(c, h)) {
        large[atomicAdd(vertex_count, 6u) / 6u] = i;
    }
}
