#include "tools/generate/run_writer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <set>

#include "core/error.h"
#include "formats/ensight/case_file_writer.h"
#include "tests/formats/byte_reader.h"
#include "tools/generate/ribbon_blender.h"

namespace fs = std::filesystem;

namespace granary::generate {
namespace {

fs::path fresh(const std::string& name) {
    const auto dir = fs::temp_directory_path() / ("granary-run-" + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

std::vector<std::int32_t> ids_in(const fs::path& mgeo) {
    testing::ByteReader r(mgeo, false, false);
    r.string80();
    r.string80();
    r.string80();
    const auto n = static_cast<std::size_t>(r.int32());
    return r.int32s(n);
}

TEST(RunWriter, WritesEveryFileOfEveryStepAndACaseFileNamingThem) {
    const RibbonBlender blender({500, 1});
    const auto dir = fresh("files");
    RunOptions o;
    o.steps = 4;
    o.progress = false;
    const auto s = write_run(blender, dir, o);
    // Per step: geometry (the ribbons move), measured geometry and four variables.
    EXPECT_EQ(s.files, 1u + 4u * 6u);
    EXPECT_EQ(s.times, (std::vector<double>{0.0, 0.02, 0.04, 0.06}));
    EXPECT_EQ(s.particle_counts, std::vector<std::size_t>(4, 500));
    EXPECT_TRUE(fs::exists(dir / "ribbon-blender.case"));
    for (int step = 0; step < 4; ++step) {
        for (const char* suffix :
             {"geo", "mgeo", "radius", "velocity", "angular_velocity", "material"}) {
            EXPECT_TRUE(fs::exists(
                dir / ensight::step_file_name(std::string("ribbon-blender.*****.") + suffix, step)))
                << suffix << " " << step;
        }
    }
    std::uint64_t bytes = 0;
    for (const auto& e : fs::directory_iterator(dir)) {
        bytes += e.file_size();
    }
    EXPECT_EQ(s.bytes, bytes);
}

TEST(RunWriter, ShuffleReordersEveryStepButKeepsEveryId) {
    const RibbonBlender blender({800, 1});
    const auto dir = fresh("shuffle");
    RunOptions o;
    o.steps = 3;
    o.shuffle = true;
    o.progress = false;
    write_run(blender, dir, o);
    std::vector<std::vector<std::int32_t>> orders;
    for (int step = 0; step < 3; ++step) {
        auto ids = ids_in(dir / ensight::step_file_name("ribbon-blender.*****.mgeo", step));
        orders.push_back(ids);
        std::sort(ids.begin(), ids.end());
        std::vector<std::int32_t> all(800);
        std::iota(all.begin(), all.end(), 1);
        EXPECT_EQ(ids, all);
    }
    EXPECT_NE(orders[0], orders[1]);
    EXPECT_NE(orders[1], orders[2]);
    EXPECT_FALSE(std::is_sorted(orders[0].begin(), orders[0].end()));
    // The file lists the particles in write_order's order.
    const auto order = write_order(800, 1, o);
    const auto truth = blender.particles(0.02).id;
    for (std::size_t k = 0; k < order.size(); ++k) {
        ASSERT_EQ(orders[1][k], truth[order[k]]) << "row " << k << " of step 1";
    }
}

TEST(RunWriter, WriteOrderIsTheDocumentedSeededShuffle) {
    // Generated runs are reproducible on every platform: the order is a Fisher–Yates shuffle
    // (from the top) drawn from std::mt19937_64 seeded with mix_seed(seed, 1000 + step), j =
    // floor(u·i) for u = (x >> 11)·2^-53. The values below were worked out apart from this code,
    // by a Python MT19937-64 checked against the standard's 10000th output (9981545732273789042).
    RunOptions o;
    EXPECT_EQ(write_order(6, 3, o), (std::vector<std::size_t>{0, 1, 2, 3, 4, 5}));
    o.shuffle = true;
    EXPECT_EQ(write_order(10, 1, o), (std::vector<std::size_t>{9, 2, 7, 3, 8, 1, 0, 6, 4, 5}));
    EXPECT_EQ(write_order(10, 2, o), (std::vector<std::size_t>{3, 0, 5, 4, 8, 1, 2, 9, 6, 7}));
    o.seed = 2;
    EXPECT_EQ(write_order(10, 1, o), (std::vector<std::size_t>{6, 1, 5, 2, 3, 0, 7, 4, 8, 9}));
}

TEST(RunWriter, IdsOffWritesFileOrderNumbers) {
    const RibbonBlender blender({300, 1});
    const auto dir = fresh("ids-off");
    RunOptions o;
    o.steps = 2;
    o.shuffle = true;
    o.particle_ids = false;
    o.progress = false;
    o.write.node_ids = ensight::IdMode::off;
    o.write.element_ids = ensight::IdMode::off;
    write_run(blender, dir, o);
    std::vector<std::int32_t> expected(300);
    std::iota(expected.begin(), expected.end(), 1);
    EXPECT_EQ(ids_in(dir / "ribbon-blender.00001.mgeo"), expected);
    testing::ByteReader g(dir / "ribbon-blender.00001.geo", false, false);
    g.string80();
    g.string80();
    g.string80();
    EXPECT_EQ(g.string80(), "node id off");
    EXPECT_EQ(g.string80(), "element id off");
}

TEST(RunWriter, RejectsBadStepsAndTimeSteps) {
    const RibbonBlender blender({100, 1});
    const auto dir = fresh("bad");
    RunOptions o;
    o.progress = false;
    o.steps = 0;
    EXPECT_THROW(write_run(blender, dir, o), ValueError);
    o.steps = 100'000;
    EXPECT_THROW(write_run(blender, dir, o), ValueError);
    o.steps = 2;
    o.dt = -0.1;
    EXPECT_THROW(write_run(blender, dir, o), ValueError);
    EXPECT_TRUE(fs::is_empty(dir));
}

TEST(RunWriter, ModelIdsAreUniqueAcrossParts) {
    std::set<std::int32_t> seen;
    for (int part = 1; part <= 4; ++part) {
        for (std::size_t i = 0; i < 1000; ++i) {
            EXPECT_TRUE(seen.insert(node_id(part, i)).second);
        }
    }
    EXPECT_THROW(node_id(1, 5'000'000), ValueError);
}

}  // namespace
}  // namespace granary::generate
