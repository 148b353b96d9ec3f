// Flat-shaded triangles: the triangle's geometric normal and colour from a storage buffer
// (translucent draws go in sorted order, so the triangle comes from `order`), or the colour of
// the interpolated per-vertex scalar, mapped here, after interpolation, as Embree maps its
// barycentric interpolation (scene/README.md, "Colour").
in vec3 v_world;
in float v_scalar;

layout(std430, binding = 7) readonly buffer Triangles {
    vec4 triangle_data[];  // per triangle: unit normal, then linear colour
};
layout(std430, binding = 4) readonly buffer Order {
    uint order[];
};

uniform uint u_object;
uniform float u_mesh_opacity;
uniform int u_sorted;        // 1: triangle = order[u_order_first + gl_PrimitiveID]
uniform uint u_order_first;
uniform int u_vertex_scalar;  // 1: colour from v_scalar through the colour map
uniform vec2 u_range;         // the colour mapping's lo, hi

layout(location = 0) out vec4 out_color;
layout(location = 1) out float out_depth;
layout(location = 2) out uvec4 out_id;

void main() {
    const uint tri = u_sorted == 1 ? order[u_order_first + uint(gl_PrimitiveID)]
                                   : uint(gl_PrimitiveID);
    vec3 origin;
    vec3 direction;
    pixel_ray(gl_FragCoord.xy, origin, direction);
    const vec3 view = -direction;
    const vec3 normal = facing(triangle_data[2u * tri].xyz, view);
    const vec3 base = u_vertex_scalar == 1 ? map_color(ramp(v_scalar, u_range.x, u_range.y))
                                           : triangle_data[2u * tri + 1u].rgb;
    out_color = vec4(shade(base, normal, view),
                     u_sorted == 1 ? u_mesh_opacity : 1.0);
    out_depth = dot(v_world - frame.eye.xyz, frame.forward.xyz);
    out_id = uvec4(u_object, tri, 0u, 0u);
}
