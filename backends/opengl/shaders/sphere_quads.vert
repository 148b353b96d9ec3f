// Spheres as screen-aligned quads over their exact bounds, six vertices each, for the ones a
// point sprite cannot cover and for translucent ones drawn in sorted order. Particles come from
// the chunk's buffer texture, in the order of `order`.
layout(std430, binding = 2) readonly buffer Colors {
    float item_color[];  // r g b per particle
};
layout(std430, binding = 3) readonly buffer Opacities {
    float item_opacity[];
};
layout(std430, binding = 4) readonly buffer Order {
    uint order[];
};
uniform uint u_order_first;

flat out vec3 v_center;
flat out float v_radius;
flat out vec3 v_color;
flat out float v_opacity;
flat out uint v_index;
flat out vec4 v_disc;

const vec2 kCorner[6] = vec2[](vec2(-1, -1), vec2(1, -1), vec2(1, 1), vec2(-1, -1), vec2(1, 1),
                               vec2(-1, 1));

void main() {
    const uint i = order[u_order_first + uint(gl_VertexID) / 6u];
    const uvec4 p = particle_at(i);
    const vec3 center = uintBitsToFloat(p.xyz);
    const float r = particle_radius(p.w);
    const float a = u_opacity_mode == 1 ? item_opacity[i] : u_opacity;
    const vec3 item = u_color_mode == 1
                          ? vec3(item_color[3 * i], item_color[3 * i + 1], item_color[3 * i + 2])
                          : vec3(0.0);
    vec2 c;
    vec2 h;
    if (!in_this_pass(a) || !sphere_bounds(center, r, c, h)) {
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
        return;
    }
    const float centre_depth = max(to_eye(center).z, frame.depth_range.x);
    v_center = center;
    v_radius = r;
    v_color = particle_color(p.w, item);
    v_opacity = a;
    v_index = i;
    const vec2 half_px = h * 0.5 * frame.extent.zw;
    v_disc = vec4((c * 0.5 + 0.5) * frame.extent.zw, max(half_px.x, half_px.y), centre_depth);
    // A pixel more on each side for the rasteriser's rule.
    const vec2 pad = 2.0 / frame.extent.zw;
    gl_Position = vec4(c + kCorner[gl_VertexID % 6] * (h + pad), window_depth(centre_depth), 1.0);
}
