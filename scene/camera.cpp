#include "scene/camera.h"

#include "core/error.h"

#include <fmt/format.h>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cmath>

namespace granary::render {

void Bounds::extend(const glm::vec3& p, float pad) {
    lo = glm::min(lo, p - pad);
    hi = glm::max(hi, p + pad);
}

void Bounds::extend(const Bounds& b) {
    if (b.empty()) {
        return;
    }
    lo = glm::min(lo, b.lo);
    hi = glm::max(hi, b.hi);
}

float Bounds::diagonal() const {
    return empty() ? 0.0f : glm::length(hi - lo);
}

namespace {

bool finite(const glm::vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Below this |sin| between view direction and up, the frame's right axis is meaningless.
constexpr float kParallel = 1e-6f;

}  // namespace

CameraFrame camera_frame(const Camera& camera, int width, int height) {
    if (width <= 0 || height <= 0) {
        throw ValueError(fmt::format("image size {} × {} must be positive", width, height));
    }
    if (!finite(camera.eye) || !finite(camera.look_at) || !finite(camera.up)) {
        throw ValueError("camera eye, look_at and up must be finite");
    }
    const glm::vec3 view = camera.look_at - camera.eye;
    const float distance = glm::length(view);
    if (!(distance > 0.0f)) {
        throw ValueError("camera eye is on look_at: the view direction is undefined");
    }
    const float up_length = glm::length(camera.up);
    if (!(up_length > 0.0f)) {
        throw ValueError("camera up vector is zero");
    }
    CameraFrame f{};
    f.projection = camera.projection;
    f.eye = camera.eye;
    f.forward = view / distance;
    const glm::vec3 side = glm::cross(f.forward, camera.up / up_length);
    if (!(glm::length(side) > kParallel)) {
        throw ValueError("camera up vector is parallel to the view direction");
    }
    f.right = glm::normalize(side);
    f.up = glm::cross(f.right, f.forward);
    const float aspect = static_cast<float>(width) / static_cast<float>(height);
    if (camera.projection == Projection::perspective) {
        if (!(camera.fov_y_degrees > 0.0f && camera.fov_y_degrees < 180.0f)) {
            throw ValueError(
                fmt::format("camera field of view {}° is outside (0, 180)", camera.fov_y_degrees));
        }
        f.half_height = std::tan(glm::radians(camera.fov_y_degrees) * 0.5f);
    } else {
        if (!(camera.ortho_height > 0.0f) || !std::isfinite(camera.ortho_height)) {
            throw ValueError(fmt::format("camera ortho_height {} must be positive and finite",
                                         camera.ortho_height));
        }
        f.half_height = camera.ortho_height * 0.5f;
    }
    f.half_width = f.half_height * aspect;
    return f;
}

Ray primary_ray(const CameraFrame& frame, int width, int height, float px, float py) {
    const float ndc_x = 2.0f * px / static_cast<float>(width) - 1.0f;
    const float ndc_y = 1.0f - 2.0f * py / static_cast<float>(height);
    const glm::vec3 offset =
        (ndc_x * frame.half_width) * frame.right + (ndc_y * frame.half_height) * frame.up;
    if (frame.projection == Projection::perspective) {
        return {frame.eye, glm::normalize(frame.forward + offset)};
    }
    return {frame.eye + offset, frame.forward};
}

Camera fit_camera(Camera camera, const Bounds& bounds, int width, int height) {
    if (!camera.auto_fit || bounds.empty()) {
        return camera;
    }
    // Validates the camera (and the size) with the same rules a render applies.
    const CameraFrame frame = camera_frame(camera, width, height);
    const glm::vec3 center = bounds.center();
    // A bounding sphere of zero size (one point) still needs a finite view.
    const float radius =
        std::max(0.5f * bounds.diagonal(), 1e-6f * std::max(1.0f, glm::length(center)));
    const float aspect = static_cast<float>(width) / static_cast<float>(height);
    float distance = 0.0f;
    if (camera.projection == Projection::perspective) {
        const float half_y = glm::radians(camera.fov_y_degrees) * 0.5f;
        const float half_x = std::atan(std::tan(half_y) * aspect);
        distance = radius / std::sin(std::min(half_y, half_x));
    } else {
        // The sphere fits the smaller of the two extents; the eye stands outside it so that
        // nothing lies behind the image plane.
        camera.ortho_height = 2.0f * radius * std::max(1.0f, 1.0f / aspect);
        distance = 2.0f * radius;
    }
    camera.look_at = center;
    camera.eye = center - frame.forward * distance;
    return camera;
}

}  // namespace granary::render
