// Triangle meshes: world positions, projected with the frame's camera, and the per-vertex
// scalar (0 when the mesh has none: the attribute is then disabled) for the rasteriser to
// interpolate.
layout(location = 0) in vec3 in_position;
layout(location = 1) in float in_scalar;
out vec3 v_world;
out float v_scalar;

void main() {
    v_world = in_position;
    v_scalar = in_scalar;
    gl_Position = clip_of_eye(to_eye(in_position));
}
