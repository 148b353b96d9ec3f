// Particle parts written by VTK's own vtkEnSightWriter, not by us: a run written from Python
// (tests/converters/write_vtk_ensight.py) against the truth the script wrote, and the real
// LIGGGHTS run in ../shared/real-runs/chute against its own files read directly. Pathlines
// from the store must give, at every step, the position of the row whose ID variable names
// the particle.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "converters/ensight_to_store.h"
#include "converters/tracking/link_recovery.h"
#include "filters/pathlines/pathlines.h"
#include "formats/ensight/ensight_run.h"
#include "formats/store/store_reader.h"
#include "tests/support/child_process.h"
#include "tests/support/scratch.h"
#include "tests/support/skip_policy.h"

namespace granary::convert {
namespace {

namespace fs = std::filesystem;
using Position = std::array<float, 3>;
// (ID, step) → position.
using Trajectories = std::map<std::pair<std::uint64_t, std::size_t>, Position>;

struct Lines final : filters::PathlineSink {
    Trajectories xyz;
    void begin(const std::vector<std::string>&, const std::vector<int>&) override {}
    void line(const filters::Pathline& l) override {
        for (std::size_t k = 0; k < l.steps.size(); ++k) {
            xyz[{l.id, l.steps[k]}] = {l.xyz[3 * k], l.xyz[3 * k + 1], l.xyz[3 * k + 2]};
        }
    }
    void finish() override {}
};

Trajectories pathlines(const fs::path& store_path, const std::vector<std::uint64_t>& ids) {
    const auto store = store::Store::open(store_path);
    Lines lines;
    filters::PathlineRequest r;
    r.ids = ids;
    (void)filters::extract_pathlines(store, r, lines);
    return lines.xyz;
}

ConvertSummary convert_to(const fs::path& case_file, const fs::path& out, ConvertOptions o) {
    o.progress = false;
    fs::remove_all(out);
    return convert_ensight(case_file, out, o);
}

Trajectories read_truth(const fs::path& file) {
    Trajectories t;
    std::ifstream in(file);
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream f(line);
        std::size_t step = 0;
        std::uint64_t id = 0;
        std::string x, y, z;
        f >> step >> id >> x >> y >> z;
        t[{id, step}] = {std::strtof(x.c_str(), nullptr), std::strtof(y.c_str(), nullptr),
                         std::strtof(z.c_str(), nullptr)};
    }
    return t;
}

TEST(VtkParticlePart, ARunWrittenByVtkEnSightWriterGivesExactTrajectories) {
    if (testing::run_command("/usr/bin/python3 -c 'import vtk, numpy' 2>/dev/null").rc != 0) {
        GRANARY_SKIP_UNLESS_REQUIRED("/usr/bin/python3 with vtk and numpy is absent");
    }
    const auto dir = testing::scratch_path("vtk-written");
    fs::remove_all(dir);
    const auto write = testing::run_command(
        fmt::format("/usr/bin/python3 {} {} 300 5 2>&1", GRANARY_VTK_WRITER_SCRIPT, dir.string()));
    ASSERT_EQ(write.rc, 0) << write.output;
    const auto truth = read_truth(dir / "truth.txt");
    ASSERT_EQ(truth.size(), 300u * 5u);
    ConvertOptions o;
    o.id_variable = "id_n";
    const auto s = convert_to(dir / "vtkrun.0.case", dir / "vtkrun.granary", o);
    ASSERT_TRUE(s.particle_part);
    EXPECT_EQ(s.particle_part->description(), "part 1 'VTK Part' (300 point elements)");
    EXPECT_EQ(s.ids.min, 1u);
    EXPECT_EQ(s.ids.max, 300u);
    std::vector<std::uint64_t> ids(300);
    for (std::size_t i = 0; i < ids.size(); ++i) {
        ids[i] = i + 1;
    }
    const auto got = pathlines(dir / "vtkrun.granary", ids);
    EXPECT_EQ(got, truth);
    const auto store = store::Store::open(dir / "vtkrun.granary");
    EXPECT_EQ(store.attribute_names({}), (std::vector<std::string>{"velocity_n", "radius_n"}));
}

// The real run (../shared/real-runs/README.md): node ids are VTK's 0-based indices, the true
// IDs the float variable id_n; the order changes every frame.
class RealChute : public ::testing::Test {
  protected:
    void SetUp() override {
        case_file_ = fs::path(GRANARY_REAL_RUNS_DIR) / "chute/chute.0.case";
        if (!fs::exists(case_file_)) {
            GRANARY_SKIP_UNLESS_REQUIRED("the real run " + case_file_.string() + " is absent");
        }
    }

