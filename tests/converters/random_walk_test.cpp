// A run our code did not write: bench/random_walk_ensight.py (numpy, an Ornstein-Uhlenbeck walk,
// particles shuffled every frame), checked first against what VTK's own reader sees, then
// converted in every coding of the store: each step must read back bit for bit by ID (within
// the stated bound for --position-precision), and positions after a chunk's first step must be
// stored as predicted blocks.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <unordered_map>

#include "converters/ensight_to_store.h"
#include "formats/ensight/ensight_run.h"
#include "formats/store/chunk_file.h"
#include "formats/store/store_reader.h"
#include "formats/store/store_verify.h"
#include "tests/support/child_process.h"
#include "tests/support/scratch.h"
#include "tests/support/skip_policy.h"

namespace granary::convert {
namespace {

namespace fs = std::filesystem;

fs::path written_run() {
    if (testing::run_command("/usr/bin/python3 -c 'import vtk, numpy' 2>/dev/null").rc != 0) {
        return {};
    }
    const auto dir = testing::scratch_path("random-walk");
    const auto r = testing::run_command(fmt::format(
        "/usr/bin/python3 {}/bench/random_walk_ensight.py --out {} --particles 5000 --steps 20 "
        "--seed 3 --force 2>&1",
        GRANARY_SOURCE_DIR, dir.string()));
    EXPECT_EQ(r.rc, 0) << r.output;
    return dir / "random_walk.case";
}

// The largest |store − file| of any position (NaN when a particle or a value differs otherwise).
double worst_position_error(const fs::path& case_file, const fs::path& store_path) {
    const auto run = ensight::EnsightRun::open(case_file);
    const auto store = store::Store::open(store_path);
    double worst = 0.0;
    for (std::size_t s = 0; s < run.step_count(); ++s) {
        const auto d = run.load(s);
        const auto p = store.read_step(s, {"velocity", "radius"});
        if (p.count() != d.particles->count()) {
            return std::nan("");
        }
        std::unordered_map<std::uint64_t, std::size_t> at;
        for (std::size_t i = 0; i < p.count(); ++i) {
            at[p.ids[i]] = i;
        }
        const auto* velocity = d.find_variable("velocity");
        for (std::size_t j = 0; j < d.particles->count(); ++j) {
            const auto i = at.at(static_cast<std::uint64_t>(d.particles->ids[j]));
            for (std::size_t k = 0; k < 3; ++k) {
                if (std::bit_cast<std::uint32_t>(p.attributes[0][3 * i + k]) !=
                    std::bit_cast<std::uint32_t>(velocity->particle_values[3 * j + k])) {
                    return std::nan("");
                }
                worst = std::max(worst, std::abs(double{p.position[3 * i + k]} -
                                                 double{d.particles->xyz[3 * j + k]}));
            }
        }
    }
    return worst;
}

// The share of position blocks after each chunk's first step stored as predicted blocks.
double predicted_share(const fs::path& store_path) {
    const auto m = store::read_manifest(store_path);
    std::size_t later = 0;
    std::size_t predicted = 0;
    for (const auto& c : m.chunks) {
        const store::ChunkReader r(store_path / c.file, c.seal);
        for (const auto& e : r.entries()) {
            if (e.key.kind == store::BlockKind::column && e.key.name == "position" &&
                e.key.step > 0) {
                ++later;
                predicted += store::is_predicted(e.codec) ? 1 : 0;
            }
        }
    }
    return later == 0 ? 0.0 : static_cast<double>(predicted) / static_cast<double>(later);
}

TEST(RandomWalkRun, VtkReadsWhatTheIndependentWriterWrote) {
    if (testing::run_command("/usr/bin/python3 -c 'import vtk, numpy' 2>/dev/null").rc != 0) {
        GRANARY_SKIP_UNLESS_REQUIRED("/usr/bin/python3 with vtk and numpy is absent");
    }
    const auto r = testing::run_command(fmt::format(
        "/usr/bin/python3 {}/tests/converters/random_walk_vtk_check.py 2>&1", GRANARY_SOURCE_DIR));
    EXPECT_EQ(r.rc, 0) << r.output;
}

TEST(RandomWalkRun, EveryCodingReadsBackExactlyAndPredictsPositions) {
    const auto case_file = written_run();
    if (case_file.empty()) {
        GRANARY_SKIP_UNLESS_REQUIRED("/usr/bin/python3 with vtk and numpy is absent");
    }
    struct Coding {
        const char* name;
        store::Codec predicted;
        store::Codec columns;
        double precision;
    };
    const Coding codings[] = {
        {"default", store::Codec::predicted_pack, store::Codec::lz4, 0.0},
        {"compact", store::Codec::predicted_zstd, store::Codec::shuffle_zstd, 0.0},
        {"no-predict", store::Codec::raw, store::Codec::lz4, 0.0},
        {"precision", store::Codec::predicted_pack, store::Codec::lz4, 1e-6}};
    for (const auto& c : codings) {
        SCOPED_TRACE(c.name);
        ConvertOptions o;
        o.progress = false;
        o.store.steps_per_chunk = 8;
        o.store.predicted_codec = c.predicted;
        o.store.column_codec = c.columns;
        o.store.compact_index = c.columns == store::Codec::shuffle_zstd;
        o.store.position_precision = c.precision;
        const auto out = testing::scratch_path(fmt::format("{}.granary", c.name));
        fs::remove_all(out);
        (void)convert_ensight(case_file, out, o);
        const double worst = worst_position_error(case_file, out);
        if (c.precision > 0.0) {
            EXPECT_LE(worst, c.precision);
            EXPECT_GT(worst, 0.0);
        } else {
            EXPECT_EQ(worst, 0.0);
        }
        EXPECT_TRUE(store::verify_store(store::Store::open(out)).intact());
        if (c.predicted == store::Codec::predicted_pack) {
            EXPECT_GT(predicted_share(out), 0.9);
        } else if (c.predicted == store::Codec::raw) {
            EXPECT_EQ(predicted_share(out), 0.0);
        }
    }
}

}  // namespace
}  // namespace granary::convert
