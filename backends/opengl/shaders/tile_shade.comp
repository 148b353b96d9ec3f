// One work group per 8 × 8 tile, one invocation per pixel: every sphere of the tile's list is
// tested against the pixel-centre ray (the spheres staged through shared memory, 64 at a
// time), the nearest kept (the lowest index on a tie, so the result does not depend on the list
// order), and the pixel shaded once if that sphere is nearer than what is already there
// (rasterised geometry, earlier chunks). No atomics, and the lanes walk the same list.
layout(local_size_x = 8, local_size_y = 8) in;

layout(std430, binding = 2) readonly buffer Colors {
    float item_color[];
};
layout(binding = 0, rgba32f) uniform image2D u_color_image;
layout(binding = 1, r32f) uniform image2D u_eye_depth;
layout(binding = 2, rgba32ui) uniform uimage2D u_ids;

uniform uint u_object;
uniform uint u_index_base;

shared vec4 staged_sphere[64];  // centre, radius
shared uint staged_index[64];

void main() {
    const int nx = tiles_x();
    const int tile = int(gl_WorkGroupID.y) * nx + int(gl_WorkGroupID.x);
    const ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    const bool inside = all(lessThan(px, ivec2(frame.extent.zw)));
    vec3 origin;
    vec3 direction;
    pixel_ray(vec2(px) + 0.5, origin, direction);
    const float cosine = dot(direction, frame.forward.xyz);
    float best_depth = inside ? imageLoad(u_eye_depth, px).r : 0.0;
    uint best = 0xffffffffu;
    const uint first = tile_offset[tile];
    const uint count = tile_count[tile];
    const uint lane = gl_LocalInvocationIndex;
    for (uint base = 0u; base < count; base += 64u) {
        barrier();
        if (base + lane < count) {
            const uint i = tile_list[first + base + lane];
            const uvec4 p = packed_particle[i];
            staged_sphere[lane] = vec4(uintBitsToFloat(p.xyz), particle_radius(p.w));
            staged_index[lane] = i;
        }
        barrier();
        const uint n = min(64u, count - base);
        for (uint k = 0u; k < n; ++k) {
            const vec4 s = staged_sphere[k];
            const float t = sphere_entry(origin, direction, s.xyz, s.w);
            if (t < 0.0) {
                continue;
            }
#ifdef MODE_EXACT
            const float depth = t * cosine;
#else
            const float depth = to_eye(s.xyz).z;
#endif
            const uint i = staged_index[k];
            if (depth < best_depth || (depth == best_depth && best != 0xffffffffu && i < best)) {
                best_depth = depth;
                best = i;
            }
        }
    }
    if (!inside || best == 0xffffffffu) {
        return;
    }
    const uvec4 p = packed_particle[best];
    const vec3 center = uintBitsToFloat(p.xyz);
    const float r = particle_radius(p.w);
    const float t = max(sphere_entry(origin, direction, center, r), 0.0);
    const vec3 hit = origin + t * direction;
    const vec3 view = -direction;
    const vec3 item = u_color_mode == 1 ? vec3(item_color[3u * best], item_color[3u * best + 1u],
                                               item_color[3u * best + 2u])
                                        : vec3(0.0);
    const vec3 color = shade(particle_color(p.w, item), facing((hit - center) / r, view), view);
    imageStore(u_color_image, px, vec4(color, 1.0));
    imageStore(u_eye_depth, px, vec4(max(best_depth, 0.0)));
    imageStore(u_ids, px, uvec4(u_object, u_index_base + best, 0u, 0u));
}