    // Each ID's position at every step, read from the files: the node whose id_n is the ID.
    Trajectories truth(const std::vector<std::uint64_t>& ids) const {
        const auto run = ensight::EnsightRun::open(case_file_);
        Trajectories t;
        for (std::size_t s = 0; s < run.step_count(); ++s) {
            const auto step = run.load(s, {true, false, {"id_n"}, false});
            const auto& part = step.geometry->parts.at(0);
            const auto& id_n = step.variables.at(0).part_values.at(0);
            for (std::size_t n = 0; n < part.node_count(); ++n) {
                for (const auto id : ids) {
                    if (id_n[n] == static_cast<float>(id)) {
                        t[{id, s}] = {part.x[n], part.y[n], part.z[n]};
                    }
                }
            }
        }
        return t;
    }

    fs::path case_file_;
};

TEST_F(RealChute, ConvertsWithIdVariableAndByDefaultGivingExactPathlines) {
    const std::vector<std::uint64_t> ids = {1, 2, 17, 1234, 3000, 4999, 6000};
    const auto want = truth(ids);
    ASSERT_EQ(want.size(), ids.size() * 71);
    ConvertOptions named;
    named.id_variable = "id_n";
    const auto out = testing::scratch_path("chute.granary");
    const auto s = convert_to(case_file_, out, named);
    EXPECT_EQ(s.steps_written, 71u);
    EXPECT_EQ(s.particles_written, 71u * 6000u);
    EXPECT_EQ(s.ids.min, 1u);
    EXPECT_EQ(s.ids.max, 6000u);
    EXPECT_EQ(pathlines(out, ids), want);

    const auto by_default = testing::scratch_path("chute-default.granary");
    const auto d = convert_to(case_file_, by_default, {});
    EXPECT_EQ(d.ids.variable, "id_n");
    EXPECT_TRUE(d.id_variable_by_name) << "id_n must win over VTK's 0-based node ids";
    ASSERT_TRUE(d.particle_part);
    EXPECT_EQ(d.particle_part->description(), "part 1 'VTK Part' (6000 point elements)");
    EXPECT_EQ(pathlines(by_default, ids), want);
    const auto store = store::Store::open(by_default);
    EXPECT_TRUE(store.read_parts(0).empty()) << "the particle part is not also a surface";
}

TEST_F(RealChute, TrackingIgnoringIdnRecoversItsTrueLinks) {
    // `convert --ids track` as a user runs it: id_n stays an attribute, which scores the
    // tracker's IDs here (its true links: 6000 × 70).
    ConvertOptions track;
    track.ids = IdSource::track;
    const auto out = testing::scratch_path("chute-track.granary");
    const auto s = convert_to(case_file_, out, track);
    const auto store = store::Store::open(out);
    const auto names = store.attribute_names({});
    const auto id_n =
        static_cast<std::size_t>(std::find(names.begin(), names.end(), "id_n") - names.begin());
    ASSERT_LT(id_n, names.size());
    tracking::LinkScorer scorer;
    for (std::size_t step = 0; step < store.manifest().steps.size(); ++step) {
        const auto p = store.read_step(step);
        const std::vector<std::int64_t> truth(p.attributes[id_n].begin(), p.attributes[id_n].end());
        scorer.add_step(truth, p.ids);
    }
    const auto& r = scorer.result();
    RecordProperty("chute_convert_recovery_percent", std::to_string(100.0 * r.rate()));
    RecordProperty("chute_convert_estimated_accuracy",
                   std::to_string(1.0 - s.ids.expected_wrong / static_cast<double>(s.ids.linked)));
    EXPECT_EQ(r.true_links, 6000u * 70u);
    EXPECT_GE(r.rate(), 0.999);
    EXPECT_EQ(s.ids.linked + s.ids.ended, 6000u * 70u);
    EXPECT_GT(s.ids.expected_wrong, 0.0);
}

}  // namespace
}  // namespace granary::convert
