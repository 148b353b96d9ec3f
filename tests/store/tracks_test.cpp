// Tracks (the particle-major copy for trajectories) give exactly what reading every step and
// picking the particles out gives, for any selection, step range and attributes, in runs whose
// particles come and go; a damaged frame is named (chunk, frame, particle IDs) and spares every
// other particle and every step load; appends keep a store's tracks; verify checks every frame.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "converters/ensight_to_store.h"
#include "core/error.h"
#include "formats/ensight/ensight_run.h"
#include "formats/store/chunk_file.h"
#include "formats/store/store_reader.h"
#include "formats/store/store_verify.h"
#include "formats/store/track_frames.h"
#include "tests/support/file_damage.h"
#include "tests/support/scratch.h"
#include "tools/generate/dem_case.h"
#include "tools/generate/run_writer.h"

namespace granary::store {
namespace {

namespace fs = std::filesystem;
using testing::flip_byte;
using ::testing::HasSubstr;

fs::path generate_run(const std::string& case_name, std::int64_t particles, int steps) {
    const auto dir = testing::scratch_path(case_name + "-tracks-run");
    fs::remove_all(dir);
    fs::create_directories(dir);
    const auto c = generate::make_case(case_name, {particles, 3});
    generate::RunOptions o;
    o.steps = steps;
    o.shuffle = true;  // file order changes every step
    o.progress = false;
    const auto s = generate::write_run(*c, dir, o);
    return dir / s.case_file;
}

fs::path convert(const fs::path& case_file, const std::string& name, bool tracks,
                 bool append = false) {
    const auto out = testing::scratch_path(name);
    if (!append) {
        fs::remove_all(out);
    }
    convert::ConvertOptions o;
    o.progress = false;
    o.append = append;
    o.store.steps_per_chunk = 3;  // chunks of 3, 3 and 2 steps for 8
    o.store.brick_rows = 256;
    o.store.tracks = tracks;
    (void)convert::convert_ensight(case_file, out, o);
    return out;
}

// The truth: every step of [first, last] read whole and the particles picked out by ID.
Trajectories picked_from_steps(const Store& s, const std::vector<std::uint64_t>& ids,
                               std::size_t first, std::size_t last,
                               const std::vector<std::string>& attributes) {
    Trajectories t;
    t.ids = ids;
    std::sort(t.ids.begin(), t.ids.end());
    t.ids.erase(std::unique(t.ids.begin(), t.ids.end()), t.ids.end());
    t.first_step = first;
    t.steps = last - first + 1;
    t.attribute_names = s.attribute_names(attributes);
    for (const auto& n : t.attribute_names) {
        t.components.push_back(s.manifest().attribute(n)->components);
    }
    const std::size_t P = t.ids.size();
    t.present.assign(P * t.steps, 0);
    t.position.assign(P * t.steps * 3, 0.0f);
    t.attributes.resize(t.attribute_names.size());
    for (std::size_t a = 0; a < t.attributes.size(); ++a) {
        t.attributes[a].assign(P * t.steps * static_cast<std::size_t>(t.components[a]), 0.0f);
    }
    std::map<std::uint64_t, std::size_t> slot;
    for (std::size_t k = 0; k < P; ++k) {
        slot[t.ids[k]] = k;
    }
    for (std::size_t step = first; step <= last; ++step) {
        const auto p = s.read_step(step, attributes);
        for (std::size_t i = 0; i < p.count(); ++i) {
            const auto it = slot.find(p.ids[i]);
            if (it == slot.end()) {
                continue;
            }
            const auto at = t.at(it->second, step - first);
            t.present[at] = 1;
            std::copy_n(&p.position[3 * i], 3, &t.position[3 * at]);
            for (std::size_t a = 0; a < t.attributes.size(); ++a) {
                const auto nc = static_cast<std::size_t>(t.components[a]);
                std::copy_n(&p.attributes[a][nc * i], nc, &t.attributes[a][nc * at]);
            }
        }
    }
    return t;
}

// Bit for bit (NaN payloads and signed zeros too).
template <typename T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void expect_equal(const Trajectories& got, const Trajectories& want) {
    ASSERT_EQ(got.ids, want.ids);
    ASSERT_EQ(got.steps, want.steps);
    ASSERT_EQ(got.attribute_names, want.attribute_names);
    EXPECT_EQ(got.present, want.present);
    EXPECT_TRUE(same_bits(got.position, want.position));
    ASSERT_EQ(got.attributes.size(), want.attributes.size());
    for (std::size_t a = 0; a < got.attributes.size(); ++a) {
        EXPECT_TRUE(same_bits(got.attributes[a], want.attributes[a])) << got.attribute_names[a];
    }
}

std::vector<std::uint64_t> sample(const std::vector<std::uint64_t>& all, std::size_t n,
                                  unsigned seed) {
    std::vector<std::uint64_t> out;
    std::mt19937 rng(seed);
    std::sample(all.begin(), all.end(), std::back_inserter(out), n, rng);
    return out;
}

void expect_tracks_match(const std::string& case_name, std::int64_t particles) {
    SCOPED_TRACE(case_name);
    const auto run = generate_run(case_name, particles, 8);
    const auto with = Store::open(convert(run, case_name + "-tracks.granary", true));
    const auto without = Store::open(convert(run, case_name + "-columns.granary", false));
    EXPECT_TRUE(with.manifest().tracks);
    EXPECT_FALSE(without.manifest().tracks);
    const std::size_t S = with.step_count();
    ASSERT_EQ(S, 8u);
    const auto all = with.particle_ids(0, S - 1);
    ASSERT_GT(all.size(), 100u);
    // IDs the store does not have: below, between (if any gap) and above its range.
    auto with_strangers = sample(all, 37, 1);
    with_strangers.push_back(all.back() + 1000);
    with_strangers.push_back(0);
    with_strangers.push_back(all.front());  // a duplicate is ignored
    struct Query {
        std::vector<std::uint64_t> ids;
        std::size_t first, last;
        std::vector<std::string> attributes;
    };
    const std::vector<Query> queries = {
        {all, 0, S - 1, {}},                           // every particle, every step
        {sample(all, 50, 2), 0, S - 1, {"position"}},  // positions alone
        {sample(all, 50, 3), 2, 6, {}},                // steps across chunk boundaries
        {sample(all, 10, 4), 4, 4, {}},                // one step inside a chunk
        {with_strangers, 1, S - 1, {}},                // IDs the store lacks
        {{all.front(), all.back()}, 0, S - 1, {}},     // first and last frame
    };
    for (std::size_t q = 0; q < queries.size(); ++q) {
        SCOPED_TRACE(q);
        const auto& query = queries[q];
        const auto truth =
            picked_from_steps(without, query.ids, query.first, query.last, query.attributes);
        expect_equal(with.read_trajectories(query.ids, query.first, query.last, query.attributes),
                     truth);
        expect_equal(
            without.read_trajectories(query.ids, query.first, query.last, query.attributes), truth);
    }
    // The step loads are those of the store without tracks.
    for (std::size_t step = 0; step < S; ++step) {
        const auto a = with.read_step(step);
        const auto b = without.read_step(step);
        EXPECT_EQ(a.ids, b.ids);
        EXPECT_TRUE(same_bits(a.position, b.position));
    }
    const auto report = verify_store(with);
    EXPECT_TRUE(report.intact()) << (report.problems.empty() ? "" : describe(report.problems[0]));
    // The copy costs about the raw size of the particle columns once more.
    EXPECT_GT(with.manifest().stored_bytes(), without.manifest().stored_bytes());
}

TEST(StoreTracks, TrajectoriesEqualEveryStepReadAndPickedInTheRibbonBlender) {
    expect_tracks_match("ribbon-blender", 1500);
}

TEST(StoreTracks, TrajectoriesEqualEveryStepReadAndPickedInAConveyorWithBirthsAndDeaths) {
    expect_tracks_match("conveyor", 2500);
}

TEST(StoreTracks, ADamagedFrameIsNamedAndSparesOtherParticlesAndEveryStepLoad) {
    const auto run = generate_run("ribbon-blender", 1500, 8);
    const auto path = convert(run, "damaged-tracks.granary", true);
    std::vector<std::uint64_t> all;
    std::uint64_t frame_offset = 0;
    std::size_t frame_bytes = 0;
    {
        const auto s = Store::open(path);
        all = s.particle_ids(0, 2);
        const auto& c = s.manifest().chunks[0];
        const ChunkReader reader(path / c.file, c.seal);
        std::vector<std::size_t> components;
        for (const auto& a : s.manifest().attributes) {
            components.push_back(static_cast<std::size_t>(a.components));
        }
        const auto blocks = find_tracks(reader, components, c.rows, c.steps);
        ASSERT_TRUE(blocks);
        EXPECT_EQ(blocks.shape.frame_particles, kTrackFrameParticles);
        frame_bytes = blocks.shape.frame_bytes(kTrackFrameParticles);
        // A value byte in frame 5 of chunk 0, past its IDs.
        frame_offset = blocks.tracks->offset + 5 * frame_bytes;
        flip_byte(path / c.file, frame_offset + kTrackFrameParticles * 8 + 40);
    }
    const auto s = Store::open(path);
    ASSERT_GE(all.size(), 6 * kTrackFrameParticles);
    const std::uint64_t damaged = all[5 * kTrackFrameParticles + 2];  // in frame 5
    const std::uint64_t intact = all[9 * kTrackFrameParticles];       // in frame 9
    try {
        (void)s.read_trajectories(std::vector<std::uint64_t>{damaged}, 0, 7, {});
        ADD_FAILURE() << "a damaged frame was read";
    } catch (const FormatError& e) {
        const std::string m = e.full_message();
        EXPECT_THAT(m, HasSubstr("c000000.gch"));
        EXPECT_THAT(m, HasSubstr("tracks frame 5"));
        EXPECT_THAT(m, HasSubstr(std::to_string(all[5 * kTrackFrameParticles])));
        EXPECT_THAT(m, HasSubstr("fails its checksum"));
        EXPECT_THAT(m, HasSubstr(std::to_string(frame_offset)));
    }
    const std::vector<std::uint64_t> spared = {intact, all.front(), all.back()};
    expect_equal(s.read_trajectories(spared, 0, 7, {}), picked_from_steps(s, spared, 0, 7, {}));
    for (std::size_t step = 0; step < s.step_count(); ++step) {
        EXPECT_NO_THROW((void)s.read_step(step)) << step;
    }
    const auto report = verify_store(Store::open(path));
    ASSERT_FALSE(report.intact());
    bool named = false;
    for (const auto& p : report.problems) {
        named = named || (p.file == "chunks/c000000.gch" && p.block == "tracks");
    }
    EXPECT_TRUE(named) << describe(report.problems[0]);
}

TEST(StoreTracks, AnAppendKeepsTheStoresTracks) {
    const auto run = generate_run("ribbon-blender", 1200, 8);
    // The first 4 steps, then the rest appended, against a store of all 8 in one go.
    const auto early = run.parent_path() / "early.case";
    {
        std::ifstream in(run);
        std::stringstream text;
        text << in.rdbuf();
        auto s = text.str();
        const auto at = s.find("number of steps:");
        ASSERT_NE(at, std::string::npos);
        s.replace(at, s.find('\n', at) - at, "number of steps: 4");
        const auto tv = s.find("time values:");
        ASSERT_NE(tv, std::string::npos);
        std::string times = "time values:";
        const auto full = ensight::EnsightRun::open(run);
        for (std::size_t k = 0; k < 4; ++k) {
            times += fmt::format(" {}", full.times()[k]);
        }
        std::ofstream(early) << s.substr(0, tv) + times + "\n";
    }
    const auto appended = convert(early, "appended-tracks.granary", true);
    (void)convert(run, "appended-tracks.granary", false, true);  // the store's choice wins
    const auto a = Store::open(appended);
    ASSERT_EQ(a.step_count(), 8u);
    EXPECT_TRUE(a.manifest().tracks);
    for (const auto& c : a.manifest().chunks) {
        const ChunkReader reader(appended / c.file, c.seal);
        EXPECT_NE(reader.find({BlockKind::track_fences, 0, 0, ""}), nullptr) << c.file;
    }
    const auto all = a.particle_ids(0, 7);
    expect_equal(a.read_trajectories(all, 0, 7, {}), picked_from_steps(a, all, 0, 7, {}));
}

}  // namespace
}  // namespace granary::store
