#include "filters/continuum/surface_measures.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace granary::continuum {
namespace {

using Vec3 = std::array<double, 3>;

Vec3 to_double(const std::array<float, 3>& p) {
    return {p[0], p[1], p[2]};
}

Vec3 cross(const Vec3& a, const Vec3& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

}  // namespace

double surface_area(const SurfaceMesh& mesh) {
    double area = 0.0;
    for (const auto& t : mesh.triangles) {
        const Vec3 a = to_double(mesh.vertices[t[0]]);
        const Vec3 b = to_double(mesh.vertices[t[1]]);
        const Vec3 c = to_double(mesh.vertices[t[2]]);
        const Vec3 n =
            cross({b[0] - a[0], b[1] - a[1], b[2] - a[2]}, {c[0] - a[0], c[1] - a[1], c[2] - a[2]});
        area += 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    }
    return area;
}

bool is_closed(const SurfaceMesh& mesh) {
    // Each directed edge p→q counts +1 at key (p, q); a closed, consistently wound surface holds
    // every directed edge once and its reverse once.
    std::unordered_map<std::uint64_t, int> directed;
    directed.reserve(mesh.triangles.size() * 3);
    for (const auto& t : mesh.triangles) {
        for (int e = 0; e < 3; ++e) {
            const std::uint64_t key = (static_cast<std::uint64_t>(t[e]) << 32) | t[(e + 1) % 3];
            ++directed[key];
        }
    }
    if (directed.empty()) {
        return false;
    }
    return std::all_of(directed.begin(), directed.end(), [&](const auto& entry) {
        const std::uint64_t reverse = (entry.first << 32) | (entry.first >> 32);
        const auto it = directed.find(reverse);
        return entry.second == 1 && it != directed.end() && it->second == 1;
    });
}

std::optional<double> enclosed_volume(const SurfaceMesh& mesh) {
    if (!is_closed(mesh)) {
        return std::nullopt;
    }
    // Relative to the first vertex rather than the world origin: the same sum, with less
    // cancellation for a surface far from the origin.
    const Vec3 o = to_double(mesh.vertices[mesh.triangles[0][0]]);
    double six_volume = 0.0;
    for (const auto& t : mesh.triangles) {
        Vec3 p[3];
        for (int k = 0; k < 3; ++k) {
            const Vec3 v = to_double(mesh.vertices[t[k]]);
            p[k] = {v[0] - o[0], v[1] - o[1], v[2] - o[2]};
        }
        const Vec3 n = cross(p[1], p[2]);
        six_volume += p[0][0] * n[0] + p[0][1] * n[1] + p[0][2] * n[2];
    }
    return six_volume / 6.0;
}

}  // namespace granary::continuum
