// slice_grid and contour_slice against analytic fields: a linear field, which trilinear
// interpolation and marching triangles reproduce exactly, and a radial one, whose contours are
// circles of known radius.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <random>

#include "core/error.h"
#include "filters/continuum/contour.h"
#include "filters/continuum/grid_slice.h"
#include "tests/continuum/geometry_test_grids.h"

namespace granary::continuum {
namespace {

using testing::WorldPoint;

constexpr double kH = 0.05;

double linear_field(const WorldPoint& p) {
    return 2.0 * p[0] - 3.0 * p[1] + 0.5 * p[2] + 1.0;
}
double linear_field(const std::array<float, 3>& p) {
    return linear_field(WorldPoint{p[0], p[1], p[2]});
}

bool everywhere(const WorldPoint& /*p*/) {
    return true;
}

// The cube of voxels [-20, 20]³ (world [-1, 1]³) holding the linear field.
grid::VoxelGrid linear_cube() {
    return testing::scalar_grid("linear", kH, {{grid::Coord{-20, -20, -20}, {20, 20, 20}}},
                                everywhere, [](const WorldPoint& p) { return linear_field(p); });
}

WorldPoint unit(const WorldPoint& n) {
    const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    return {n[0] / l, n[1] / l, n[2] / l};
}

double plane_distance(const std::array<float, 3>& p, const WorldPoint& origin,
                      const WorldPoint& n) {
    const WorldPoint u = unit(n);
    return (p[0] - origin[0]) * u[0] + (p[1] - origin[1]) * u[1] + (p[2] - origin[2]) * u[2];
}

// The float tolerance of a value near `magnitude`: a few float ulps of the field and of the
// coordinates it was computed from.
double float_tolerance(double magnitude) {
    return 8e-7 * (std::abs(magnitude) + 8.0);
}

// Whether the triangle a b c (in a plane) contains p, by the signs of the sub-triangle normals
// along the triangle's own normal.
bool triangle_contains(const WorldPoint& p, const std::array<float, 3>& a,
                       const std::array<float, 3>& b, const std::array<float, 3>& c) {
    const auto sub = [](const auto& x, const auto& y) {
        return WorldPoint{double(x[0]) - double(y[0]), double(x[1]) - double(y[1]),
                          double(x[2]) - double(y[2])};
    };
    const auto cross = [](const WorldPoint& x, const WorldPoint& y) {
        return WorldPoint{x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2],
                          x[0] * y[1] - x[1] * y[0]};
    };
    const auto dot = [](const WorldPoint& x, const WorldPoint& y) {
        return x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
    };
    const WorldPoint n = cross(sub(b, a), sub(c, a));
    return dot(cross(sub(b, a), sub(p, a)), n) >= -1e-12 &&
           dot(cross(sub(c, b), sub(p, b)), n) >= -1e-12 &&
           dot(cross(sub(a, c), sub(p, c)), n) >= -1e-12;
}

TEST(SliceGrid, LinearFieldValuesEqualTheFormulaAtEveryVertexOfAnObliquePlane) {
    const auto g = linear_cube();
    const WorldPoint origin{0.013, -0.021, 0.007};
    const WorldPoint normal{1.0, 2.0, 3.0};
    const auto slice = slice_grid(g, origin, normal);
    ASSERT_GT(slice.vertices.size(), 1000U);
    ASSERT_EQ(slice.values.size(), slice.vertices.size());
    ASSERT_GT(slice.triangles.size(), 1000U);
    for (std::size_t v = 0; v < slice.vertices.size(); ++v) {
        const auto& p = slice.vertices[v];
        const double truth = linear_field(p);
        ASSERT_NEAR(slice.values[v], truth, float_tolerance(truth)) << "vertex " << v;
        ASSERT_NEAR(plane_distance(p, origin, normal), 0.0, 1e-6) << "vertex " << v;
    }
}

TEST(SliceGrid, KeepsExactlyThePointsWhoseEightVoxelsAreActive) {
    const auto g = linear_cube();
    const WorldPoint origin{0.013, -0.021, 0.007};
    const WorldPoint normal{1.0, 2.0, 3.0};
    const auto slice = slice_grid(g, origin, normal);
    // Soundness: each vertex's eight surrounding voxels are active.
    for (const auto& p : slice.vertices) {
        const std::int32_t i = std::int32_t(std::floor(p[0] / kH));
        const std::int32_t j = std::int32_t(std::floor(p[1] / kH));
        const std::int32_t k = std::int32_t(std::floor(p[2] / kH));
        for (int c = 0; c < 8; ++c) {
            ASSERT_TRUE(g.active(i + (c >> 2), j + ((c >> 1) & 1), k + (c & 1)));
        }
    }
    // Completeness: a point of the plane further than a lattice square's diagonal (√2 h) inside
    // the cube of voxel centres lies in some triangle. Random points of the plane, by brute force.
    const WorldPoint n = unit(normal);
    const WorldPoint a = unit({n[1], -n[0], 0.0});
    const WorldPoint b{n[1] * a[2] - n[2] * a[1], n[2] * a[0] - n[0] * a[2],
                       n[0] * a[1] - n[1] * a[0]};
    const double inner = 20 * kH - std::sqrt(2.0) * kH - 1e-9;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> coordinate(-1.8, 1.8);
    int tested = 0;
    while (tested < 300) {
        const double s = coordinate(rng);
        const double t = coordinate(rng);
        const WorldPoint p{origin[0] + s * a[0] + t * b[0], origin[1] + s * a[1] + t * b[1],
                           origin[2] + s * a[2] + t * b[2]};
        if (std::abs(p[0]) > inner || std::abs(p[1]) > inner || std::abs(p[2]) > inner) {
            continue;
        }
        ++tested;
        bool covered = false;
        for (const auto& tri : slice.triangles) {
            if (triangle_contains(p, slice.vertices[tri[0]], slice.vertices[tri[1]],
                                  slice.vertices[tri[2]])) {
                covered = true;
                break;
            }
        }
        ASSERT_TRUE(covered) << "(" << p[0] << ", " << p[1] << ", " << p[2] << ")";
    }
}

TEST(SliceGrid, AxisAlignedPlaneOverABoxHasTheCountedLattice) {
    // Voxels i 0..9, j 0..5, k 0..7; the plane z = 3.5 h. Lattice points at x = (a + 1/4) h keep
    // their floor voxel a and a + 1 active for a in 0..8: 9 × 5 points, 8 × 4 squares.
    const auto g = testing::scalar_grid("box", kH, {{grid::Coord{0, 0, 0}, {9, 5, 7}}}, everywhere,
                                        [](const WorldPoint& p) { return linear_field(p); });
    const auto slice = slice_grid(g, {0.25 * kH, 0.25 * kH, 3.5 * kH}, {0.0, 0.0, 2.0});
    EXPECT_EQ(slice.vertices.size(), 45U);
    EXPECT_EQ(slice.triangles.size(), 64U);
    for (std::size_t v = 0; v < slice.vertices.size(); ++v) {
        EXPECT_FLOAT_EQ(slice.vertices[v][2], float(3.5 * kH));
        EXPECT_NEAR(slice.values[v], linear_field(slice.vertices[v]), 1e-5);
    }
    // Triangles face along the normal: (b − a) × (c − a) has a positive z.
    for (const auto& t : slice.triangles) {
        const auto& p = slice.vertices;
        const double z = (p[t[1]][0] - p[t[0]][0]) * (p[t[2]][1] - p[t[0]][1]) -
                         (p[t[1]][1] - p[t[0]][1]) * (p[t[2]][0] - p[t[0]][0]);
        EXPECT_GT(z, 0.0);
    }
    EXPECT_TRUE(slice_grid(g, {0.0, 0.0, 20 * kH}, {0.0, 0.0, 1.0}).vertices.empty());
}

TEST(SliceGrid, SparseGridCostsOnlyItsLeaves) {
    // Two 8³ blocks a million voxels apart in x and y: a dense lattice over their bounds would
    // hold 10¹² points; the slice must hold each block's 7 × 7 and be quick.
    const auto g = testing::scalar_grid(
        "sparse", kH,
        {{grid::Coord{0, 0, 0}, {7, 7, 7}},
         {grid::Coord{1 << 20, 1 << 20, 0}, {(1 << 20) + 7, (1 << 20) + 7, 7}}},
        everywhere, [](const WorldPoint& p) { return p[2]; });
    const auto start = std::chrono::steady_clock::now();
    const auto slice = slice_grid(g, {0.5 * kH, 0.5 * kH, 2.5 * kH}, {0.0, 0.0, 1.0});
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(slice.vertices.size(), 2U * 7 * 7);
    EXPECT_EQ(slice.triangles.size(), 2U * 2 * 6 * 6);
    EXPECT_LT(seconds, 1.0);
}

TEST(SliceGrid, VectorGridGivesMagnitudes) {
    // v = (3g, 4g, 0) with g = linear_field > 0 on the cube: |v| = 5 g.
    const auto g =
        testing::formula_grid("velocity", kH, {{grid::Coord{-20, -20, -20}, {20, 20, 20}}}, 3,
                              everywhere, [](const WorldPoint& p) {
                                  const double f = linear_field(p) + 6.0;
                                  return std::array<float, 3>{float(3 * f), float(4 * f), 0.0f};
                              });
    const auto slice = slice_grid(g, {0.0, 0.1, 0.0}, {0.3, -1.0, 0.2});
    ASSERT_GT(slice.vertices.size(), 1000U);
    for (std::size_t v = 0; v < slice.vertices.size(); ++v) {
        const double truth = 5.0 * (linear_field(slice.vertices[v]) + 6.0);
        ASSERT_NEAR(slice.values[v], truth, 4 * float_tolerance(truth));
    }
}

TEST(SliceGrid, RefusesAZeroNormal) {
    EXPECT_THROW((void)slice_grid(linear_cube(), {0, 0, 0}, {0, 0, 0}), ValueError);
}

TEST(ContourSlice, LinearFieldContoursLieOnTheAnalyticLine) {
    const WorldPoint origin{0.013, -0.021, 0.007};
    const WorldPoint normal{1.0, 2.0, 3.0};
    const auto slice = slice_grid(linear_cube(), origin, normal);
    const std::vector<float> levels{-0.5f, 0.3f, 1.0f, 2.5f};
    const auto lines = contour_slice(slice, levels);
    ASSERT_GE(lines.line_starts.size(), levels.size() + 1);
    ASSERT_EQ(lines.line_starts.back(), lines.points.size());
    // Lines come level by level; each point is on its level's line (f = level, in the plane).
    std::size_t level = 0;
    for (std::size_t n = 0; n + 1 < lines.line_starts.size(); ++n) {
        const auto first = lines.line_starts[n];
        const auto end = lines.line_starts[n + 1];
        ASSERT_GE(end - first, 2U);
        while (level < levels.size() &&
               std::abs(linear_field(lines.points[first]) - levels[level]) > 1e-4) {
            ++level;
        }
        ASSERT_LT(level, levels.size()) << "line " << n << " is on no level";
        for (auto p = first; p < end; ++p) {
            ASSERT_NEAR(linear_field(lines.points[p]), levels[level], float_tolerance(8.0));
            ASSERT_NEAR(plane_distance(lines.points[p], origin, normal), 0.0, 1e-6);
            if (p > first) {
                const auto& a = lines.points[p - 1];
                const auto& b = lines.points[p];
                const double step = std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
                ASSERT_LE(step, std::sqrt(2.0) * kH + 1e-6) << "a gap in line " << n;
            }
        }
    }
    // A straight line across the convex section: one polyline per level, joined, not segments.
    EXPECT_EQ(lines.line_starts.size() - 1, levels.size());
}

TEST(ContourSlice, RadialFieldContoursAreClosedCirclesOfTheAnalyticRadius) {
    // f = −|p|² on the plane z = 0.2: level −ρ² is the circle of radius √(ρ² − 0.04) round the
    // z axis. The plane holds voxel centres, so the slice's values are exact; marching triangles
    // interpolates linearly along edges up to the diagonal √2 h long, where −|p|² departs from its
    // chord by up to (√2 h)²/4 = h²/2: the crossing moves by up to h²/(4ρ) in radius.
    const auto g = testing::scalar_grid(
        "radial", kH, {{grid::Coord{-20, -20, -20}, {20, 20, 20}}}, everywhere,
        [](const WorldPoint& p) { return -(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]); });
    const auto slice = slice_grid(g, {0.0, 0.0, 0.2}, {0.0, 0.0, 1.0});
    const std::vector<double> radii{0.3, 0.55, 0.8};
    std::vector<float> levels;
    levels.reserve(radii.size());
    for (const double rho : radii) {
        levels.push_back(float(-rho * rho));
    }
    const auto lines = contour_slice(slice, levels);
    ASSERT_EQ(lines.line_starts.size(), radii.size() + 1);
    for (std::size_t n = 0; n < radii.size(); ++n) {
        const auto first = lines.line_starts[n];
        const auto last = lines.line_starts[n + 1] - 1;
        EXPECT_EQ(lines.points[first], lines.points[last]) << "circle " << n << " is not closed";
        const double radius = std::sqrt(radii[n] * radii[n] - 0.04);
        EXPECT_GT(last - first, 2 * 3.14 * radius / kH);
        for (auto p = first; p <= last; ++p) {
            const auto& q = lines.points[p];
            EXPECT_NEAR(std::hypot(q[0], q[1]), radius, kH * kH / (4 * radius) + 1e-6);
            EXPECT_NEAR(q[2], 0.2, 1e-6);
        }
    }
}

TEST(ContourSlice, NoLinesForALevelOutsideTheValues) {
    const auto slice = slice_grid(linear_cube(), {0.0, 0.0, 0.0}, {0.0, 0.0, 1.0});
    const auto lines = contour_slice(slice, {100.0f});
    EXPECT_TRUE(lines.points.empty());
    EXPECT_EQ(lines.line_starts, std::vector<std::uint32_t>{0});
}

}  // namespace
}  // namespace granary::continuum
