// What every stage shares: the frame (camera, lights), the camera's one pixel → ray rule, the
// colour maps and the shading model. These are backends/README.md's formulas and shading.h's
// code; keep the three in step.

layout(std140, binding = 0) uniform Frame {
    vec4 eye;          // xyz; w: 0 perspective, 1 orthographic
    vec4 forward;      // unit
    vec4 right;        // unit
    vec4 up;           // unit (the true up)
    vec4 extent;       // half_width, half_height (image plane at distance 1, or world units), W, H
    vec4 depth_range;  // near, far (eye depth), largest point size, nearest scene depth
    vec4 key_dir;      // towards the key light, world
    vec4 head_dir;     // towards the headlight, world (-forward)
    vec4 lights;       // ambient, headlight intensity, key intensity, specular
    vec4 lights2;      // shininess, 0, 0, 0
} frame;

// Tables read in inner loops are buffer textures, not storage buffers: Mesa's llvmpipe (22.x)
// loads a storage buffer lane by lane in a scalar loop, a texel fetch as one vector gather.
layout(binding = 3) uniform samplerBuffer u_colormap;  // linear colour at t = k / (entries - 1)
uniform int u_colormap_entries;

bool orthographic() {
    return frame.eye.w > 0.5;
}

// World point → (right, up, forward) coordinates about the eye: x, y and the eye depth.
vec3 to_eye(vec3 p) {
    const vec3 q = p - frame.eye.xyz;
    return vec3(dot(q, frame.right.xyz), dot(q, frame.up.xyz), dot(q, frame.forward.xyz));
}

// Reversed depth (larger is nearer) so that float depth keeps its precision far away:
// perspective near / d, orthographic (far - d) / (far - near).
float window_depth(float d) {
    if (orthographic()) {
        return (frame.depth_range.y - d) / (frame.depth_range.y - frame.depth_range.x);
    }
    return frame.depth_range.x / d;
}

vec4 clip_of_eye(vec3 e) {
    const vec2 xy = e.xy / frame.extent.xy;
    if (orthographic()) {
        return vec4(xy, window_depth(e.z), 1.0);
    }
    return vec4(xy, frame.depth_range.x, e.z);
}

// The ray through window position `w` (OpenGL's, y up; rows are flipped when read back so row 0
// is the top): README "Camera".
void pixel_ray(vec2 w, out vec3 origin, out vec3 direction) {
    const float ndc_x = 2.0 * w.x / frame.extent.z - 1.0;
    const float ndc_y = 2.0 * w.y / frame.extent.w - 1.0;
    const vec3 across = ndc_x * frame.extent.x * frame.right.xyz +
                        ndc_y * frame.extent.y * frame.up.xyz;
    if (orthographic()) {
        origin = frame.eye.xyz + across;
        direction = frame.forward.xyz;
    } else {
        origin = frame.eye.xyz;
        direction = normalize(frame.forward.xyz + across);
    }
}

// The first root t >= 0 of |o + t d - c| = r (d unit), or -1 on a miss: the near side, or the
// far side when the ray starts inside the sphere (as Embree, whose rays start at t = 0). The
// closest approach gives the discriminant without the cancellation of b² - c for far spheres.
float sphere_entry(vec3 o, vec3 d, vec3 c, float r) {
    const vec3 oc = o - c;
    const float b = dot(oc, d);
    const vec3 closest = oc - b * d;
    const float h = r * r - dot(closest, closest);
    if (h < 0.0) {
        return -1.0;
    }
    const float s = sqrt(h);
    return -b - s >= 0.0 ? -b - s : (-b + s >= 0.0 ? -b + s : -1.0);
}

// The window-space rectangle a sphere covers: centre and half size in normalised device
// coordinates; false when it cannot be seen (behind the eye plane). Perspective bounds are the
// exact tangents per axis (a sphere projects to an ellipse off the axis).
bool sphere_bounds(vec3 c, float r, out vec2 ndc_center, out vec2 ndc_half) {
    const vec3 e = to_eye(c);
    if (orthographic()) {
        ndc_center = e.xy / frame.extent.xy;
        ndc_half = vec2(r) / frame.extent.xy;
        return e.z + r > frame.depth_range.x;
    }
    if (e.z <= r * 1.0001) {
        // Reaching to the eye plane (the eye may be inside): no finite bounds; wholly behind
        // the eye nothing is seen, else the whole image is a conservative bound.
        ndc_center = vec2(0.0);
        ndc_half = vec2(1.0);
        return e.z + r > 0.0;
    }
    const float denominator = e.z * e.z - r * r;
    vec2 lo;
    vec2 hi;
    for (int axis = 0; axis < 2; ++axis) {
        const float s = sqrt(e[axis] * e[axis] + denominator);
        lo[axis] = (e[axis] * e.z - r * s) / denominator;
        hi[axis] = (e[axis] * e.z + r * s) / denominator;
    }
    ndc_center = 0.5 * (lo + hi) / frame.extent.xy;
    ndc_half = 0.5 * (hi - lo) / frame.extent.xy;
    return true;
}

// shading::ramp: where v lies between lo and hi, clamped; lo == hi is a step, NaN gives 0.
float ramp(float v, float lo, float hi) {
    if (lo == hi) {
        return v >= lo ? 1.0 : 0.0;
    }
    const float t = (v - lo) / (hi - lo);
    return isnan(t) ? 0.0 : clamp(t, 0.0, 1.0);
}


// ColorMap::sample_linear(t) for t on the 16-bit grid the particles store it on: the table
// holds the linear colour of every grid value, computed on the CPU by sample_linear itself
// (interpolated in sRGB, then decoded), so no shader decodes sRGB and every backend agrees.
vec3 map_color(float t) {
    const int n = u_colormap_entries;
    return texelFetch(u_colormap, int(round(clamp(t, 0.0, 1.0) * float(n - 1)))).rgb;
}

float highlight(vec3 n, vec3 l, vec3 v) {
    return pow(max(0.0, dot(n, normalize(l + v))), frame.lights2.x);
}

// shading::shade at interactive quality (no shadow, no occlusion); n faces the viewer.
vec3 shade(vec3 base, vec3 n, vec3 v) {
    const float diffuse_h = max(0.0, dot(n, frame.head_dir.xyz));
    const float diffuse_k = max(0.0, dot(n, frame.key_dir.xyz));
    const float spec_h = diffuse_h > 0.0 ? highlight(n, frame.head_dir.xyz, v) : 0.0;
    const float spec_k = diffuse_k > 0.0 ? highlight(n, frame.key_dir.xyz, v) : 0.0;
    const float diffuse = frame.lights.x + frame.lights.y * diffuse_h + frame.lights.z * diffuse_k;
    const float specular = frame.lights.w * (frame.lights.y * spec_h + frame.lights.z * spec_k);
    return base * diffuse + vec3(specular);
}

vec3 facing(vec3 n, vec3 v) {
    return dot(n, v) < 0.0 ? -n : n;
}
