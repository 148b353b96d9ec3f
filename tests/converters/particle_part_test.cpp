// Runs whose particles are a geometry part of `point` elements, as vtkEnSightWriter writes
// them, made by our own EnSight writer in every dialect and encoding: the part is found (or
// named), its particles gathered through the point elements' connectivity (the order shuffled
// every step), their IDs taken from an ID-like variable, node ids, the tracker; positions, IDs,
// attributes and pathlines read back bit-exact against the truth written; the boundary surface
// stays a part. Bad IDs and ambiguous parts are refused naming the step, value and parts.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <map>
#include <numeric>
#include <random>
#include <set>

#include "converters/ensight_to_store.h"
#include "core/error.h"
#include "filters/pathlines/pathlines.h"
#include "formats/ensight/case_file_writer.h"
#include "formats/ensight/geometry_writer.h"
#include "formats/ensight/variable_writer.h"
#include "formats/store/store_reader.h"
#include "tests/support/scratch.h"

namespace granary::convert {
namespace {

namespace fs = std::filesystem;
using ensight::Dialect;
using ensight::Encoding;
using ensight::IdMode;
using ::testing::HasSubstr;

constexpr int kSteps = 4;
constexpr int kParticles = 200;

// The truth: particle k has ID 3k + 1 and moves by (0.25, -0.5, 0) per step of 0.5 s. Every
// value is a multiple of 1/128 with at most six digits, so ASCII's %12.5e holds it exactly.
std::int32_t true_id(int k) {
    return 3 * k + 1;
}
std::array<float, 3> position(std::int32_t id, int step) {
    const std::int32_t row = id / 97;  // rows of 97 particles
    return {0.0625f * static_cast<float>(id % 97) + 0.25f * static_cast<float>(step),
            0.125f * static_cast<float>(id % 13) - 0.5f * static_cast<float>(step),
            0.25f * static_cast<float>(row)};
}
constexpr std::array<float, 3> kVelocity = {0.5f, -1.0f, 0.0f};
float radius(std::int32_t id) {
    return 0.0078125f * static_cast<float>(1 + id % 4);
}
float material(std::int32_t id) {
    return static_cast<float>(1 + id % 3);
}

struct RunSpec {
    Dialect dialect = Dialect::gold;
    Encoding encoding = Encoding::c_binary;
    IdMode node_ids = IdMode::given;
    bool second_point_part = false;
    bool element_variable = false;  // Gold ASCII only: "mat_c", per point element
    // (step, node, value): an ID variable value to spoil.
    std::optional<std::tuple<int, std::size_t, float>> spoil;
    bool duplicate_at_step_2 = false;
};

RunSpec spec_of(Dialect dialect, Encoding encoding) {
    RunSpec s;
    s.dialect = dialect;
    s.encoding = encoding;
    return s;
}

// Particle `order[j]` (an index k) sits at element j; the nodes are shuffled another way.
struct StepLayout {
    std::vector<int> node_particle;  // the particle k at each node
    std::vector<std::int32_t> connectivity;
};

StepLayout step_layout(int step) {
    std::mt19937 rng(static_cast<unsigned>(100 + step));
    StepLayout l;
    l.node_particle.resize(kParticles);
    std::iota(l.node_particle.begin(), l.node_particle.end(), 0);
    std::shuffle(l.node_particle.begin(), l.node_particle.end(), rng);
    l.connectivity.resize(kParticles);
    std::iota(l.connectivity.begin(), l.connectivity.end(), 0);
    std::shuffle(l.connectivity.begin(), l.connectivity.end(), rng);
    return l;
}

ensight::Part wall_part() {
    ensight::Part wall;
    wall.number = 1;
    wall.name = "wall";
    wall.x = {0.0f, 8.0f, 8.0f, 0.0f};
    wall.y = {-2.0f, -2.0f, 2.0f, 2.0f};
    wall.z = {-0.5f, -0.5f, -0.5f, -0.5f};
    wall.node_ids = {1, 2, 3, 4};
    wall.blocks.push_back({ensight::ElementType::quad4, {0, 1, 2, 3}, {}, {}, {}});
    return wall;
}

ensight::Part particle_part(const StepLayout& l, int step) {
    ensight::Part p;
    p.number = 2;
    p.name = "particles";
    for (const int k : l.node_particle) {
        const auto xyz = position(true_id(k), step);
        p.x.push_back(xyz[0]);
        p.y.push_back(xyz[1]);
        p.z.push_back(xyz[2]);
        p.node_ids.push_back(1000 + true_id(k));
    }
    p.blocks.push_back({ensight::ElementType::point, l.connectivity, {}, {}, {}});
    return p;
}

ensight::Part extra_point_part() {
    ensight::Part p;
    p.number = 3;
    p.name = "more";
    p.x = {1.0f, 2.0f};
    p.y = {0.0f, 0.0f};
    p.z = {0.0f, 0.0f};
    p.node_ids = {5, 6};
    p.blocks.push_back({ensight::ElementType::point, {0, 1}, {}, {}, {}});
    return p;
}

// Gold ASCII per-element values of part 2's point elements (the wall left out: undefined).
void write_element_variable(const fs::path& path, const StepLayout& l) {
    std::ofstream out(path);
    out << "material per point element\npart\n         2\npoint\n";
    for (const auto node : l.connectivity) {
        const auto k = l.node_particle[static_cast<std::size_t>(node)];
        out << fmt::format("{:12.5e}\n", material(true_id(k)));
    }
}

void write_variables(const fs::path& dir, const RunSpec& spec, const StepLayout& l,
                     const std::vector<ensight::Part>& parts, int step) {
    const ensight::WriteOptions w{spec.dialect, spec.encoding, ensight::ByteOrder::little,
                                  spec.node_ids, IdMode::off};
    std::vector<std::vector<float>> ids(parts.size()), vel(parts.size()), rad(parts.size());
    for (std::size_t k = 0; k < parts.size(); ++k) {
        ids[k].assign(parts[k].node_count(), 0.0f);
        vel[k].assign(3 * parts[k].node_count(), 0.0f);
        rad[k].assign(parts[k].node_count(), 0.0f);
    }
    for (std::size_t k = 2; k < parts.size(); ++k) {  // the extra point part's own IDs
        std::iota(ids[k].begin(), ids[k].end(), 9000.0f);
    }
    for (std::size_t i = 0; i < l.node_particle.size(); ++i) {
        const auto id = true_id(l.node_particle[i]);
        ids[1][i] = static_cast<float>(id);
        std::copy(kVelocity.begin(), kVelocity.end(), vel[1].begin() + 3 * static_cast<long>(i));
        rad[1][i] = radius(id);
    }
    if (spec.spoil && std::get<0>(*spec.spoil) == step) {
        ids[1][std::get<1>(*spec.spoil)] = std::get<2>(*spec.spoil);
    }
    if (spec.duplicate_at_step_2 && step == 2) {
        ids[1][9] = ids[1][5];
    }
    const auto file = [&](const char* ext) {
        return dir / ensight::step_file_name(std::string("run.****.") + ext, step);
    };
    ensight::write_node_variable(file("id"), parts, ids, 1, w, "id");
    ensight::write_node_variable(file("vel"), parts, vel, 3, w, "vel");
    ensight::write_node_variable(file("radius"), parts, rad, 1, w, "radius_n");
    if (spec.element_variable) {
        write_element_variable(file("mat"), l);
    }
}

fs::path write_point_run(const std::string& name, const RunSpec& spec) {
    const auto dir = testing::scratch_path(name + "-run");
    fs::remove_all(dir);
    fs::create_directories(dir);
    const ensight::WriteOptions w{spec.dialect, spec.encoding, ensight::ByteOrder::little,
                                  spec.node_ids, IdMode::off};
    ensight::CaseFile c;
    c.dialect = spec.dialect;
    c.model_file = "run.****.geo";
    c.model_transient = true;
    c.measured_file.clear();
    c.variables = {{"scalar per node", "id", "run.****.id", true},
                   {"vector per node", "vel", "run.****.vel", true},
                   {"scalar per node", "radius_n", "run.****.radius", true}};
    if (spec.element_variable) {
        c.variables.push_back({"scalar per element", "mat_c", "run.****.mat", true});
    }
    for (int s = 0; s < kSteps; ++s) {
        const auto l = step_layout(s);
        std::vector<ensight::Part> parts = {wall_part(), particle_part(l, s)};
        if (spec.second_point_part) {
            parts.push_back(extra_point_part());
        }
        ensight::write_geometry(dir / ensight::step_file_name(c.model_file, s), parts, w, name);
        write_variables(dir, spec, l, parts, s);
        c.times.push_back(0.5 * s);
    }
    ensight::write_case_file(dir / "run.case", c);
    return dir / "run.case";
}

ConvertSummary convert(const fs::path& case_file, const std::string& name, ConvertOptions o) {
    o.progress = false;
    o.store.steps_per_chunk = 3;  // two chunks, the second short
    o.store.brick_rows = 64;
    const auto out = testing::scratch_path(name + ".granary");
    fs::remove_all(out);
    return convert_ensight(case_file, out, o);
}

bool same_bits(const float* a, const float* b, std::size_t n) {
    return std::memcmp(a, b, n * sizeof(float)) == 0;
}

// Every stored particle against the truth: its ID names it, its position, velocity and radius
// are what was written for that ID, and every particle is there once.
void expect_truth(const store::Store& store, bool element_variable) {
    const auto names = store.attribute_names({});
    std::vector<std::string> want = {"vel", "radius_n"};
    if (element_variable) {
        want.push_back("mat_c");
    }
    ASSERT_EQ(names, want);
    ASSERT_EQ(store.step_count(), static_cast<std::size_t>(kSteps));
    for (int s = 0; s < kSteps; ++s) {
        SCOPED_TRACE(s);
        const auto p = store.read_step(static_cast<std::size_t>(s));
        ASSERT_EQ(p.count(), static_cast<std::size_t>(kParticles));
        std::set<std::uint64_t> seen;
        for (std::size_t i = 0; i < p.count(); ++i) {
            const auto id = static_cast<std::int32_t>(p.ids[i]);
            ASSERT_EQ((id - 1) % 3, 0) << id;
            ASSERT_TRUE(seen.insert(p.ids[i]).second) << id;
            const auto xyz = position(id, s);
            ASSERT_TRUE(same_bits(&p.position[3 * i], xyz.data(), 3)) << id;
            ASSERT_TRUE(same_bits(&p.attributes[0][3 * i], kVelocity.data(), 3)) << id;
            ASSERT_EQ(p.attributes[1][i], radius(id)) << id;
            if (element_variable) {
                ASSERT_EQ(p.attributes[2][i], material(id)) << id;
            }
        }
    }
}

void expect_wall_part(const store::Store& store) {
    ASSERT_TRUE(store.manifest().particle_part);
    EXPECT_EQ(store.manifest().particle_part->number, 2);
    EXPECT_EQ(store.manifest().particle_part->name, "particles");
    for (std::size_t s = 0; s < static_cast<std::size_t>(kSteps); ++s) {
        const auto parts = store.read_parts(s);
        ASSERT_EQ(parts.size(), 1u) << "only the wall is a part; the particles are not";
        EXPECT_EQ(parts[0].name, "wall");
        const auto wall = wall_part();
        ASSERT_EQ(parts[0].xyz.size(), 12u);
        for (std::size_t i = 0; i < 4; ++i) {
            EXPECT_EQ(parts[0].xyz[3 * i], wall.x[i]);
            EXPECT_EQ(parts[0].xyz[3 * i + 1], wall.y[i]);
        }
        ASSERT_EQ(parts[0].elements.size(), 1u);
        EXPECT_EQ(parts[0].elements[0].type, "quad4");
    }
}

// Pathlines read back per ID across the steps equal the truth exactly.
void expect_pathlines(const store::Store& store) {
    struct Collect final : filters::PathlineSink {
        std::map<std::uint64_t, std::vector<float>> xyz;
        void begin(const std::vector<std::string>&, const std::vector<int>&) override {}
        void line(const filters::Pathline& l) override {
            EXPECT_EQ(l.steps.size(), static_cast<std::size_t>(kSteps)) << l.id;
            xyz[l.id].assign(l.xyz.begin(), l.xyz.end());
        }
        void finish() override {}
    } sink;
    filters::PathlineRequest r;
    r.ids = {1, 97, 301, 598};
    (void)filters::extract_pathlines(store, r, sink);
    ASSERT_EQ(sink.xyz.size(), r.ids.size());
    for (const auto& [id, xyz] : sink.xyz) {
        for (int s = 0; s < kSteps; ++s) {
            const auto truth = position(static_cast<std::int32_t>(id), s);
            EXPECT_TRUE(same_bits(&xyz[3 * static_cast<std::size_t>(s)], truth.data(), 3))
                << "ID " << id << " step " << s;
        }
    }
}

struct Variant {
    const char* name;
    Dialect dialect;
    Encoding encoding;
};

constexpr Variant kVariants[] = {
    {"gold-ascii", Dialect::gold, Encoding::ascii},
    {"gold-cbin", Dialect::gold, Encoding::c_binary},
    {"gold-fbin", Dialect::gold, Encoding::fortran_binary},
    {"six-ascii", Dialect::ensight6, Encoding::ascii},
    {"six-cbin", Dialect::ensight6, Encoding::c_binary},
    {"six-fbin", Dialect::ensight6, Encoding::fortran_binary},
};

TEST(ParticlePart, FoundByItselfInEveryDialectAndEncodingWithIdsFromTheIdLikeVariable) {
    for (const auto& v : kVariants) {
        SCOPED_TRACE(v.name);
        auto spec = spec_of(v.dialect, v.encoding);
        spec.element_variable = v.dialect == Dialect::gold && v.encoding == Encoding::ascii;
        const auto case_file = write_point_run(v.name, spec);
        const auto s = convert(case_file, v.name, {});
        ASSERT_TRUE(s.particle_part);
        EXPECT_EQ(s.particle_part->description(), "part 2 'particles' (200 point elements)");
        EXPECT_FALSE(s.particle_part->requested);
        EXPECT_EQ(s.ids.source, "variable");
        EXPECT_EQ(s.ids.variable, "id");
        EXPECT_TRUE(s.id_variable_by_name);
        const auto store =
            store::Store::open(testing::scratch_path(std::string(v.name) + ".granary"));
        expect_truth(store, spec.element_variable);
        expect_wall_part(store);
        expect_pathlines(store);
    }
}

TEST(ParticlePart, NamedByNameOrNumberAndIdsFromNodeIdsOrTracking) {
    const auto case_file = write_point_run("named", spec_of(Dialect::ensight6, Encoding::c_binary));
    for (const char* request : {"particles", "2"}) {
        ConvertOptions o;
        o.particles = request;
        o.id_variable = "id";
        const auto s = convert(case_file, "named", o);
        ASSERT_TRUE(s.particle_part);
        EXPECT_TRUE(s.particle_part->requested);
        EXPECT_FALSE(s.id_variable_by_name);
        expect_truth(store::Store::open(testing::scratch_path("named.granary")), false);
    }
    // --ids file: the node ids (here 1000 + the ID), gathered through the connectivity.
    ConvertOptions o;
    o.ids = IdSource::file;
    (void)convert(case_file, "node-ids", o);
    const auto store = store::Store::open(testing::scratch_path("node-ids.granary"));
    for (std::size_t s = 0; s < static_cast<std::size_t>(kSteps); ++s) {
        const auto p = store.read_step(s);
        for (std::size_t i = 0; i < p.count(); ++i) {
            const auto xyz =
                position(static_cast<std::int32_t>(p.ids[i]) - 1000, static_cast<int>(s));
            ASSERT_TRUE(same_bits(&p.position[3 * i], xyz.data(), 3)) << p.ids[i];
        }
    }
    // --ids track: the velocity ("vel") and radius ("radius_n") found by name link every
    // particle to itself, so a tracked ID stands for one true ID throughout.
    o.ids = IdSource::track;
    const auto t = convert(case_file, "tracked", o);
    EXPECT_EQ(t.ids.linked, static_cast<std::uint64_t>((kSteps - 1) * kParticles));
    const auto tracked = store::Store::open(testing::scratch_path("tracked.granary"));
    std::map<std::uint64_t, std::array<float, 3>> start;
    const auto first = tracked.read_step(0);
    for (std::size_t i = 0; i < first.count(); ++i) {
        start[first.ids[i]] = {first.position[3 * i], first.position[3 * i + 1],
                               first.position[3 * i + 2]};
    }
    const auto last = tracked.read_step(kSteps - 1);
    for (std::size_t i = 0; i < last.count(); ++i) {
        const auto& a = start.at(last.ids[i]);
        EXPECT_FLOAT_EQ(last.position[3 * i] - a[0], 0.25f * (kSteps - 1)) << last.ids[i];
        EXPECT_FLOAT_EQ(last.position[3 * i + 1] - a[1], -0.5f * (kSteps - 1)) << last.ids[i];
    }
}

std::string conversion_error(const fs::path& case_file, const std::string& name,
                             const ConvertOptions& o) {
    try {
        (void)convert(case_file, name, o);
    } catch (const ValueError& e) {
        EXPECT_FALSE(fs::exists(testing::scratch_path(name + ".granary")));
        return e.what();
    }
    ADD_FAILURE() << name << ": converted";
    return {};
}

TEST(ParticlePart, BadIdValuesAreRefusedNamingTheStepTheValueAndTheParticle) {
    auto dup = spec_of(Dialect::gold, Encoding::ascii);
    dup.duplicate_at_step_2 = true;
    const auto d = conversion_error(write_point_run("dup", dup), "dup", {});
    EXPECT_THAT(d, HasSubstr("step 2 (t = 1)"));
    EXPECT_THAT(d, HasSubstr("both have 'id' = "));
    EXPECT_THAT(d, HasSubstr("unique"));
    auto frac = spec_of(Dialect::ensight6, Encoding::fortran_binary);
    frac.spoil = std::tuple<int, std::size_t, float>{1, 3, 7.5f};
    const auto f = conversion_error(write_point_run("frac", frac), "frac", {});
    EXPECT_THAT(f, HasSubstr("step 1 (t = 0.5)"));
    EXPECT_THAT(f, HasSubstr("'id' = 7.5, which is not an ID"));
    EXPECT_THAT(f, HasSubstr("particle "));
    auto negative = spec_of(Dialect::gold, Encoding::c_binary);
    negative.spoil = std::tuple<int, std::size_t, float>{3, 0, -2.0f};
    EXPECT_THAT(conversion_error(write_point_run("neg", negative), "neg", {}),
                HasSubstr("step 3 (t = 1.5)"));
}

TEST(ParticlePart, AmbiguousOrUnknownPartsAndMissingNodeIdsAreRefusedListingTheParts) {
    auto two = spec_of(Dialect::gold, Encoding::c_binary);
    two.second_point_part = true;
    const auto two_case = write_point_run("two", two);
    const auto several = conversion_error(two_case, "two", {});
    EXPECT_THAT(several, HasSubstr("part 2 'particles' (200 point elements)"));
    EXPECT_THAT(several, HasSubstr("part 3 'more' (2 point elements)"));
    EXPECT_THAT(several, HasSubstr("--particles"));
    ConvertOptions named;
    named.particles = "more";
    EXPECT_EQ(convert(two_case, "two-named", named).particle_part->number, 3);

    const auto one_case = write_point_run("unknown", spec_of(Dialect::gold, Encoding::c_binary));
    ConvertOptions unknown;
    unknown.particles = "nope";
    const auto u = conversion_error(one_case, "unknown", unknown);
    EXPECT_THAT(u, HasSubstr("--particles 'nope'"));
    EXPECT_THAT(u, HasSubstr("1 'wall', 2 'particles'"));
    unknown.particles = "wall";
    EXPECT_THAT(conversion_error(one_case, "not-points", unknown),
                HasSubstr("holds elements other than points"));

    auto off = spec_of(Dialect::gold, Encoding::ascii);
    off.node_ids = IdMode::off;
    ConvertOptions file;
    file.ids = IdSource::file;
    const auto n = conversion_error(write_point_run("off", off), "off", file);
    EXPECT_THAT(n, HasSubstr("--ids file: the particle part's geometry has no node ids"));
    EXPECT_THAT(n, HasSubstr("--id-variable NAME, --ids order or --ids track"));
}

// The duplicate check holds for measured ID variables too.
TEST(ParticlePart, MeasuredIdVariableWithADuplicateIsRefused) {
    const auto dir = testing::scratch_path("measured-dup");
    fs::remove_all(dir);
    fs::create_directories(dir);
    const ensight::WriteOptions w{Dialect::gold, Encoding::c_binary, ensight::ByteOrder::little,
                                  IdMode::off, IdMode::off};
    ensight::write_geometry(dir / "wall.geo", std::vector<ensight::Part>{wall_part()}, w, "wall");
    ensight::CaseFile c;
    c.model_file = "wall.geo";
    c.measured_file = "p.***.mgeo";
    c.variables = {{"scalar per measured node", "pid", "p.***.pid", true}};
    const std::vector<std::vector<float>> ids = {{4, 8, 15}, {4, 16, 23, 16}};
    for (int s = 0; s < 2; ++s) {
        const auto& v = ids[static_cast<std::size_t>(s)];
        ensight::MeasuredParticles m;
        for (std::size_t i = 0; i < v.size(); ++i) {
            m.ids.push_back(static_cast<std::int32_t>(i + 1));
            m.xyz.insert(m.xyz.end(), {v[i], 0.0f, 0.0f});
        }
        ensight::write_measured_geometry(dir / ensight::step_file_name(c.measured_file, s), m, w,
                                         "particles");
        ensight::write_measured_variable(dir / ensight::step_file_name("p.***.pid", s), v, 1, w,
                                         "pid");
        c.times.push_back(0.25 * s);
    }
    ensight::write_case_file(dir / "p.case", c);
    ConvertOptions o;
    o.id_variable = "pid";
    const auto e = conversion_error(dir / "p.case", "measured-dup", o);
    EXPECT_THAT(e, HasSubstr("step 1 (t = 0.25): particles 2 and 4 in the file both have "
                             "'pid' = 16"));
}

}  // namespace
}  // namespace granary::convert
