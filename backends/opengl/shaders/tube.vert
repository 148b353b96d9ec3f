// Tubes: each segment a capsule (a cylinder with round ends, which joins the next segment
// seamlessly), drawn as the 36 vertices of its bounding box and ray cast in tube.frag.
struct Segment {
    vec4 a;   // start point, radius
    vec4 b;   // end point, line index (bits)
    vec4 ca;  // colour at the start (rgb) or scalar (x)
    vec4 cb;  // at the end
};
layout(std430, binding = 8) readonly buffer Segments {
    Segment segment[];
};

flat out uint v_segment;

// The 12 triangles of a box with corners (±1, ±1, ±1): x along the segment.
const ivec3 kBox[36] = ivec3[](
    ivec3(-1, -1, -1), ivec3(1, -1, -1), ivec3(1, 1, -1), ivec3(-1, -1, -1), ivec3(1, 1, -1),
    ivec3(-1, 1, -1), ivec3(-1, -1, 1), ivec3(1, 1, 1), ivec3(1, -1, 1), ivec3(-1, -1, 1),
    ivec3(-1, 1, 1), ivec3(1, 1, 1), ivec3(-1, -1, -1), ivec3(-1, 1, 1), ivec3(-1, -1, 1),
    ivec3(-1, -1, -1), ivec3(-1, 1, -1), ivec3(-1, 1, 1), ivec3(1, -1, -1), ivec3(1, -1, 1),
    ivec3(1, 1, 1), ivec3(1, -1, -1), ivec3(1, 1, 1), ivec3(1, 1, -1), ivec3(-1, -1, -1),
    ivec3(-1, -1, 1), ivec3(1, -1, 1), ivec3(-1, -1, -1), ivec3(1, -1, 1), ivec3(1, -1, -1),
    ivec3(-1, 1, -1), ivec3(1, 1, 1), ivec3(-1, 1, 1), ivec3(-1, 1, -1), ivec3(1, 1, -1),
    ivec3(1, 1, 1));

void main() {
    const uint k = uint(gl_VertexID) / 36u;
    const Segment s = segment[k];
    const float r = s.a.w;
    const vec3 p0 = s.a.xyz;
    const vec3 p1 = s.b.xyz;
    const float len = length(p1 - p0);
    const vec3 x = len > 0.0 ? (p1 - p0) / len : vec3(1.0, 0.0, 0.0);
    const vec3 helper = abs(x.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0);
    const vec3 y = normalize(cross(x, helper));
    const vec3 z = cross(x, y);
    const ivec3 corner = kBox[gl_VertexID % 36];
    // A little larger than the capsule so that its silhouette never touches the box's edges.
    const float pad = 1.001 * r;
    const vec3 p = (corner.x < 0 ? p0 - pad * x : p1 + pad * x) + float(corner.y) * pad * y +
                   float(corner.z) * pad * z;
    v_segment = k;
    gl_Position = clip_of_eye(to_eye(p));
}
