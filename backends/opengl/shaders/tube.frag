// A capsule per segment, ray cast: the cylinder's side, else the end sphere nearer the ray.
struct Segment {
    vec4 a;
    vec4 b;
    vec4 ca;
    vec4 cb;
};
layout(std430, binding = 8) readonly buffer Segments {
    Segment segment[];
};

flat in uint v_segment;

uniform uint u_object;
uniform int u_color_mode;  // 0: scalar through the map, 1: per-point colour, 2: one colour
uniform vec3 u_color;
uniform vec2 u_range;  // the colour mapping's lo, hi

layout(location = 0) out vec4 out_color;
layout(location = 1) out float out_depth;
layout(location = 2) out uvec4 out_id;

void main() {
    const Segment s = segment[v_segment];
    const vec3 p0 = s.a.xyz;
    const vec3 p1 = s.b.xyz;
    const float r = s.a.w;
    vec3 o;
    vec3 d;
    pixel_ray(gl_FragCoord.xy, o, d);
    const vec3 ba = p1 - p0;
    const vec3 oa = o - p0;
    const float baba = dot(ba, ba);
    const float bard = dot(ba, d);
    const float baoa = dot(ba, oa);
    float t = -1.0;
    vec3 normal;
    float u = 0.0;
    const float qa = baba - bard * bard;
    if (baba > 0.0 && qa > 1e-12 * baba) {
        const float qb = baba * dot(d, oa) - baoa * bard;
        const float qc = baba * dot(oa, oa) - baoa * baoa - r * r * baba;
        const float h = qb * qb - qa * qc;
        if (h >= 0.0) {
            const float tc = (-qb - sqrt(h)) / qa;
            const float y = baoa + tc * bard;
            if (tc > 0.0 && y > 0.0 && y < baba) {
                t = tc;
                u = y / baba;
                normal = (o + t * d - p0 - ba * u) / r;
            }
        }
    }
    if (t < 0.0) {
        // The nearer end sphere the ray meets.
        const float t0 = sphere_entry(o, d, p0, r);
        const float t1 = sphere_entry(o, d, p1, r);
        const bool use0 = t0 >= 0.0 && (t1 < 0.0 || t0 <= t1);
        t = use0 ? t0 : t1;
        if (t < 0.0) {
            discard;
        }
        u = use0 ? 0.0 : 1.0;
        normal = (o + t * d - (use0 ? p0 : p1)) / r;
    }
    vec3 base = u_color;
    if (u_color_mode == 1) {
        base = mix(s.ca.rgb, s.cb.rgb, u);
    } else if (u_color_mode == 0) {
        base = map_color(ramp(mix(s.ca.x, s.cb.x, u), u_range.x, u_range.y));
    }
    const vec3 hit = o + t * d;
    const vec3 view = -d;
    out_color = vec4(shade(base, facing(normal, view), view), 1.0);
    out_depth = dot(hit - frame.eye.xyz, frame.forward.xyz);
    gl_FragDepth = window_depth(out_depth);
    out_id = uvec4(u_object, floatBitsToUint(s.b.w), 0u, 0u);
}
