// `granary convert` and `granary info` on runs whose particles are a geometry part of points
// (as vtkEnSightWriter writes them), run as a user would: the summary names the part taken and
// where the IDs came from (text and --json), info on the case file and on the store says the
// same, the manifest fits its schema, and wrong choices exit 2 with a message naming the parts,
// the step and the value.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <numeric>
#include <string>
#include <vector>

#include "formats/ensight/case_file_writer.h"
#include "formats/ensight/geometry_writer.h"
#include "formats/ensight/variable_writer.h"
#include "tests/support/child_process.h"
#include "tests/support/scratch.h"

namespace granary {
namespace {

namespace fs = std::filesystem;
using ensight::IdMode;
using ::testing::HasSubstr;

testing::CommandRun granary(const std::string& args) {
    return testing::run_command(std::string(GRANARY_CLI) + " " + args + " 2>&1");
}

struct Options {
    IdMode node_ids = IdMode::given;
    bool second_point_part = false;
    bool duplicate = false;
};

ensight::Part point_part(int number, const std::string& name, int count, float id0) {
    ensight::Part p;
    p.number = number;
    p.name = name;
    for (int i = 0; i < count; ++i) {
        p.x.push_back(0.5f * static_cast<float>(i));
        p.y.push_back(id0);
        p.z.push_back(0.0f);
        p.node_ids.push_back(static_cast<std::int32_t>(id0) + i);
    }
    std::vector<std::int32_t> c(static_cast<std::size_t>(count));
    std::iota(c.rbegin(), c.rend(), 0);  // element order: the nodes backwards
    p.blocks.push_back({ensight::ElementType::point, c, {}, {}, {}});
    return p;
}

// Two steps: a wall (part 1), 20 particles (part 2, IDs 10..29 in the variable "ID", their point
// elements in reverse node order), maybe a
// second part of points.
fs::path write_run(const std::string& name, const Options& o) {
    const auto dir = testing::scratch_path(name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    const ensight::WriteOptions w{ensight::Dialect::gold, ensight::Encoding::c_binary,
                                  ensight::ByteOrder::little, o.node_ids, IdMode::off};
    ensight::Part wall;
    wall.number = 1;
    wall.name = "wall";
    wall.x = {0.0f, 1.0f, 0.0f};
    wall.y = {0.0f, 0.0f, 1.0f};
    wall.z = {0.0f, 0.0f, 0.0f};
    wall.node_ids = {1, 2, 3};
    wall.blocks.push_back({ensight::ElementType::tria3, {0, 1, 2}, {}, {}, {}});
    std::vector<ensight::Part> parts = {wall, point_part(2, "particles", 20, 100.0f)};
    if (o.second_point_part) {
        parts.push_back(point_part(3, "tracers", 5, 500.0f));
    }
    ensight::CaseFile c;
    c.model_file = "run.geo";
    c.variables = {{"scalar per node", "ID", "run.***.id", true}};
    ensight::write_geometry(dir / c.model_file, parts, w, name);
    for (int s = 0; s < 2; ++s) {
        std::vector<std::vector<float>> ids(parts.size());
        for (std::size_t k = 0; k < parts.size(); ++k) {
            ids[k].resize(parts[k].node_count());
            std::iota(ids[k].begin(), ids[k].end(), 10.0f * static_cast<float>(k * k));
        }
        if (o.duplicate && s == 1) {
            ids[1][7] = ids[1][2];
        }
        ensight::write_node_variable(dir / ensight::step_file_name("run.***.id", s), parts, ids, 1,
                                     w, "ID");
        c.times.push_back(0.125 * s);
    }
    ensight::write_case_file(dir / "run.case", c);
    return dir / "run.case";
}

TEST(ConvertParticlesCli, SummaryAndInfoNameThePartAndTheIdVariable) {
    const auto run = write_run("cli-part", {});
    const auto store = testing::scratch_path("cli-part.granary");
    fs::remove_all(store);
    const auto text = granary(fmt::format("convert {} {}", run.string(), store.string()));
    ASSERT_EQ(text.rc, 0) << text.output;
    EXPECT_THAT(text.output, HasSubstr("2 of 2 steps written"));
    EXPECT_THAT(text.output, HasSubstr("  particles  part 2 'particles' (20 point elements)\n"));
    EXPECT_THAT(text.output, HasSubstr("  ids        variable ID (by its name)\n"));

    const auto json =
        granary(fmt::format("convert {} {} --force --json", run.string(), store.string()));
    ASSERT_EQ(json.rc, 0) << json.output;
    const auto j = nlohmann::json::parse(json.output);
    EXPECT_EQ(j["ids"], "variable");
    EXPECT_EQ(j["id_variable"]["name"], "ID");
    EXPECT_EQ(j["id_variable"]["by_name"], true);
    EXPECT_EQ(j["particles"]["source"], "part");
    EXPECT_EQ(j["particles"]["part"], 2);
    EXPECT_EQ(j["particles"]["name"], "particles");
    EXPECT_EQ(j["particles"]["point_elements"], 20);
    EXPECT_EQ(j["particles_written"], 40);

    const auto info = granary("info " + run.string());
    ASSERT_EQ(info.rc, 0) << info.output;
    EXPECT_THAT(info.output, HasSubstr("  particles  part 2 'particles' (20 point elements)\n"));
    const auto info_json = granary("info --json " + run.string());
    ASSERT_EQ(info_json.rc, 0) << info_json.output;
    const auto ij = nlohmann::json::parse(info_json.output);
    EXPECT_EQ(ij["particles"]["source"], "part");
    EXPECT_EQ(ij["particles"]["part"], 2);
    EXPECT_EQ(ij["particles"]["point_elements"], 20);

    const auto stored = granary("info " + store.string());
    EXPECT_THAT(stored.output, HasSubstr("20 to 20 per step, from part 2 'particles'"));
    EXPECT_THAT(stored.output, HasSubstr("ids        variable ID (10 .. 29)"));
    const auto schema = fs::path(GRANARY_SCHEMA);
    const auto valid = testing::run_command(fmt::format(
        "/usr/bin/python3 -c \"import json, jsonschema, sys; m = json.load(open(sys.argv[1])); "
        "assert m['source']['particle_part'] == {{'number': 2, 'name': 'particles'}}; "
        "jsonschema.validate(m, json.load(open(sys.argv[2])))\" {} {} 2>&1",
        (store / "manifest.json").string(), schema.string()));
    EXPECT_EQ(valid.rc, 0) << valid.output;

    const auto named = granary(fmt::format("convert {} {} --force --particles 2 --ids file",
                                           run.string(), store.string()));
    ASSERT_EQ(named.rc, 0) << named.output;
    EXPECT_THAT(named.output, HasSubstr("  ids        file\n"));
    EXPECT_THAT(granary("convert --help").output, HasSubstr("--particles"));
}

TEST(ConvertParticlesCli, WrongChoicesExitTwoNamingThePartsStepsAndValues) {
    const auto run = write_run("cli-wrong", {});
    const auto out = testing::scratch_path("wrong.granary").string();
    fs::remove_all(out);
    const auto unknown = granary(fmt::format("convert {} {} --particles nope", run.string(), out));
    EXPECT_EQ(unknown.rc, 2) << unknown.output;
    EXPECT_THAT(unknown.output, HasSubstr("--particles 'nope'"));
    EXPECT_THAT(unknown.output, HasSubstr("parts 1 'wall', 2 'particles'"));

    const auto two = write_run("cli-two", {IdMode::given, true, false});
    const auto several = granary(fmt::format("convert {} {}", two.string(), out));
    EXPECT_EQ(several.rc, 2) << several.output;
    EXPECT_THAT(several.output, HasSubstr("part 3 'tracers' (5 point elements)"));
    EXPECT_THAT(several.output, HasSubstr("choose one with --particles PART"));
    const auto info = granary("info " + two.string());
    EXPECT_THAT(info.output, HasSubstr("particles  not chosen: 2 parts hold only points"));

    const auto off = write_run("cli-off", {IdMode::off, false, false});
    const auto file = granary(fmt::format("convert {} {} --ids file", off.string(), out));
    EXPECT_EQ(file.rc, 2) << file.output;
    EXPECT_THAT(file.output, HasSubstr("has no node ids"));
    EXPECT_THAT(file.output, HasSubstr("--ids track"));

    const auto dup = write_run("cli-dup", {IdMode::given, false, true});
    const auto d = granary(fmt::format("convert {} {}", dup.string(), out));
    EXPECT_EQ(d.rc, 2) << d.output;
    EXPECT_THAT(d.output, HasSubstr("step 1 (t = 0.125)"));
    EXPECT_THAT(d.output, HasSubstr("particles 13 and 18 in the file both have 'ID' = 12"));
    EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace granary
