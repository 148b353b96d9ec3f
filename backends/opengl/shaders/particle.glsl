// A particle as the GPU holds it: x y z (float32) and one word with the radius as a half float
// (a fraction of the batch's largest radius) and the colour map's t as 16-bit unsigned
// normalised: 16 bytes. Per-item colours and opacities, when a batch has them, come apart.

layout(binding = 4) uniform usamplerBuffer u_particles;  // the chunk's packed particles

uniform vec3 u_color;         // the batch's one colour (colour mode 2)
uniform int u_color_mode;     // 0: scalar through the map, 1: per-item colour, 2: one colour
uniform float u_radius_scale;  // the batch's largest radius
uniform float u_opacity;       // the batch's one opacity (opacity mode 0)
uniform int u_opacity_mode;    // 0: one opacity, 1: per item
uniform int u_pass;            // 0: opaque items, 1: translucent ones

// Particle i of the chunk: x y z bits, word.
uvec4 particle_at(uint i) {
    return texelFetch(u_particles, int(i));
}

float particle_radius(uint word) {
    return unpackHalf2x16(word).x * u_radius_scale;
}

vec3 particle_color(uint word, vec3 item) {
    if (u_color_mode == 1) {
        return item;
    }
    if (u_color_mode == 2) {
        return u_color;
    }
    return map_color(float(word >> 16u) / 65535.0);
}

float particle_opacity(float item) {
    return u_opacity_mode == 1 ? item : u_opacity;
}

// Opaque items (opacity 1) go in the opaque pass, translucent ones (0 < a < 1) in the sorted
// one; opacity 0 is never drawn.
bool in_this_pass(float opacity) {
    return u_pass == 0 ? opacity >= 1.0 : (opacity > 0.0 && opacity < 1.0);
}

// The square (in pixels) a point sprite needs to cover the sphere's bounds, with a pixel to
// spare for the rasteriser's rule (pixel centres inside).
float point_size(vec2 ndc_half) {
    const vec2 half_px = ndc_half * 0.5 * frame.extent.zw;
    return 2.0 * max(half_px.x, half_px.y) + 2.0;
}

// Any part of the bounds on screen.
bool on_screen(vec2 ndc_center, vec2 ndc_half) {
    return all(lessThanEqual(abs(ndc_center) - ndc_half, vec2(1.0)));
}

// Points are clipped by their centre and limited in size: a sphere too large for one, or
// whose centre is off screen while part of it is on, is drawn as a quad instead.
bool needs_quad(vec2 ndc_center, vec2 ndc_half) {
    return point_size(ndc_half) > frame.depth_range.z ||
           any(greaterThan(abs(ndc_center), vec2(1.0)));
}
