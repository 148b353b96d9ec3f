// One sphere's fragment in each mode (MODE_SPRITE, MODE_FLAT, MODE_EXACT): exact coverage by
// the pixel-centre ray in all three; exact shading in flat and exact; exact depth
// (gl_FragDepth) only in exact. Flat and sprite draw each sphere at its centre's depth: spheres
// that do not overlap along a ray still come out in the right order, and they keep early
// depth tests.
flat in vec3 v_center;
flat in float v_radius;
flat in vec3 v_color;
flat in float v_opacity;
flat in uint v_index;
flat in vec4 v_disc;

uniform uint u_object;
uniform uint u_index_base;  // the chunk's first particle within its batch

#ifdef MODE_SPRITE
// Diffuse factor and specular term of a unit sphere seen along -forward, per sprite position
// (x right, y up), for this frame's lights: the textured sprite.
layout(binding = 0) uniform sampler2D u_sprite;
#endif

layout(location = 0) out vec4 out_color;
layout(location = 1) out float out_depth;
layout(location = 2) out uvec4 out_id;

void main() {
    vec3 origin;
    vec3 direction;
    pixel_ray(gl_FragCoord.xy, origin, direction);
    const float t = sphere_entry(origin, direction, v_center, v_radius);
    if (t < 0.0) {
        discard;
    }
    vec3 color;
    float depth = v_disc.w;
#ifdef MODE_SPRITE
    const vec2 uv = clamp((gl_FragCoord.xy - v_disc.xy) / max(v_disc.z, 1e-6), -1.0, 1.0);
    const vec2 s = texture(u_sprite, uv * 0.5 + 0.5).rg;
    color = v_color * s.x + vec3(s.y);
#else
    const vec3 hit = origin + t * direction;
    const vec3 view = -direction;
    color = shade(v_color, facing((hit - v_center) / v_radius, view), view);
#ifdef MODE_EXACT
    depth = dot(hit - frame.eye.xyz, frame.forward.xyz);
    gl_FragDepth = window_depth(depth);
#endif
#endif
    out_color = vec4(color, u_pass == 1 ? v_opacity : 1.0);
    out_depth = depth;
    out_id = uvec4(u_object, u_index_base + v_index, 0u, 0u);
}
