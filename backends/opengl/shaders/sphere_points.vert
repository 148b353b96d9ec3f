// Opaque spheres small enough for a point sprite and centred on screen: one vertex each
// (llvmpipe runs vertex shaders on one thread, so a vertex per particle, not six). Larger ones are culled here and drawn as
// quads from the list classify.comp makes.
layout(location = 0) in vec3 in_center;
layout(location = 1) in uint in_word;
layout(location = 2) in vec3 in_color;
layout(location = 3) in float in_opacity;

flat out vec3 v_center;
flat out float v_radius;
flat out vec3 v_color;
flat out float v_opacity;
flat out uint v_index;
flat out vec4 v_disc;  // window x y of the bounds' centre, radius in pixels, centre's eye depth

void main() {
    const float r = particle_radius(in_word);
    const float a = particle_opacity(in_opacity);
    vec2 c;
    vec2 h;
    const bool visible =
        in_this_pass(a) && sphere_bounds(in_center, r, c, h) && on_screen(c, h);
    if (!visible || needs_quad(c, h)) {
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0);  // outside the clip volume
        gl_PointSize = 1.0;
        return;
    }
    const float size = point_size(h);
    const float centre_depth = max(to_eye(in_center).z, frame.depth_range.x);
    v_center = in_center;
    v_radius = r;
    v_color = particle_color(in_word, in_color);
    v_opacity = a;
    v_index = uint(gl_VertexID);
    v_disc = vec4((c * 0.5 + 0.5) * frame.extent.zw, 0.5 * (size - 2.0), centre_depth);
    gl_Position = vec4(c, window_depth(centre_depth), 1.0);
    gl_PointSize = size;
}
