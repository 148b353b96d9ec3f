// Lists the opaque spheres of a chunk for the quad path, with the draw command for their quads:
// those a point sprite cannot draw (larger on screen than the largest point size, or centred off
// screen) or, with the compute rasteriser, those too large for one of its invocations.
layout(local_size_x = 64) in;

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
uniform int u_compute;         // 1: the compute rasteriser draws the rest (visibility.comp)
uniform float u_largest_area;  // its limit, in pixels of the bounds

void main() {
    const uint i = gl_GlobalInvocationID.x;
    if (i >= u_count) {
        return;
    }
    const uvec4 p = particle_at(i);
    const float a = u_opacity_mode == 1 ? item_opacity[i] : u_opacity;
    vec2 c;
    vec2 h;
    if (!in_this_pass(a) || !sphere_bounds(uintBitsToFloat(p.xyz), particle_radius(p.w), c, h) ||
        !on_screen(c, h)) {
        return;
    }
    bool quad = needs_quad(c, h);
    if (u_compute == 1) {
        // visibility.comp's rule, on the clamped pixel bounds.
        const vec2 size = frame.extent.zw;
        const vec2 lo = max(ceil((c - h) * 0.5 * size + 0.5 * size - 0.5), vec2(0.0));
        const vec2 hi = min(floor((c + h) * 0.5 * size + 0.5 * size - 0.5), size - 1.0);
        quad = all(greaterThanEqual(hi, lo)) &&
               (hi.x - lo.x + 1.0) * (hi.y - lo.y + 1.0) > u_largest_area;
    }
    if (quad) {
        large[atomicAdd(vertex_count, 6u) / 6u] = i;
    }
}
