// Camera files (schemas/camera.schema.json): a small JSON object a user can write by hand or
// save from a view. Errors name the file and the JSON pointer of the member at fault.

#include "scene/camera.h"

#include "core/error.h"
#include "core/staged_file.h"

#include <fmt/format.h>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace granary::render {

namespace {

using nlohmann::json;

constexpr std::string_view kFormat = "granary-camera";
constexpr int kFormatVersion = 1;

class Reader {
  public:
    explicit Reader(std::string file) : file_(std::move(file)) {}

    [[noreturn]] void bad_format(std::string_view member, std::string_view problem) const {
        throw FormatError(file_, std::nullopt, std::nullopt,
                          fmt::format("/{}: {}", member, problem));
    }
    [[noreturn]] void bad_value(std::string_view member, std::string_view problem) const {
        throw ValueError(fmt::format("{}: /{}: {}", file_, member, problem));
    }

    float number(const json& j, std::string_view member) const {
        if (!j.is_number()) {
            bad_format(member, "expected a number");
        }
        const auto v = static_cast<float>(j.get<double>());
        if (!std::isfinite(v)) {
            bad_value(member, "does not fit a 32-bit float");
        }
        return v;
    }

    glm::vec3 vec3(const json& j, std::string_view member) const {
        if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() ||
            !j[2].is_number()) {
            bad_format(member, "expected an array of 3 numbers");
        }
        glm::vec3 v;
        for (int i = 0; i < 3; ++i) {
            v[i] = number(j[static_cast<std::size_t>(i)], fmt::format("{}/{}", member, i));
        }
        return v;
    }

    Camera camera(const json& root) const {
        if (!root.is_object()) {
            throw FormatError(file_, std::nullopt, std::nullopt,
                              "expected a JSON object (a camera file)");
        }
        static constexpr std::array<std::string_view, 9> kMembers = {
            "format", "format_version", "projection",   "eye",     "look_at",
            "up",     "fov_y_degrees",  "ortho_height", "auto_fit"};
        for (const auto& [key, value] : root.items()) {
            if (std::find(kMembers.begin(), kMembers.end(), key) == kMembers.end()) {
                bad_format(key,
                           "unknown member (expected format, format_version, projection, eye, "
                           "look_at, up, fov_y_degrees, ortho_height, auto_fit)");
            }
        }
        if (root.contains("format") && root["format"] != std::string(kFormat)) {
            bad_format("format", fmt::format("expected \"{}\"", kFormat));
        }
        if (root.contains("format_version") && root["format_version"] != kFormatVersion) {
            bad_format("format_version",
                       fmt::format("version {} is not supported (this build reads {})",
                                   root["format_version"].dump(), kFormatVersion));
        }
        for (const char* required : {"eye", "look_at"}) {
            if (!root.contains(required)) {
                bad_format(required, "missing (a camera file names at least eye and look_at)");
            }
        }
        Camera c;
        // A file that names an eye means that eye: auto_fit is off unless asked for.
        c.auto_fit = false;
        if (root.contains("projection")) {
            const json& p = root["projection"];
            if (p == "perspective") {
                c.projection = Projection::perspective;
            } else if (p == "orthographic") {
                c.projection = Projection::orthographic;
            } else {
                bad_format("projection", "expected \"perspective\" or \"orthographic\"");
            }
        }
        c.eye = vec3(root["eye"], "eye");
        c.look_at = vec3(root["look_at"], "look_at");
        if (root.contains("up")) {
            c.up = vec3(root["up"], "up");
        }
        if (root.contains("fov_y_degrees")) {
            c.fov_y_degrees = number(root["fov_y_degrees"], "fov_y_degrees");
            if (!(c.fov_y_degrees > 0.0f && c.fov_y_degrees < 180.0f)) {
                bad_value("fov_y_degrees", fmt::format("{} is outside (0, 180)", c.fov_y_degrees));
            }
        }
        if (root.contains("ortho_height")) {
            c.ortho_height = number(root["ortho_height"], "ortho_height");
            if (!(c.ortho_height > 0.0f)) {
                bad_value("ortho_height", fmt::format("{} must be positive", c.ortho_height));
            }
        }
        if (root.contains("auto_fit")) {
            if (!root["auto_fit"].is_boolean()) {
                bad_format("auto_fit", "expected true or false");
            }
            c.auto_fit = root["auto_fit"].get<bool>();
        }
        const glm::vec3 view = c.look_at - c.eye;
        if (!(glm::length(view) > 0.0f)) {
            bad_value("look_at", "equals /eye, so the view direction is undefined");
        }
        if (!(glm::length(glm::cross(glm::normalize(view), c.up)) > 1e-6f * glm::length(c.up))) {
            bad_value("up", "is zero or parallel to the view direction");
        }
        return c;
    }

  private:
    std::string file_;
};

// The shortest decimal that reads back as the same float, so files say 0.1 rather than
// 0.10000000149011612.
double shortest(float v) {
    return std::strtod(fmt::format("{}", v).c_str(), nullptr);
}

json array(const glm::vec3& v) {
    return json::array({shortest(v.x), shortest(v.y), shortest(v.z)});
}

}  // namespace

Camera read_camera_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw IoError(fmt::format("cannot open camera file '{}': {}", path, std::strerror(errno)));
    }
    std::stringstream text;
    text << in.rdbuf();
    if (in.bad()) {
        throw IoError(fmt::format("cannot read camera file '{}'", path));
    }
    json root;
    try {
        root = json::parse(text.str());
    } catch (const json::parse_error& e) {
        // nlohmann counts the byte after the error; FormatError wants the offset of the error.
        const std::uint64_t byte = e.byte > 0 ? e.byte - 1 : 0;
        throw FormatError(path, std::nullopt, byte, "not valid JSON");
    }
    return Reader(path).camera(root);
}

void write_camera_file(const std::string& path, const Camera& camera) {
    const auto finite = [](const glm::vec3& v) {
        return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
    };
    if (!finite(camera.eye) || !finite(camera.look_at) || !finite(camera.up) ||
        !std::isfinite(camera.fov_y_degrees) || !std::isfinite(camera.ortho_height)) {
        throw ValueError(
            fmt::format("cannot write camera file '{}': the camera is not finite", path));
    }
    const json root = {
        {"format", kFormat},
        {"format_version", kFormatVersion},
        {"projection",
         camera.projection == Projection::perspective ? "perspective" : "orthographic"},
        {"eye", array(camera.eye)},
        {"look_at", array(camera.look_at)},
        {"up", array(camera.up)},
        {"fov_y_degrees", shortest(camera.fov_y_degrees)},
        {"ortho_height", shortest(camera.ortho_height)},
        {"auto_fit", camera.auto_fit},
    };
    StagedFile file(path, "tmp", 4096);
    file.write(root.dump(2));
    file.write("\n");
    file.commit();
}

}  // namespace granary::render
