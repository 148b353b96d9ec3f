// The fluid overlay against independent truths: single cells of each type with linear fields
// (which isoparametric interpolation reproduces exactly) and a distorted hexahedron whose map
// inverts in closed form, so that a trilinear field's value at any voxel centre is known; then
// the spouted bed's CFD mesh through a real store, against its analytic gas velocity, with an
// error bound per voxel from the cell's edge lengths and the field's curvature.
#include "filters/continuum/fluid_resample.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <numbers>

#include "converters/ensight_to_store.h"
#include "core/error.h"
#include "formats/store/store_reader.h"
#include "tests/support/scratch.h"
#include "tools/generate/run_writer.h"
#include "tools/generate/spouted_bed.h"

namespace granary::continuum {
namespace {

namespace fs = std::filesystem;
using Vec3 = std::array<double, 3>;
using Field = std::function<double(const Vec3&)>;

// A part of one element block, with a scalar and a vector node variable from `scalar` and
// (scalar, 2·scalar − 1, −scalar) of the node positions.
store::PartStep one_block_part(const std::string& type, const std::vector<Vec3>& nodes,
                               std::vector<std::int32_t> connectivity, std::uint64_t count,
                               const Field& scalar) {
    store::PartStep p;
    p.number = 3;
    p.name = "cells";
    p.values.resize(2);
    for (const auto& x : nodes) {
        p.xyz.insert(p.xyz.end(), {static_cast<float>(x[0]), static_cast<float>(x[1]),
                                   static_cast<float>(x[2])});
        // Values from the float node position, as the resampling sees the nodes.
        const Vec3 xf{static_cast<float>(x[0]), static_cast<float>(x[1]), static_cast<float>(x[2])};
        const double f = scalar(xf);
        p.values[0].push_back(static_cast<float>(f));
        p.values[1].insert(p.values[1].end(), {static_cast<float>(f), static_cast<float>(2 * f - 1),
                                               static_cast<float>(-f)});
    }
    p.elements.push_back({type, count, std::move(connectivity), {}, {}});
    return p;
}

const std::vector<store::PartVariableInfo> kNodeVariables{{"pressure", 1, false},
                                                          {"velocity", 3, false}};

double linear(const Vec3& x) {
    return 1.5 + 2.0 * x[0] - 3.0 * x[1] + 0.5 * x[2];
}

// Every voxel centre in [lo, hi]: active exactly where `inside` says (centres within `margin`
// of the boundary, where rounding decides, are passed over), with the value `truth` gives.
struct Expectation {
    std::function<double(const Vec3&)> inside;  // signed distance-like: > 0 inside
    Field truth;
    double margin = 1e-6;
    double tolerance = 1e-6;
};

std::size_t check_voxels(const std::vector<grid::VoxelGrid>& grids, const Vec3& lo, const Vec3& hi,
                         const Expectation& e) {
    const double h = grids.at(0).voxel_size();
    std::size_t inside = 0;
    for (auto i = static_cast<std::int32_t>(std::floor(lo[0] / h)); i * h <= hi[0]; ++i) {
        for (auto j = static_cast<std::int32_t>(std::floor(lo[1] / h)); j * h <= hi[1]; ++j) {
            for (auto k = static_cast<std::int32_t>(std::floor(lo[2] / h)); k * h <= hi[2]; ++k) {
                const Vec3 p{i * h, j * h, k * h};
                const double side = e.inside(p);
                if (std::abs(side) < e.margin) {
                    continue;
                }
                EXPECT_EQ(grids[0].active(i, j, k), side > 0) << p[0] << " " << p[1] << " " << p[2];
                if (side <= 0) {
                    continue;
                }
                ++inside;
                const double f = e.truth(p);
                EXPECT_NEAR(grids[0].voxel(i, j, k), f, e.tolerance * (1 + std::abs(f)));
                EXPECT_NEAR(grids[1].voxel(i, j, k, 1), 2 * f - 1,
                            e.tolerance * (1 + 2 * std::abs(f)));
                EXPECT_NEAR(grids[1].voxel(i, j, k, 2), -f, e.tolerance * (1 + std::abs(f)));
            }
        }
    }
    return inside;
}

TEST(FluidResample, HexahedronReproducesALinearFieldAndItsExactExtent) {
    const Vec3 lo{0.1234, -0.2345, 0.3141};
    const Vec3 hi{0.8765, 0.5432, 1.0011};
    std::vector<Vec3> nodes;
    for (const auto& c : {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{1, 1, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1},
                          Vec3{1, 0, 1}, Vec3{1, 1, 1}, Vec3{0, 1, 1}}) {
        nodes.push_back({lo[0] + c[0] * (hi[0] - lo[0]), lo[1] + c[1] * (hi[1] - lo[1]),
                         lo[2] + c[2] * (hi[2] - lo[2])});
    }
    const auto part = one_block_part("hexa8", nodes, {0, 1, 2, 3, 4, 5, 6, 7}, 1, linear);
    const auto grids = resample_fluid_part(part, kNodeVariables, 0.05);
    ASSERT_EQ(grids.size(), 2u);
    EXPECT_EQ(grids[0].name, "fluid_pressure");
    EXPECT_EQ(grids[0].components, 1);
    EXPECT_EQ(grids[1].name, "fluid_velocity");
    EXPECT_EQ(grids[1].components, 3);
    EXPECT_EQ(grids[0].topology, grids[1].topology);
    grids[0].validate();
    grids[1].validate();
    Expectation e;
    e.inside = [&](const Vec3& p) {
        double d = 1.0;
        for (int a = 0; a < 3; ++a) {
            d = std::min({d, p[a] - lo[a], hi[a] - p[a]});
        }
        return d;
    };
    e.truth = linear;
    const Vec3 far_lo{-0.2, -0.5, 0.0};
    const Vec3 far_hi{1.2, 0.8, 1.3};
    const std::size_t inside = check_voxels(grids, far_lo, far_hi, e);
    // Centres 0.15..0.85, −0.20..0.50, 0.35..1.00: 15 × 15 × 14.
    EXPECT_EQ(inside, 15u * 15u * 14u);
    EXPECT_EQ(grids[0].topology->active_voxel_count(), inside);
}

// Four tetrahedron corners and their barycentric coordinates of p, by signed volumes.
double tetra_volume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    const Vec3 u{b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const Vec3 v{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const Vec3 w{d[0] - a[0], d[1] - a[1], d[2] - a[2]};
    return (u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
            u[2] * (v[0] * w[1] - v[1] * w[0])) /
           6.0;
}

TEST(FluidResample, TetrahedronReproducesALinearFieldAndItsExactExtent) {
    const std::vector<Vec3> x{
        {0.03, 0.07, -0.02}, {1.11, 0.13, 0.05}, {0.21, 0.97, 0.11}, {0.37, 0.29, 0.89}};
    const auto part = one_block_part("tetra4", x, {0, 1, 2, 3}, 1, linear);
    const auto grids = resample_fluid_part(part, kNodeVariables, 0.04);
    const double volume = tetra_volume(x[0], x[1], x[2], x[3]);
    ASSERT_GT(volume, 0.0);
    Expectation e;
    // The smallest barycentric coordinate: > 0 inside.
    e.inside = [&](const Vec3& p) {
        return std::min({tetra_volume(p, x[1], x[2], x[3]), tetra_volume(x[0], p, x[2], x[3]),
                         tetra_volume(x[0], x[1], p, x[3]), tetra_volume(x[0], x[1], x[2], p)}) /
               volume;
    };
    e.truth = linear;
    const std::size_t inside = check_voxels(grids, {-0.1, -0.1, -0.1}, {1.2, 1.1, 1.0}, e);
    // The centres inside number about volume / h³.
    EXPECT_NEAR(static_cast<double>(inside), volume / (0.04 * 0.04 * 0.04),
                0.1 * volume / (0.04 * 0.04 * 0.04));
    EXPECT_EQ(grids[0].topology->active_voxel_count(), inside);
}

TEST(FluidResample, PrismAndPyramidReproduceALinearField) {
    // A right prism over the triangle (0,0) (1,0) (0,1), z in [0.1, 0.9]; inside: x, y > 0,
    // x + y < 1, z in the range.
    const std::vector<Vec3> prism{{0, 0, 0.1}, {1, 0, 0.1}, {0, 1, 0.1},
                                  {0, 0, 0.9}, {1, 0, 0.9}, {0, 1, 0.9}};
    const auto p6 = one_block_part("penta6", prism, {0, 1, 2, 3, 4, 5}, 1, linear);
    Expectation e;
    e.inside = [](const Vec3& p) {
        return std::min({p[0], p[1], 1.0 - p[0] - p[1], p[2] - 0.1, 0.9 - p[2]});
    };
    e.truth = linear;
    const auto g6 = resample_fluid_part(p6, kNodeVariables, 0.0625);
    EXPECT_GT(check_voxels(g6, {-0.2, -0.2, 0.0}, {1.2, 1.2, 1.0}, e), 500u);

    // A square pyramid: base [0, 1]² at z = 0, apex (0.5, 0.5, 0.8); inside: z > 0 and
    // |x − ½|, |y − ½| < ½ (1 − z/0.8).
    const std::vector<Vec3> pyramid{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 0.8}};
    const auto p5 = one_block_part("pyramid5", pyramid, {0, 1, 2, 3, 4}, 1, linear);
    e.inside = [](const Vec3& p) {
        const double half = 0.5 * (1.0 - p[2] / 0.8);
        return std::min({p[2], half - std::abs(p[0] - 0.5), half - std::abs(p[1] - 0.5)});
    };
    const auto g5 = resample_fluid_part(p5, kNodeVariables, 0.03);
    EXPECT_GT(check_voxels(g5, {-0.1, -0.1, -0.1}, {1.1, 1.1, 0.9}, e), 5000u);
}

// A distorted hexahedron whose trilinear map inverts in closed form: X(ξ) = (L ξ0 (1 + κ ξ1),
// W ξ1 (1 + μ ξ2), H ξ2), turned and moved by a rigid motion.
struct Distorted {
    static constexpr double L = 0.9, W = 0.7, H = 0.6, kappa = 0.6, mu = -0.35;
    static constexpr Vec3 shift{0.31, -0.17, 0.05};
    // Rotation by 0.5 rad about z then 0.3 rad about x.
    static Vec3 rotate(const Vec3& v, bool inverse) {
        const double a = inverse ? -0.5 : 0.5;
        const double b = inverse ? -0.3 : 0.3;
        const auto about_z = [a](const Vec3& p) {
            return Vec3{std::cos(a) * p[0] - std::sin(a) * p[1],
                        std::sin(a) * p[0] + std::cos(a) * p[1], p[2]};
        };
        const auto about_x = [b](const Vec3& p) {
            return Vec3{p[0], std::cos(b) * p[1] - std::sin(b) * p[2],
                        std::sin(b) * p[1] + std::cos(b) * p[2]};
        };
        return inverse ? about_z(about_x(v)) : about_x(about_z(v));
    }
    static Vec3 map(const Vec3& xi) {
        const Vec3 local{L * xi[0] * (1 + kappa * xi[1]), W * xi[1] * (1 + mu * xi[2]), H * xi[2]};
        const Vec3 r = rotate(local, false);
        return {r[0] + shift[0], r[1] + shift[1], r[2] + shift[2]};
    }
    static Vec3 inverse(const Vec3& p) {
        const Vec3 local = rotate({p[0] - shift[0], p[1] - shift[1], p[2] - shift[2]}, true);
        const double xi2 = local[2] / H;
        const double xi1 = local[1] / (W * (1 + mu * xi2));
        return {local[0] / (L * (1 + kappa * xi1)), xi1, xi2};
    }
};

TEST(FluidResample, DistortedHexahedronInterpolatesATrilinearFieldExactly) {
    constexpr int kCorner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                   {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    const double node_value[8] = {1.0, -2.0, 0.5, 3.0, -1.5, 2.5, 4.0, -0.25};
    std::vector<Vec3> nodes;
    for (const auto& c : kCorner) {
        nodes.push_back(Distorted::map({double(c[0]), double(c[1]), double(c[2])}));
    }
    // The trilinear field of the node values, at a reference point.
    const auto trilinear = [&](const Vec3& xi) {
        double f = 0.0;
        for (int a = 0; a < 8; ++a) {
            double n = 1.0;
            for (int d = 0; d < 3; ++d) {
                n *= kCorner[a][d] == 1 ? xi[d] : 1.0 - xi[d];
            }
            f += n * node_value[a];
        }
        return f;
    };
    // Node values given directly (not from a function of position).
    auto part = one_block_part("hexa8", nodes, {0, 1, 2, 3, 4, 5, 6, 7}, 1, linear);
    for (int a = 0; a < 8; ++a) {
        const auto f = static_cast<float>(node_value[a]);
        part.values[0][static_cast<std::size_t>(a)] = f;
        for (int c = 0; c < 3; ++c) {
            const float v = c == 0 ? f : c == 1 ? 2 * f - 1 : -f;
            part.values[1][3 * static_cast<std::size_t>(a) + static_cast<std::size_t>(c)] = v;
        }
    }
    const auto grids = resample_fluid_part(part, kNodeVariables, 0.025);
    Expectation e;
    e.inside = [](const Vec3& p) {
        const Vec3 xi = Distorted::inverse(p);
        return std::min({xi[0], xi[1], xi[2], 1 - xi[0], 1 - xi[1], 1 - xi[2]});
    };
    e.truth = [&](const Vec3& p) { return trilinear(Distorted::inverse(p)); };
    // The map's corners are floats: a position error of 3e-8 m moves ξ by about 5e-8.
    e.margin = 1e-6;
    e.tolerance = 2e-6;
    Vec3 lo{1e9, 1e9, 1e9};
    Vec3 hi{-1e9, -1e9, -1e9};
    for (const auto& x : nodes) {
        for (int d = 0; d < 3; ++d) {
            lo[d] = std::min(lo[d], x[d] - 0.1);
            hi[d] = std::max(hi[d], x[d] + 0.1);
        }
    }
    const std::size_t inside = check_voxels(grids, lo, hi, e);
    EXPECT_GT(inside, 20'000u);
    EXPECT_EQ(grids[0].topology->active_voxel_count(), inside);
}

TEST(FluidResample, ElementValuesAreConstantAndASharedFaceTakesTheFirstCell) {
    // Two unit cubes side by side in x, sharing the face x = 1, which holds voxel centres
    // (h = 0.25): they take the first cell's value.
    std::vector<Vec3> nodes;
    for (int k = 0; k <= 1; ++k) {
        for (int j = 0; j <= 1; ++j) {
            for (int i = 0; i <= 2; ++i) {
                nodes.push_back({double(i), double(j), double(k)});
            }
        }
    }
    const auto at = [](int i, int j, int k) { return k * 6 + j * 3 + i; };
    std::vector<std::int32_t> conn;
    for (int c = 0; c < 2; ++c) {
        conn.insert(conn.end(), {at(c, 0, 0), at(c + 1, 0, 0), at(c + 1, 1, 0), at(c, 1, 0),
                                 at(c, 0, 1), at(c + 1, 0, 1), at(c + 1, 1, 1), at(c, 1, 1)});
    }
    auto part = one_block_part("hexa8", nodes, conn, 2, linear);
    part.elements.insert(part.elements.begin(), {"quad4", 1, {0, 1, 4, 3}, {}, {}});
    part.values = {{7.0f, 11.0f, 13.0f}};  // one value per element: the quad, then the cubes
    const std::vector<store::PartVariableInfo> variables{{"void_fraction", 1, true}};
    const auto grids = resample_fluid_part(part, variables, 0.25);
    ASSERT_EQ(grids.size(), 1u);
    EXPECT_EQ(grids[0].name, "fluid_void_fraction");
    // Centres 0..8 × 0..4 × 0..4 (the closed boxes): 9 × 5 × 5.
    EXPECT_EQ(grids[0].topology->active_voxel_count(), 9u * 5u * 5u);
    for (std::int32_t i = 0; i <= 8; ++i) {
        for (std::int32_t j = 0; j <= 4; ++j) {
            for (std::int32_t k = 0; k <= 4; ++k) {
                ASSERT_TRUE(grids[0].active(i, j, k));
                ASSERT_EQ(grids[0].voxel(i, j, k), i <= 4 ? 11.0f : 13.0f) << i;
            }
        }
    }
    // The same answer bit for bit on every run, whatever the scheduling.
    for (int run = 0; run < 3; ++run) {
        EXPECT_EQ(resample_fluid_part(part, variables, 0.25)[0].values, grids[0].values);
    }
    // A box keeps the centres inside it only.
    const auto boxed =
        resample_fluid_part(part, variables, 0.25, ResampleBox{0.6, 0, 0, 1.1, 1, 1});
    EXPECT_EQ(boxed[0].topology->active_voxel_count(), 2u * 5u * 5u);  // x = 0.75, 1.0
    EXPECT_EQ(boxed[0].voxel(3, 2, 2), 11.0f);
    EXPECT_FALSE(boxed[0].active(2, 2, 2));
}

std::string message_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const ValueError& e) {
        return e.what();
    }
    return "(no ValueError)";
}

TEST(FluidResample, SaysWhatIsWrongWithAPart) {
    const std::vector<Vec3> quad{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    const auto surface = one_block_part("quad4", quad, {0, 1, 2, 3}, 1, linear);
    EXPECT_NE(message_of([&] {
                  (void)resample_fluid_part(surface, kNodeVariables, 0.1);
              }).find("has no volume elements (it holds 1 quad4)"),
              std::string::npos);
    const auto hexa20 = one_block_part("hexa20", quad, std::vector<std::int32_t>(20, 0), 1, linear);
    const std::string m20 =
        message_of([&] { (void)resample_fluid_part(hexa20, kNodeVariables, 0.1); });
    EXPECT_NE(m20.find("hexa20 cells are not supported"), std::string::npos) << m20;
    EXPECT_NE(m20.find("tetra4, pyramid5, penta6, hexa8"), std::string::npos) << m20;
    const std::vector<Vec3> tet{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    auto bad = one_block_part("tetra4", tet, {0, 1, 2, 3}, 1, linear);
    bad.values[1].pop_back();
    EXPECT_NE(message_of([&] {
                  (void)resample_fluid_part(bad, kNodeVariables, 0.1);
              }).find("variable 'velocity' has 11 values, expected 12"),
              std::string::npos);
    auto wrong_node = one_block_part("tetra4", tet, {0, 1, 2, 9}, 1, linear);
    EXPECT_NE(message_of([&] {
                  (void)resample_fluid_part(wrong_node, kNodeVariables, 0.1);
              }).find("names node 9 of 4"),
              std::string::npos);
    const auto good = one_block_part("tetra4", tet, {0, 1, 2, 3}, 1, linear);
    EXPECT_THROW((void)resample_fluid_part(good, kNodeVariables, 0.0), ValueError);
    EXPECT_THROW((void)resample_fluid_part(good, kNodeVariables, 1e-9), ValueError);
}

// ---- The spouted bed: its fluid part through a real store.

// The chamber as the case's brief gives it (docs/cases/spouted-bed.md), written out here: a
// 45° hopper from the 19 mm nozzle at z = 0 up to the 152 mm column, 15 mm deep, 0.4 m tall.
constexpr double kHalfWidth = 0.076;
constexpr double kDepth = 0.015;
constexpr double kHeight = 0.4;
constexpr double kNozzle = 0.0095;

// > 0 inside the chamber, < 0 outside; its size is a distance to within a factor √2.
double chamber_side(const Vec3& p) {
    const double half = p[2] < kHalfWidth - kNozzle ? kNozzle + p[2] : kHalfWidth;
    return std::min({half - std::abs(p[0]), p[1], kDepth - p[1], p[2], kHeight - p[2]});
}

class SpoutedBedFluid : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        bed_ = new generate::SpoutedBed(generate::CaseParameters{1500, 3});
        const fs::path dir = granary::testing::scratch_path("spouted-bed-run");
        fs::remove_all(dir);
        fs::create_directories(dir);
        generate::RunOptions o;
        o.steps = 2;
        o.progress = false;
        const auto summary = generate::write_run(*bed_, dir, o);
        const fs::path store_path = granary::testing::scratch_path("spouted-bed.granary");
        fs::remove_all(store_path);
        convert::ConvertOptions c;
        c.progress = false;
        convert::convert_ensight(dir / summary.case_file, store_path, c);
        store_ = new store::Store(store::Store::open(store_path));
    }
    static void TearDownTestSuite() {
        delete store_;
        delete bed_;
    }
    static const store::Store& store() { return *store_; }
    static const generate::SpoutedBed& bed() { return *bed_; }
    static store::PartStep fluid_part(std::size_t step) {
        for (auto& p : store_->read_parts(step)) {
            if (p.name == "fluid") {
                return p;
            }
        }
        ADD_FAILURE() << "the store has no fluid part";
        return {};
    }

  private:
    static generate::SpoutedBed* bed_;
    static store::Store* store_;
};
generate::SpoutedBed* SpoutedBedFluid::bed_ = nullptr;
store::Store* SpoutedBedFluid::store_ = nullptr;

Vec3 gas(const generate::SpoutedBed& bed, const Vec3& p, double t) {
    const glm::dvec3 u = bed.gas_velocity({p[0], p[1], p[2]}, t);
    return {u.x, u.y, u.z};
}

// The largest Frobenius norm over the three components' Hessians at p, by central differences.
double curvature(const generate::SpoutedBed& bed, const Vec3& p, double t) {
    constexpr double d = 1e-5;
    const auto at = [&](int a, double sa, int b, double sb) {
        Vec3 q = p;
        q[a] += sa * d;
        q[b] += sb * d;
        return gas(bed, q, t);
    };
    const Vec3 centre = gas(bed, p, t);
    std::array<double, 3> squares{};
    for (int a = 0; a < 3; ++a) {
        for (int b = a; b < 3; ++b) {
            const Vec3 pp = at(a, 1, b, 1), pm = at(a, 1, b, -1), mp = at(a, -1, b, 1),
                       mm = at(a, -1, b, -1);
            for (int c = 0; c < 3; ++c) {
                const double h =
                    a == b ? (at(a, 1, a, 0)[c] - 2 * centre[c] + at(a, -1, a, 0)[c]) / (d * d)
                           : (pp[c] - pm[c] - mp[c] + mm[c]) / (4 * d * d);
                squares[c] += (a == b ? 1.0 : 2.0) * h * h;
            }
        }
    }
    return std::sqrt(*std::max_element(squares.begin(), squares.end()));
}

// The interpolation bound of a hexa8 cell with nodes x (EnSight order). Along each reference
// direction the trilinear map is linear, so ∂²u/∂ξ_d² = x_ξdᵀ H x_ξd with |x_ξd| at most the
// cell's longest edge L_d in that direction; the tensor-product interpolant then errs by at most
// Σ_d L_d² max‖H‖ / 8 in each component. ‖H‖'s maximum over the cell is sampled on 5³ points
// and taken 1.25 times, for what the samples miss.
double cell_bound(const std::array<Vec3, 8>& x, const generate::SpoutedBed& bed, double t) {
    constexpr int kEdges[3][4][2] = {{{0, 1}, {3, 2}, {4, 5}, {7, 6}},
                                     {{0, 3}, {1, 2}, {4, 7}, {5, 6}},
                                     {{0, 4}, {1, 5}, {2, 6}, {3, 7}}};
    constexpr int kCorner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                   {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    double lengths = 0.0;
    for (const auto& direction : kEdges) {
        double longest = 0.0;
        for (const auto& e : direction) {
            const Vec3& a = x[e[0]];
            const Vec3& b = x[e[1]];
            longest = std::max(longest, std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]));
        }
        lengths += longest * longest;
    }
    double worst = 0.0;
    for (int s = 0; s < 125; ++s) {
        const std::array<int, 3> sample{s % 5, (s / 5) % 5, s / 25};
        const Vec3 xi{sample[0] / 4.0, sample[1] / 4.0, sample[2] / 4.0};
        Vec3 p{};
        for (int a = 0; a < 8; ++a) {
            double n = 1.0;
            for (int d = 0; d < 3; ++d) {
                n *= kCorner[a][d] == 1 ? xi[d] : 1.0 - xi[d];
            }
            for (int d = 0; d < 3; ++d) {
                p[d] += n * x[a][d];
            }
        }
        worst = std::max(worst, curvature(bed, p, t));
    }
    return 1.25 * lengths * worst / 8.0;
}

// A dense box of voxel indices around the chamber holding each centre's bound: the largest of
// the bounds of the cells whose bounding boxes hold it (the cell that holds it among them).
struct BoundField {
    grid::Coord lo{};
    grid::Coord size{};
    std::vector<double> bound;
    [[nodiscard]] double& at(std::int32_t i, std::int32_t j, std::int32_t k) {
        return bound[(static_cast<std::size_t>(i - lo[0]) * size[1] + (j - lo[1])) * size[2] +
                     (k - lo[2])];
    }
};

BoundField bounds(const store::PartStep& fluid, const generate::SpoutedBed& bed, double t,
                  double h) {
    BoundField f;
    f.lo = {static_cast<std::int32_t>(std::floor(-kHalfWidth / h)) - 1, -1, -1};
    f.size = {static_cast<std::int32_t>(2 * kHalfWidth / h) + 4,
              static_cast<std::int32_t>(kDepth / h) + 4,
              static_cast<std::int32_t>(kHeight / h) + 4};
    f.bound.assign(static_cast<std::size_t>(f.size[0]) * f.size[1] * f.size[2], 0.0);
    const auto& block = fluid.elements.at(0);
    EXPECT_EQ(block.type, "hexa8");
    for (std::uint64_t e = 0; e < block.count; ++e) {
        std::array<Vec3, 8> x{};
        Vec3 lo{1e9, 1e9, 1e9};
        Vec3 hi{-1e9, -1e9, -1e9};
        for (int a = 0; a < 8; ++a) {
            const auto n = static_cast<std::size_t>(block.connectivity[e * 8 + a]);
            for (int d = 0; d < 3; ++d) {
                x[a][d] = fluid.xyz[3 * n + d];
                lo[d] = std::min(lo[d], x[a][d]);
                hi[d] = std::max(hi[d], x[a][d]);
            }
        }
        const double b = cell_bound(x, bed, t);
        for (auto i = static_cast<std::int32_t>(std::ceil(lo[0] / h)); i * h <= hi[0]; ++i) {
            for (auto j = static_cast<std::int32_t>(std::ceil(lo[1] / h)); j * h <= hi[1]; ++j) {
                for (auto k = static_cast<std::int32_t>(std::ceil(lo[2] / h)); k * h <= hi[2];
                     ++k) {
                    f.at(i, j, k) = std::max(f.at(i, j, k), b);
                }
            }
        }
    }
    return f;
}

template <typename Visit>
void for_each_active(const grid::VoxelGrid& g, Visit&& visit) {
    const auto& topology = *g.topology;
    for (std::size_t n = 0; n < topology.leaf_count(); ++n) {
        for (int o = 0; o < grid::kLeafVoxels; ++o) {
            if (topology.masks()[n].test(o)) {
                const auto& origin = topology.origins()[n];
                visit(origin[0] + (o >> 6), origin[1] + ((o >> 3) & 7), origin[2] + (o & 7),
                      (n * grid::kLeafVoxels + static_cast<std::size_t>(o)) * 3);
            }
        }
    }
}

TEST_F(SpoutedBedFluid, ActiveExactlyInsideTheChamber) {
    const double h = 0.001;
    const auto grids = resample_store_fluid(store(), 1, "fluid", h);
    ASSERT_EQ(grids.size(), 1u);
    EXPECT_EQ(grids[0].name, "fluid_gas_velocity");
    EXPECT_EQ(grids[0].components, 3);
    std::size_t inside = 0;
    for (std::int32_t i = -80; i <= 80; ++i) {
        for (std::int32_t j = -2; j <= 17; ++j) {
            for (std::int32_t k = -2; k <= 402; ++k) {
                const double side = chamber_side({i * h, j * h, k * h});
                // Float node coordinates place the walls to within 3e-8 m.
                if (std::abs(side) > 1e-6) {
                    ASSERT_EQ(grids[0].active(i, j, k), side > 0) << i << " " << j << " " << k;
                    inside += side > 0 ? 1 : 0;
                }
            }
        }
    }
    // Counted by rows: the 399 rows strictly between z = 0 and the lid hold 19 + 2k centres
    // strictly inside the hopper (k ≤ 66 mm) and 151 in the column, 14 rows in y between the
    // plates: 14 × (Σ_{k=1}^{66} (19 + 2k) + 333 × 151).
    EXPECT_EQ(inside, 14u * (66u * 19u + 66u * 67u + 333u * 151u));
    RecordProperty("active_voxels_1mm", std::to_string(grids[0].topology->active_voxel_count()));
}

TEST_F(SpoutedBedFluid, GasVelocityWithinTheInterpolationBound) {
    const std::size_t step = 1;
    const double t = store().manifest().steps[step].time;
    const double h = 0.001;
    const auto grids = resample_store_fluid(store(), step, "fluid", h);
    ASSERT_EQ(grids.size(), 1u);
    BoundField bound = bounds(fluid_part(step), bed(), t, h);
    double peak = 0.0;
    for_each_active(grids[0], [&](std::int32_t i, std::int32_t j, std::int32_t k, std::size_t) {
        const Vec3 u = gas(bed(), {i * h, j * h, k * h}, t);
        peak = std::max(peak, std::hypot(u[0], u[1], u[2]));
    });
    ASSERT_GT(peak, 15.0);  // the jet at the nozzle: 20 m/s ± 10 %
    double worst = 0.0;
    double sum_squares = 0.0;
    double worst_z = 0.0;
    double loosest = 0.0;  // the largest error / bound
    std::size_t count = 0;
    for_each_active(grids[0], [&](std::int32_t i, std::int32_t j, std::int32_t k, std::size_t at) {
        const Vec3 u = gas(bed(), {i * h, j * h, k * h}, t);
        // Float storage of the nodes' values and of the result: 4e-6 of the peak.
        const double allowed = bound.at(i, j, k) + 4e-6 * peak;
        double squared = 0.0;
        for (int c = 0; c < 3; ++c) {
            const double e = std::abs(grids[0].values[at + static_cast<std::size_t>(c)] - u[c]);
            ASSERT_LE(e, allowed) << "voxel " << i << " " << j << " " << k << " component " << c;
            loosest = std::max(loosest, e / allowed);
            squared += e * e;
        }
        if (squared > worst * worst) {
            worst = std::sqrt(squared);
            worst_z = k * h;
        }
        sum_squares += squared;
        ++count;
    });
    const double rms = std::sqrt(sum_squares / static_cast<double>(count));
    RecordProperty("peak_speed", fmt::format("{:.3f}", peak));
    RecordProperty("max_error_over_peak", fmt::format("{:.4f}", worst / peak));
    RecordProperty("max_error_at_z", fmt::format("{:.4f}", worst_z));
    RecordProperty("rms_error_over_peak", fmt::format("{:.5f}", rms / peak));
    RecordProperty("largest_error_over_bound", fmt::format("{:.3f}", loosest));
    // The mesh resolves the jet coarsely near the nozzle; over the chamber the error is small.
    EXPECT_LT(rms / peak, 0.02);
}

TEST_F(SpoutedBedFluid, FindsPartsByNameOrNumberAndSaysWhatIsWrong) {
    const auto by_name = resample_store_fluid(store(), 0, "fluid", 0.004);
    const auto by_number = resample_store_fluid(store(), 0, "2", 0.004);
    ASSERT_EQ(by_name.size(), 1u);
    EXPECT_EQ(by_name[0].values, by_number[0].values);
    const std::string unknown =
        message_of([&] { (void)resample_store_fluid(store(), 0, "gas", 0.004); });
    EXPECT_NE(unknown.find("no part 'gas'"), std::string::npos) << unknown;
    EXPECT_NE(unknown.find("1 'walls', 2 'fluid'"), std::string::npos) << unknown;
    const std::string walls =
        message_of([&] { (void)resample_store_fluid(store(), 0, "walls", 0.004); });
    EXPECT_NE(walls.find("part 1 'walls' has no volume elements"), std::string::npos) << walls;
    EXPECT_THROW((void)resample_store_fluid(store(), 9, "fluid", 0.004), ValueError);
}

TEST_F(SpoutedBedFluid, ResamplingTimes) {
    const auto part = fluid_part(1);
    const auto& variables = store().manifest().part_variables;
    for (const double h : {0.002, 0.001, 0.0005}) {
        const auto start = std::chrono::steady_clock::now();
        const auto grids = resample_fluid_part(part, variables, h);
        const std::chrono::duration<double, std::milli> ms =
            std::chrono::steady_clock::now() - start;
        const auto active = grids.at(0).topology->active_voxel_count();
        EXPECT_GT(active, 0u);
        RecordProperty(fmt::format("ms_at_{}um", std::lround(h * 1e6)),
                       fmt::format("{:.1f}", ms.count()));
        RecordProperty(fmt::format("active_voxels_at_{}um", std::lround(h * 1e6)),
                       std::to_string(active));
    }
}

}  // namespace
}  // namespace granary::continuum
