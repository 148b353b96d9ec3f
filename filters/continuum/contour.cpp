#include "filters/continuum/contour.h"

#include <fmt/format.h>

#include <cmath>
#include <unordered_map>

#include "core/error.h"

namespace granary::continuum {
namespace {

// One level's contour: a crossing point per mesh edge whose ends lie on either side of the
// level (one side: value >= level), and one segment per triangle that has two such edges.
// Triangles sharing an edge share its point, which is what joins segments into lines.
class LevelContour {
  public:
    LevelContour(const SliceMesh& slice, float level) : slice_(slice), level_(level) {}

    void add_triangle(const std::array<std::uint32_t, 3>& t) {
        std::array<std::uint32_t, 2> ends{};
        int found = 0;
        for (int e = 0; e < 3; ++e) {
            const std::uint32_t p = t[e];
            const std::uint32_t q = t[(e + 1) % 3];
            if (above(p) != above(q)) {
                ends[found++] = crossing(p, q);
            }
        }
        // Zero or two edges cross: the triangle's vertices split into the two sides.
        if (found == 2) {
            add_segment(ends[0], ends[1]);
        }
    }

    // Walks the segments into lines: first from the points that end a line (one segment), then
    // around the closed loops that remain.
    void append_lines(Polylines& out) {
        std::vector<bool> used(segments_.size(), false);
        for (std::uint32_t p = 0; p < points_.size(); ++p) {
            if (point_segments_[p].size() == 1 && !used[point_segments_[p][0]]) {
                walk(p, used, out);
            }
        }
        for (std::uint32_t s = 0; s < segments_.size(); ++s) {
            if (!used[s]) {
                walk(segments_[s][0], used, out);
            }
        }
    }

  private:
    bool above(std::uint32_t vertex) const { return slice_.values[vertex] >= level_; }

    std::uint32_t crossing(std::uint32_t p, std::uint32_t q) {
        const std::uint64_t key =
            (static_cast<std::uint64_t>(std::min(p, q)) << 32) | std::max(p, q);
        const auto [it, inserted] =
            edge_points_.emplace(key, static_cast<std::uint32_t>(points_.size()));
        if (inserted) {
            const double vp = slice_.values[p];
            const double vq = slice_.values[q];
            const double t = (level_ - vp) / (vq - vp);
            const auto& a = slice_.vertices[p];
            const auto& b = slice_.vertices[q];
            points_.push_back({static_cast<float>(a[0] + t * (b[0] - a[0])),
                               static_cast<float>(a[1] + t * (b[1] - a[1])),
                               static_cast<float>(a[2] + t * (b[2] - a[2]))});
            point_segments_.emplace_back();
        }
        return it->second;
    }

    void add_segment(std::uint32_t p, std::uint32_t q) {
        const auto s = static_cast<std::uint32_t>(segments_.size());
        segments_.push_back({p, q});
        point_segments_[p].push_back(s);
        point_segments_[q].push_back(s);
    }

    void walk(std::uint32_t start, std::vector<bool>& used, Polylines& out) const {
        std::uint32_t at = start;
        out.points.push_back(points_[at]);
        for (;;) {
            std::optional<std::uint32_t> next;
            for (const auto s : point_segments_[at]) {
                if (!used[s]) {
                    next = s;
                    break;
                }
            }
            if (!next) {
                break;
            }
            used[*next] = true;
            const auto& seg = segments_[*next];
            at = seg[0] == at ? seg[1] : seg[0];
            out.points.push_back(points_[at]);
        }
        out.line_starts.push_back(static_cast<std::uint32_t>(out.points.size()));
    }

    const SliceMesh& slice_;
    float level_;
    std::unordered_map<std::uint64_t, std::uint32_t> edge_points_;
    std::vector<std::array<float, 3>> points_;
    std::vector<std::vector<std::uint32_t>> point_segments_;
    std::vector<std::array<std::uint32_t, 2>> segments_;
};

void check_slice(const SliceMesh& slice) {
    if (slice.values.size() != slice.vertices.size()) {
        throw ValueError(fmt::format("slice has {} vertices but {} values", slice.vertices.size(),
                                     slice.values.size()));
    }
    for (std::size_t n = 0; n < slice.triangles.size(); ++n) {
        for (const auto v : slice.triangles[n]) {
            if (v >= slice.vertices.size()) {
                throw ValueError(fmt::format("slice triangle {} names vertex {} of {}", n, v,
                                             slice.vertices.size()));
            }
        }
    }
}

}  // namespace

Polylines contour_slice(const SliceMesh& slice, const std::vector<float>& levels) {
    check_slice(slice);
    Polylines out;
    out.line_starts.push_back(0);
    for (const float level : levels) {
        if (!std::isfinite(level)) {
            throw ValueError(fmt::format("contour level {} must be finite", level));
        }
        LevelContour contour(slice, level);
        for (const auto& t : slice.triangles) {
            contour.add_triangle(t);
        }
        contour.append_lines(out);
    }
    return out;
}

}  // namespace granary::continuum
