// One work group per 8 × 8 tile, one invocation per pixel: the spheres of the tile's list are
// tested against the pixel-centre ray, the nearest kept (the lowest index on a tie, so the
// result does not depend on the list's order), and the pixel shaded once if that sphere is
// nearer than what is already there (rasterised geometry, earlier chunks). No atomics, and the
// lanes walk the same list.
//
// Lists of up to kStaged spheres are staged in shared memory and split by the nearest depth a
// sphere can give any pixel: the near ones (below a quarter of the way from the tile's nearest
// to its farthest) are tested first, and the rest only if some pixel of the tile still has
// nothing nearer than that threshold. In a dense bed the near part covers the tile, so most
// tests are skipped; the split is O(n), where sorting the list would cost more than testing it.
// Longer lists are walked whole.
layout(local_size_x = 8, local_size_y = 8) in;

layout(std430, binding = 2) readonly buffer Colors {
    float item_color[];
};
layout(binding = 0, rgba32f) uniform image2D u_color_image;
layout(binding = 1, r32f) uniform image2D u_eye_depth;
layout(binding = 2, rgba32ui) uniform uimage2D u_ids;

uniform uint u_object;
uniform uint u_index_base;

const uint kStaged = 512u;
const float kNearFraction = 0.25;

shared vec4 staged_sphere[kStaged];  // centre, radius
shared uint staged_index[kStaged];
shared float staged_near[kStaged];
shared uint near_part[kStaged];  // positions in the staged arrays: the near part from the
shared uint far_part[kStaged];   // start of near_part, the rest in far_part
shared uint part_count[2];
shared uint near_lo;  // float bits of the smallest and largest nearest depth
shared uint near_hi;
shared uint open_lanes;

// The nearest eye depth sphere (c, r) can give a pixel: exact depth is at least c_z - r; flat
// mode draws the centre's depth.
float nearest_depth(vec3 c, float r) {
#ifdef MODE_EXACT
    return to_eye(c).z - r;
#else
    return to_eye(c).z;
#endif
}

void test_sphere(vec4 s, uint i, vec3 origin, vec3 direction, float cosine, inout float best_depth,
                 inout uint best) {
    const float t = sphere_entry(origin, direction, s.xyz, s.w);
    if (t < 0.0) {
        return;
    }
#ifdef MODE_EXACT
    const float depth = t * cosine;
#else
    const float depth = to_eye(s.xyz).z;
#endif
    if (depth < best_depth || (depth == best_depth && best != 0xffffffffu && i < best)) {
        best_depth = depth;
        best = i;
    }
}

void main() {
    const int nx = tiles_x();
    const int tile = int(gl_WorkGroupID.y) * nx + int(gl_WorkGroupID.x);
    const ivec2 px = ivec2(gl_GlobalInvocationID.xy);
    const bool inside = all(lessThan(px, ivec2(frame.extent.zw)));
    vec3 origin;
    vec3 direction;
    pixel_ray(vec2(px) + 0.5, origin, direction);
    const float cosine = dot(direction, frame.forward.xyz);
    // Pixels outside the image take part in the walk but are never open.
    float best_depth = inside ? imageLoad(u_eye_depth, px).r : 0.0;
    uint best = 0xffffffffu;
    const uint first = tile_offset[tile];
    const uint count = tile_count[tile];
    const uint lane = gl_LocalInvocationIndex;
    if (count <= kStaged) {
        if (lane == 0u) {
            near_lo = 0x7f7fffffu;
            near_hi = 0u;
            part_count[0] = 0u;
            part_count[1] = 0u;
            open_lanes = 0u;
        }
        barrier();
        for (uint e = lane; e < count; e += 64u) {
            const uint i = tile_list[first + e];
            const uvec4 p = packed_particle[i];
            const vec4 s = vec4(uintBitsToFloat(p.xyz), particle_radius(p.w));
            const float d = max(nearest_depth(s.xyz, s.w), 0.0);
            staged_sphere[e] = s;
            staged_index[e] = i;
            staged_near[e] = d;
            atomicMin(near_lo, floatBitsToUint(d));
            atomicMax(near_hi, floatBitsToUint(d));
        }
        barrier();
        const float lo = uintBitsToFloat(near_lo);
        const float threshold = lo + kNearFraction * (uintBitsToFloat(near_hi) - lo);
        for (uint e = lane; e < count; e += 64u) {
            if (staged_near[e] < threshold) {
                near_part[atomicAdd(part_count[0], 1u)] = e;
            } else {
                far_part[atomicAdd(part_count[1], 1u)] = e;
            }
        }
        barrier();
        const uint near_count = part_count[0];
        for (uint k = 0u; k < near_count; ++k) {
            const uint e = near_part[k];
            test_sphere(staged_sphere[e], staged_index[e], origin, direction, cosine, best_depth,
                        best);
        }
        if (best_depth >= threshold) {
            open_lanes = 1u;
        }
        barrier();
        if (open_lanes != 0u) {
            const uint far_count = part_count[1];
            for (uint k = 0u; k < far_count; ++k) {
                const uint e = far_part[k];
                test_sphere(staged_sphere[e], staged_index[e], origin, direction, cosine,
                            best_depth, best);
            }
        }
    } else {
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
                test_sphere(staged_sphere[k], staged_index[k], origin, direction, cosine,
                            best_depth, best);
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
