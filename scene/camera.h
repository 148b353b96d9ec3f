#pragma once
// The camera every backend uses and the one way a pixel becomes a ray (scene/README.md,
// "Camera"), so that a rasteriser and a ray tracer see the same scene from the same place.

#include <glm/vec3.hpp>

#include <limits>
#include <string>

namespace granary::render {

enum class Projection { perspective, orthographic };

struct Bounds {
    glm::vec3 lo{std::numeric_limits<float>::infinity()};
    glm::vec3 hi{-std::numeric_limits<float>::infinity()};
    [[nodiscard]] bool empty() const { return !(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z); }
    void extend(const glm::vec3& p, float pad = 0.0f);
    void extend(const Bounds& b);
    [[nodiscard]] glm::vec3 center() const { return (lo + hi) * 0.5f; }
    /// Length of the diagonal: the "scene size" depth errors are relative to.
    [[nodiscard]] float diagonal() const;
};

struct Camera {
    Projection projection = Projection::perspective;
    glm::vec3 eye{0.0f, -1.0f, 0.0f};
    glm::vec3 look_at{0.0f};
    glm::vec3 up{0.0f, 0.0f, 1.0f};
    /// Perspective: full vertical field of view in degrees.
    float fov_y_degrees = 30.0f;
    /// Orthographic: full height of the view in world units.
    float ortho_height = 1.0f;
    /// When set, `fit_camera` places the eye so that the scene's bounds fill the view, keeping
    /// the direction from look_at to eye and the up vector.
    bool auto_fit = true;
};

/// An orthonormal camera frame: forward from eye to look_at, right, and true up.
struct CameraFrame {
    glm::vec3 eye, forward, right, up;
    /// Half extents of the image plane at distance 1 (perspective) or in world units (ortho).
    float half_width, half_height;
    Projection projection;
};

/// The frame for an image of `width` × `height`; throws ValueError on a degenerate camera
/// (eye on look_at, up parallel to the view direction, fov outside (0, 180)).
CameraFrame camera_frame(const Camera& camera, int width, int height);

struct Ray {
    glm::vec3 origin, direction;  // direction has unit length
};

/// The primary ray through image position (px, py) in pixels, (0, 0) the top-left corner of
/// the image and (width, height) the bottom-right; a pixel's centre is (x + 0.5, y + 0.5).
Ray primary_ray(const CameraFrame& frame, int width, int height, float px, float py);

/// `camera` with look_at at the centre of `bounds` and the eye moved along its current
/// direction so that the bounds' bounding sphere just fits the view (the smaller of the two
/// fields of view for perspective, ortho_height for orthographic). Unchanged if bounds empty.
Camera fit_camera(Camera camera, const Bounds& bounds, int width, int height);

/// Reads a camera file (schemas/camera.schema.json); errors name the file and JSON path.
Camera read_camera_file(const std::string& path);
/// Writes `camera` as a camera file (atomically).
void write_camera_file(const std::string& path, const Camera& camera);

}  // namespace granary::render
