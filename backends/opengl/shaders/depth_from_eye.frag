// Writes the depth buffer from the eye-depth attachment where the compute rasteriser put a
// sphere, so that translucent geometry drawn after it is hidden behind it.
layout(binding = 1, r32f) readonly uniform image2D u_eye_depth;

void main() {
    const float d = imageLoad(u_eye_depth, ivec2(gl_FragCoord.xy)).r;
    if (isinf(d)) {
        discard;
    }
    gl_FragDepth = window_depth(d);
}
