// Triangle meshes: world positions, projected with the frame's camera.
layout(location = 0) in vec3 in_position;
out vec3 v_world;

void main() {
    v_world = in_position;
    gl_Position = clip_of_eye(to_eye(in_position));
}
