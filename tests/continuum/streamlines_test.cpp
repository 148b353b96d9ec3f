// Streamlines held to analytic truths: a rigid rotation closes on itself at constant radius and
// takes 2π/ω a revolution; a uniform field gives straight lines of exactly the maximum length;
// lines stop where the field ends (the 8-active-corner rule) and where the speed falls to the
// minimum, with the time integral of 1/|v| exact there; backward retraces forward. The .vtp is
// read back by VTK (tests/continuum/streamlines_vtk_check.py).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>

#include "core/error.h"
#include "filters/continuum/streamline_seeds.h"
#include "filters/continuum/streamline_vtp.h"
#include "filters/continuum/streamlines.h"
#include "tests/continuum/streamline_fields.h"
#include "tests/support/child_process.h"
#include "tests/support/scratch.h"
#include "tests/support/skip_policy.h"

namespace granary::filters {
namespace {

using testing::RotationField;
using testing::Vec3;

double distance(const Vec3& a, const Vec3& b) {
    return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

// Where the line crosses the half-plane through the seed from the axis, counter-clockwise
// (angle 0 relative to the seed), each interpolated along its segment, with the time there.
struct Crossing {
    Vec3 point;
    double time;
};
std::vector<Crossing> seed_crossings(const Streamline& line, const RotationField& f) {
    const auto& s = line.points.front();
    const double a0 = std::atan2(s[1] - f.cy, s[0] - f.cx);
    auto angle = [&](const Vec3& p) {  // in (-π, π], 0 at the seed
        return std::remainder(std::atan2(p[1] - f.cy, p[0] - f.cx) - a0, 2 * std::numbers::pi);
    };
    std::vector<Crossing> out;
    for (std::size_t i = 1; i + 1 < line.points.size(); ++i) {
        const double u = angle(line.points[i]);
        const double w = angle(line.points[i + 1]);
        if (u < 0.0 && w >= 0.0 && w - u < 1.0) {
            const double t = -u / (w - u);
            Vec3 p{};
            for (int a = 0; a < 3; ++a) {
                p[a] = line.points[i][a] + t * (line.points[i + 1][a] - line.points[i][a]);
            }
            out.push_back({p, line.time[i] + t * (line.time[i + 1] - line.time[i])});
        }
    }
    return out;
}

StreamlineOptions forward_only(double max_length) {
    StreamlineOptions o;
    o.direction = Direction::forward;
    o.max_length = max_length;
    o.max_steps = 1'000'000;
    return o;
}

TEST(RigidRotation, EveryLineClosesOnItselfAtConstantRadius) {
    const RotationField f;
    const auto field = f.grid();
    const auto seeds = line_seeds({f.cx + 1.3, f.cy, 0.03}, {f.cx + 3.6, f.cy, 0.03}, 6);
    const int revolutions = 3;
    const double max_length = revolutions * 2 * std::numbers::pi * 3.6 * 1.01;
    const auto set = trace_streamlines(field, seeds, forward_only(max_length));
    ASSERT_EQ(set.lines.size(), seeds.size());
    double worst_closure = 0.0;  // per revolution, relative to the radius
    for (const auto& line : set.lines) {
        const double r0 = f.radius(line.points.front());
        double worst_radius = 0.0;
        for (const auto& p : line.points) {
            worst_radius = std::max(worst_radius, std::abs(f.radius(p) - r0));
            EXPECT_NEAR(p[2], 0.03, 1e-9);
        }
        EXPECT_LE(worst_radius, 1e-3 * r0 * revolutions) << "seed " << line.seed;
        const auto crossings = seed_crossings(line, f);
        ASSERT_GE(crossings.size(), 3U) << "seed " << line.seed;
        for (std::size_t n = 0; n < crossings.size(); ++n) {
            const double closure = distance(crossings[n].point, line.points.front());
            worst_closure = std::max(worst_closure, closure / r0 / static_cast<double>(n + 1));
            EXPECT_LE(closure, 1e-3 * r0 * static_cast<double>(n + 1))
                << "seed " << line.seed << " revolution " << n + 1;
            const double period = 2 * std::numbers::pi / f.omega;
            EXPECT_NEAR(crossings[n].time, period * static_cast<double>(n + 1), 1e-3 * period);
        }
        EXPECT_EQ(line.reason, Termination::out_of_length);
        EXPECT_NEAR(line.length, max_length, 1e-9 * max_length);
    }
    RecordProperty("worst_closure_per_revolution", fmt::format("{:.3g}", worst_closure));
}

TEST(RigidRotation, BackwardRetracesForward) {
    const RotationField f;
    const auto field = f.grid();
    const Vec3 seed{f.cx + 2.2, f.cy + 0.4, -0.07};
    const double length = 5.0;
    const auto forward = trace_streamline(field, seed, 0, false, forward_only(length));
    ASSERT_EQ(forward.reason, Termination::out_of_length);
    const auto back = trace_streamline(field, forward.points.back(), 0, true, forward_only(length));
    ASSERT_EQ(back.reason, Termination::out_of_length);
    EXPECT_LE(distance(back.points.back(), seed), 1e-6);
    EXPECT_NEAR(back.time.back(), -forward.time.back(), 1e-6 * forward.time.back());
    // Every point of the backward line lies on the forward line's circle, sweeping back.
    for (const auto& p : back.points) {
        EXPECT_NEAR(f.radius(p), f.radius(seed), 1e-6);
    }
}

TEST(BothDirections, EveryForwardLineThenEveryBackwardOneWithSignedTime) {
    const RotationField f;
    const auto field = f.grid();
    const std::vector<Point3> seeds{
        {f.cx + 2.0, f.cy, 0.0}, {100.0, 0.0, 0.0}, {f.cx, f.cy + 3.0, 0.1}};
    StreamlineOptions o;
    o.max_length = 2.0;
    const auto set = trace_streamlines(field, seeds, o);
    ASSERT_EQ(set.lines.size(), 4U);
    EXPECT_EQ(set.dead_seeds, 1U);                       // the seed outside the grid
    const std::uint32_t expected_seed[] = {0, 2, 0, 2};  // as vtkStreamTracer orders them
    for (std::size_t i = 0; i < 4; ++i) {
        const auto& line = set.lines[i];
        EXPECT_EQ(line.seed, expected_seed[i]);
        EXPECT_EQ(line.backward, i >= 2);
        EXPECT_GT(line.backward ? -line.time.back() : line.time.back(), 0.0);
        // Backward runs clockwise: the sign of the cross product of seed and next point.
        const auto& a = line.points[0];
        const auto& b = line.points[1];
        const double turn = (a[0] - f.cx) * (b[1] - f.cy) - (a[1] - f.cy) * (b[0] - f.cx);
        EXPECT_EQ(turn < 0.0, line.backward);
    }
}

// v = (1, 2, 0.5) everywhere in a box of 48³ voxels.
grid::VoxelGrid uniform_field(const Vec3& v, double h, int n) {
    auto topology = testing::make_topology(h, {0, 0, 0}, {n - 1, n - 1, n - 1},
                                           [](const Vec3&) { return true; });
    return testing::fill_grid("velocity", topology, 3, [&](const Vec3&) { return v; });
}

TEST(UniformField, StraightLinesOfExactlyTheMaximumLength) {
    const Vec3 v{1.0, 2.0, 0.5};
    const double speed = std::hypot(v[0], v[1], v[2]);
    const auto field = uniform_field(v, 0.25, 48);
    const auto seeds = plane_seeds({4.0, 3.0, 6.0}, {0.0, 0.0, 1.0}, 2.0, 3);
    for (const double length : {1.0, 2.345, 3.7}) {
        const auto set = trace_streamlines(field, seeds, forward_only(length));
        ASSERT_EQ(set.lines.size(), seeds.size());
        for (const auto& line : set.lines) {
            const auto& s = line.points.front();
            for (const auto& p : line.points) {
                // Distance from the line through the seed along v.
                const Vec3 d{p[0] - s[0], p[1] - s[1], p[2] - s[2]};
                const double along = (d[0] * v[0] + d[1] * v[1] + d[2] * v[2]) / speed;
                EXPECT_NEAR(std::hypot(d[0], d[1], d[2]), along, 1e-9);
            }
            EXPECT_NEAR(distance(line.points.back(), s), length, 1e-9 * length);
            EXPECT_EQ(line.reason, Termination::out_of_length);
            EXPECT_NEAR(line.time.back(), length / speed, 1e-9);
        }
    }
}

TEST(UniformField, MaximumStepsEndALine) {
    const auto field = uniform_field({1.0, 0.0, 0.0}, 1.0, 48);
    auto o = forward_only(40.0);
    o.max_steps = 7;
    const auto line = trace_streamline(field, {3.0, 5.0, 5.0}, 0, false, o);
    EXPECT_EQ(line.reason, Termination::out_of_steps);
    EXPECT_EQ(line.points.size(), 8U);
}

TEST(FieldBoundary, LinesEndWithinTheMinimumStepOfWhereEightCornersAreActive) {
    const double h = 0.5;
    const int n = 40;
    // Voxel (25, 10, 10) is inactive: every cell that has it as a corner, x in [24h, 26h],
    // is outside the field.
    auto topology = testing::make_topology(h, {0, 0, 0}, {n, 20, 20}, [&](const Vec3& p) {
        return !(std::lround(p[0] / h) == 25 && std::lround(p[1] / h) == 10 &&
                 std::lround(p[2] / h) == 10);
    });
    const auto field = testing::fill_grid("velocity", topology, 3, [](const Vec3&) {
        return Vec3{1.0, 0.0, 0.0};
    });
    auto o = forward_only(100.0);
    const double min_step = o.min_step * h;
    // Through the hole's cells, and beside them (y between voxels 5 and 6): to the grid's end.
    const auto blocked = trace_streamline(field, {2.0, 10.2 * h, 9.7 * h}, 0, false, o);
    EXPECT_EQ(blocked.reason, Termination::out_of_domain);
    EXPECT_LE(blocked.points.back()[0], 24 * h);
    EXPECT_GE(blocked.points.back()[0], 24 * h - min_step - 1e-9);
    const auto open = trace_streamline(field, {2.0, 5.5 * h, 9.7 * h}, 0, false, o);
    EXPECT_EQ(open.reason, Termination::out_of_domain);
    EXPECT_LE(open.points.back()[0], n * h);
    EXPECT_GE(open.points.back()[0], n * h - min_step - 1e-9);
    // A seed outside the field is a one-point line.
    const auto outside = trace_streamline(field, {-1.0, 5.0, 5.0}, 0, false, o);
    EXPECT_EQ(outside.points.size(), 1U);
    EXPECT_EQ(outside.reason, Termination::out_of_domain);
}

TEST(MinimumSpeed, StopsJustBeforeTheSpeedFallsToItWithTheExactTime) {
    // v = (a − b x, 0, 0): the speed reaches S at x* = (a − S) / b, and the time from x0 to x is
    // ln((a − b x0) / (a − b x)) / b.
    const double a = 1.0;
    const double b = 0.02;
    const double h = 0.5;
    auto topology =
        testing::make_topology(h, {0, 0, 0}, {96, 8, 8}, [](const Vec3&) { return true; });
    const auto field = testing::fill_grid("velocity", topology, 3, [&](const Vec3& p) {
        return Vec3{a - b * p[0], 0.0, 0.0};
    });
    for (const double s : {0.5, 0.31}) {
        auto o = forward_only(100.0);
        o.min_speed = s;
        const double x0 = 2.0;
        const auto line = trace_streamline(field, {x0, 2.0, 2.0}, 0, false, o);
        const double x_star = (a - s) / b;
        EXPECT_EQ(line.reason, Termination::stagnation);
        const double x = line.points.back()[0];
        EXPECT_LE(x, x_star);
        EXPECT_GE(x, x_star - o.min_step * h - 1e-9);
        EXPECT_GT(a - b * x, s);
        const double exact = std::log((a - b * x0) / (a - b * x)) / b;
        EXPECT_NEAR(line.time.back(), exact, 1e-6 * exact);
    }
}

TEST(Options, OutOfRangeValuesAreNamed) {
    StreamlineOptions o;
    o.min_step = 1.0;
    o.max_step = 0.5;
    EXPECT_THROW(check_options(o), ValueError);
    o = {};
    o.tolerance = 0.0;
    EXPECT_THROW(check_options(o), ValueError);
    o = {};
    o.max_steps = 0;
    EXPECT_THROW(check_options(o), ValueError);
    const RotationField f;
    auto scalar = f.grid();
    scalar.components = 1;
    scalar.values.resize(scalar.values.size() / 3);
    const std::vector<Point3> seeds{{2.0, 0.0, 0.0}};
    EXPECT_THROW((void)trace_streamlines(scalar, seeds, {}), ValueError);
}

TEST(Seeds, LinePlaneAndPointsFile) {
    const auto line = parse_seeds("line:0,0,0:1,2,3:3");
    ASSERT_EQ(line.size(), 3U);
    EXPECT_EQ(line[1], (Point3{0.5, 1.0, 1.5}));
    EXPECT_EQ(line[2], (Point3{1.0, 2.0, 3.0}));
    EXPECT_EQ(parse_seeds("line:0,0,0:2,2,2:1").front(), (Point3{1.0, 1.0, 1.0}));
    const auto plane = parse_seeds("plane:1,2,3:0,0,2:4:5");
    ASSERT_EQ(plane.size(), 25U);
    for (const auto& p : plane) {
        EXPECT_DOUBLE_EQ(p[2], 3.0);
        EXPECT_LE(std::abs(p[0] - 1.0), 2.0 + 1e-12);
        EXPECT_LE(std::abs(p[1] - 2.0), 2.0 + 1e-12);
    }
    EXPECT_NEAR(distance(plane.front(), plane.back()), 4.0 * std::sqrt(2.0), 1e-12);
    // A tilted plane: every point is in it.
    for (const auto& p : plane_seeds({0, 0, 0}, {1, 1, 0}, 1.0, 3)) {
        EXPECT_NEAR(p[0] + p[1], 0.0, 1e-12);
    }
    const auto file = granary::testing::scratch_path("seeds.csv");
    std::ofstream(file) << "x,y,z\n# a comment\n1,2,3\n\n 4.5\t5 ;6\n+7 8 -9e-1\n";
    const auto points = parse_seeds("points:" + file.string());
    ASSERT_EQ(points.size(), 3U);
    EXPECT_EQ(points[1], (Point3{4.5, 5.0, 6.0}));
    EXPECT_EQ(points[2], (Point3{7.0, 8.0, -0.9}));
}

TEST(Seeds, MistakesAreValueOrFormatErrors) {
    for (const char* bad :
         {"line:0,0,0:1,1,1", "line:0,0:1,1,1:3", "line:0,0,0:1,1,1:0", "plane:0,0,0:0,0,0:1:3",
          "plane:0,0,0:0,0,1:-1:3", "cube:1", "points:", "line"}) {
        EXPECT_THROW((void)parse_seeds(bad), ValueError) << bad;
    }
    const auto file = granary::testing::scratch_path("bad-seeds.xyz");
    std::ofstream(file) << "1 2 3\n4 5\n";
    try {
        (void)read_seed_points(file);
        FAIL() << "two numbers were taken for a point";
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("2 numbers"), std::string::npos) << e.what();
    }
    EXPECT_THROW((void)read_seed_points(file.string() + ".absent"), IoError);
}

TEST(StreamlinesVtp, VtkReadsTheLinesTheirArraysAndTheSampledGrid) {
    if (granary::testing::run_command("/usr/bin/python3 -c 'import vtk' 2>/dev/null").rc != 0) {
        GRANARY_SKIP_UNLESS_REQUIRED("/usr/bin/python3 with vtk is absent");
    }
    const RotationField f;
    const auto field = f.grid();
    // density = 1 + x + 2y: linear, so trilinear samples are exact where 8 corners are active.
    const auto density = testing::fill_grid("density", field.topology, 1, [](const Vec3& p) {
        return Vec3{1.0 + p[0] + 2.0 * p[1], 0.0, 0.0};
    });
    const auto seeds = line_seeds({f.cx + 1.3, f.cy, 0.0}, {f.cx + 3.6, f.cy, 0.0}, 4);
    StreamlineOptions o;
    o.max_length = 2 * std::numbers::pi * 1.3 * 1.2;
    const auto set = trace_streamlines(field, seeds, o);
    const auto path = granary::testing::scratch_path("rotation.vtp");
    write_streamlines_vtp(path, set.lines, "velocity",
                          {{"density", sample_along(density, set.lines)}});
    const auto r = granary::testing::run_command(fmt::format(
        "/usr/bin/python3 {}/tests/continuum/streamlines_vtk_check.py {} --omega {} --center "
        "{},{} --seeds {} --direction both --density density 2>&1",
        GRANARY_SOURCE_DIR, path.string(), f.omega, f.cx, f.cy, seeds.size()));
    EXPECT_EQ(r.rc, 0) << r.output;
}

TEST(StreamlinesVtp, ASampledFieldMustFitThePoints) {
    const RotationField f;
    const auto set = trace_streamlines(f.grid(), line_seeds({2, 0, 0}, {3, 0, 0}, 2), {});
    const auto path = granary::testing::scratch_path("bad.vtp");
    EXPECT_THROW(write_streamlines_vtp(path, set.lines, "velocity", {{"density", {1.0f}}}),
                 ValueError);
    EXPECT_THROW(write_streamlines_vtp(path, set.lines, "velocity", {{"speed", {}}}), ValueError);
}

}  // namespace
}  // namespace granary::filters
