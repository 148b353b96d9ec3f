// EnSight → store → back: every generated case and file variant converts and reads back
// bit-exact against the EnSight reader's own output, particle by particle matched by ID; parts
// and their variables too; pathlines from the store equal the generator's analytic trajectories.
#include "converters/ensight_to_store.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <numeric>

#include "core/error.h"
#include "filters/pathlines/pathlines.h"
#include "formats/ensight/case_file_writer.h"
#include "formats/ensight/ensight_run.h"
#include "formats/ensight/geometry_writer.h"
#include "formats/ensight/variable_writer.h"
#include "formats/store/store_reader.h"
#include "tests/support/scratch.h"
#include "tools/generate/dem_case.h"
#include "tools/generate/run_writer.h"

namespace granary::convert {
namespace {

namespace fs = std::filesystem;
using ensight::ByteOrder;
using ensight::Dialect;
using ensight::Encoding;
using ensight::IdMode;
using ::testing::HasSubstr;

struct Variant {
    const char* name;
    const char* case_name;
    std::int64_t particles;
    Dialect dialect;
    Encoding encoding;
    ByteOrder order;
    bool ids;
    bool shuffle;
    IdSource source;
};

fs::path generate(const Variant& v, int steps) {
    const auto dir = testing::scratch_path(std::string(v.name) + "-run");
    fs::remove_all(dir);
    fs::create_directories(dir);
    const auto c = generate::make_case(v.case_name, {v.particles, 7});
    generate::RunOptions o;
    o.write = {v.dialect, v.encoding, v.order, IdMode::given, IdMode::given};
    o.steps = steps;
    o.shuffle = v.shuffle;
    o.particle_ids = v.ids;
    o.progress = false;
    const auto s = generate::write_run(*c, dir, o);
    return dir / s.case_file;
}

// Row order of `ids` sorted by ID.
std::vector<std::size_t> by_id(const std::vector<std::uint64_t>& ids) {
    std::vector<std::size_t> order(ids.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(), [&](auto a, auto b) { return ids[a] < ids[b]; });
    return order;
}

bool same_bits(const float* a, const float* b, std::size_t n) {
    return std::memcmp(a, b, n * sizeof(float)) == 0;
}

void expect_round_trip(const Variant& v) {
    SCOPED_TRACE(v.name);
    const auto case_file = generate(v, 6);
    const auto store_path = testing::scratch_path(std::string(v.name) + ".granary");
    fs::remove_all(store_path);
    ConvertOptions o;
    o.ids = v.source;
    o.progress = false;
    o.store.steps_per_chunk = 4;  // two chunks, the second one short
    o.store.brick_rows = 256;     // many bricks even for small runs
    const auto summary = convert_ensight(case_file, store_path, o);
    EXPECT_EQ(summary.steps_written, 6u);
    EXPECT_EQ(summary.chunks_written, 2u);

    const auto run = ensight::EnsightRun::open(case_file);
    const auto store = store::Store::open(store_path);
    ASSERT_EQ(store.step_count(), run.step_count());
    const auto names = store.attribute_names({});
    for (std::size_t step = 0; step < run.step_count(); ++step) {
        SCOPED_TRACE(step);
        const auto e = run.load(step);
        const auto s = store.read_step(step);
        ASSERT_TRUE(e.particles);
        const std::size_t n = e.particles->count();
        ASSERT_EQ(s.count(), n);
        EXPECT_EQ(store.manifest().steps[step].time, e.time);
        // The reference IDs: from the file, or what --ids order means (file order).
        std::vector<std::uint64_t> ids(n);
        for (std::size_t i = 0; i < n; ++i) {
            ids[i] = v.source == IdSource::order ? i + 1
                                                 : static_cast<std::uint64_t>(e.particles->ids[i]);
        }
        if (v.source == IdSource::track) {
            // Tracked IDs are the tracker's own numbers (their links are checked against the
            // true ones in the tracker's test): here every position must be there, bit-exact.
            auto triples = [](const std::vector<float>& xyz) {
                std::vector<std::array<float, 3>> t(xyz.size() / 3);
                std::memcpy(t.data(), xyz.data(), xyz.size() * sizeof(float));
                std::sort(t.begin(), t.end());
                return t;
            };
            EXPECT_EQ(triples(s.position), triples(e.particles->xyz));
            std::set<std::uint64_t> unique(s.ids.begin(), s.ids.end());
            EXPECT_EQ(unique.size(), n) << "tracked IDs must be unique within a step";
            continue;
        }
        const auto eo = by_id(ids);
        const auto so = by_id(s.ids);
        for (std::size_t k = 0; k < n; ++k) {
            const auto i = eo[k];
            const auto j = so[k];
            ASSERT_EQ(s.ids[j], ids[i]);
            ASSERT_TRUE(same_bits(&s.position[3 * j], &e.particles->xyz[3 * i], 3)) << k;
        }
        for (std::size_t a = 0; a < names.size(); ++a) {
            const ensight::VariableData* ev = nullptr;
            for (const auto& var : e.variables) {
                ev = var.name == names[a] ? &var : ev;
            }
            ASSERT_NE(ev, nullptr) << names[a];
            const auto nc = static_cast<std::size_t>(ev->components);
            for (std::size_t k = 0; k < n; ++k) {
                ASSERT_TRUE(
                    same_bits(&s.attributes[a][nc * so[k]], &ev->particle_values[nc * eo[k]], nc))
                    << names[a] << " particle " << k;
            }
        }
        // Parts: coordinates, elements and node variables as read from the geometry files.
        const auto parts = store.read_parts(step);
        ASSERT_TRUE(e.geometry);
        ASSERT_EQ(parts.size(), e.geometry->parts.size());
        for (std::size_t k = 0; k < parts.size(); ++k) {
            const auto& g = e.geometry->parts[k];
            EXPECT_EQ(parts[k].name, g.name);
            ASSERT_EQ(parts[k].xyz.size(), 3 * g.node_count());
            for (std::size_t i = 0; i < g.node_count(); ++i) {
                ASSERT_EQ(parts[k].xyz[3 * i], g.x[i]) << "part " << k << " node " << i;
                ASSERT_EQ(parts[k].xyz[3 * i + 1], g.y[i]) << "part " << k << " node " << i;
                ASSERT_EQ(parts[k].xyz[3 * i + 2], g.z[i]) << "part " << k << " node " << i;
            }
            ASSERT_EQ(parts[k].elements.size(), g.blocks.size());
            for (std::size_t b = 0; b < g.blocks.size(); ++b) {
                EXPECT_EQ(parts[k].elements[b].connectivity, g.blocks[b].connectivity);
                EXPECT_EQ(parts[k].elements[b].count, g.blocks[b].element_count());
            }
            const auto& pv = store.manifest().part_variables;
            for (std::size_t var = 0; var < pv.size(); ++var) {
                for (const auto& ev : e.variables) {
                    if (ev.name == pv[var].name && k < ev.part_values.size()) {
                        ASSERT_EQ(parts[k].values[var].size(), ev.part_values[k].size());
                        EXPECT_TRUE(same_bits(parts[k].values[var].data(), ev.part_values[k].data(),
                                              ev.part_values[k].size()))
                            << ev.name;
                    }
                }
            }
        }
    }
}

TEST(ConvertEnsight, EveryVariantReadsBackBitExactMatchedById) {
    const Variant variants[] = {
        {"gold-cbin-little-shuffled", "ribbon-blender", 1500, Dialect::gold, Encoding::c_binary,
         ByteOrder::little, true, true, IdSource::file},
        {"gold-fbin-big", "ribbon-blender", 1500, Dialect::gold, Encoding::fortran_binary,
         ByteOrder::big, true, false, IdSource::file},
        {"gold-ascii-shuffled", "spouted-bed", 1500, Dialect::gold, Encoding::ascii,
         ByteOrder::little, true, true, IdSource::file},
        {"six-cbin-big-shuffled", "spouted-bed", 1500, Dialect::ensight6, Encoding::c_binary,
         ByteOrder::big, true, true, IdSource::file},
        {"six-ascii", "ribbon-blender", 1000, Dialect::ensight6, Encoding::ascii, ByteOrder::little,
         true, false, IdSource::file},
        {"six-fbin-little-ids-off", "ribbon-blender", 1000, Dialect::ensight6,
         Encoding::fortran_binary, ByteOrder::little, false, false, IdSource::order},
    };
    for (const auto& v : variants) {
        expect_round_trip(v);
    }
}

TEST(ConvertEnsight, ConveyorWithBirthsAndDeathsReadsBackAndPathlinesEndAndStart) {
    const Variant v{"conveyor",        "conveyor", 3000, Dialect::gold, Encoding::c_binary,
                    ByteOrder::little, true,       true, IdSource::file};
    expect_round_trip(v);
    const auto store = store::Store::open(testing::scratch_path("conveyor.granary"));
    std::set<std::uint64_t> counts;
    for (const auto& s : store.manifest().steps) {
        counts.insert(s.particles);
    }
    EXPECT_GT(counts.size(), 1u) << "the conveyor's particle count should change";
    // Every particle's pathlines cover exactly the steps where it is present: a line ends when
    // the particle leaves and a new one starts when it enters.
    std::vector<std::set<std::uint64_t>> present;
    for (std::size_t step = 0; step < store.step_count(); ++step) {
        const auto p = store.read_step(step, {"position"});
        present.emplace_back(p.ids.begin(), p.ids.end());
    }
    struct Check final : filters::PathlineSink {
        const std::vector<std::set<std::uint64_t>>* present = nullptr;
        std::size_t samples = 0;
        std::size_t late_starts = 0;
        std::size_t early_ends = 0;
        void begin(const std::vector<std::string>&, const std::vector<int>&) override {}
        void line(const filters::Pathline& l) override {
            const auto& p = *present;
            for (std::size_t k = 0; k < l.steps.size(); ++k) {
                EXPECT_TRUE(p[l.steps[k]].count(l.id)) << l.id;
                if (k > 0) {
                    EXPECT_EQ(l.steps[k], l.steps[k - 1] + 1);
                }
            }
            if (l.steps.front() > 0) {
                EXPECT_FALSE(p[l.steps.front() - 1].count(l.id)) << l.id;
                ++late_starts;
            }
            if (l.steps.back() + 1 < p.size()) {
                EXPECT_FALSE(p[l.steps.back() + 1].count(l.id)) << l.id;
                ++early_ends;
            }
            samples += l.steps.size();
        }
        void finish() override {}
    } check;
    check.present = &present;
    filters::PathlineRequest r;
    r.all = true;
    r.batch_bytes = 64 << 10;  // several batches
    const auto summary = filters::extract_pathlines(store, r, check);
    std::size_t total = 0;
    for (const auto& s : present) {
        total += s.size();
    }
    EXPECT_EQ(check.samples, total) << "every particle at every step is on exactly one line";
    EXPECT_GT(summary.batches, 1u);
    EXPECT_GT(check.late_starts, 0u);
    EXPECT_GT(check.early_ends, 0u);
}

TEST(ConvertEnsight, IdsOffWithTrackingAndChangingCountsConverts) {
    const Variant v{"conveyor-track",  "conveyor", 3000, Dialect::gold,  Encoding::c_binary,
                    ByteOrder::little, false,      true, IdSource::track};
    expect_round_trip(v);
    const auto m = store::read_manifest(testing::scratch_path("conveyor-track.granary"));
    EXPECT_EQ(m.ids.source, "track");
    EXPECT_GT(m.ids.linked, 0u);
}

TEST(ConvertEnsight, PathlinesFromTheStoreEqualTheAnalyticTrajectories) {
    const Variant v{"analytic",         "ribbon-blender",  3000, Dialect::gold,
                    Encoding::c_binary, ByteOrder::little, true, true,
                    IdSource::file};
    const auto case_file = generate(v, 12);
    const auto store_path = testing::scratch_path("analytic.granary");
    fs::remove_all(store_path);
    ConvertOptions o;
    o.progress = false;
    o.store.steps_per_chunk = 5;
    o.store.brick_rows = 512;
    (void)convert_ensight(case_file, store_path, o);
    const auto store = store::Store::open(store_path);
    const auto c = generate::make_case("ribbon-blender", {3000, 7});

    struct Collect final : filters::PathlineSink {
        std::vector<filters::Pathline> lines;
        std::vector<std::vector<float>> xyz;
        std::vector<std::vector<std::size_t>> steps;
        void begin(const std::vector<std::string>&, const std::vector<int>&) override {}
        void line(const filters::Pathline& l) override {
            xyz.emplace_back(l.xyz.begin(), l.xyz.end());
            steps.emplace_back(l.steps.begin(), l.steps.end());
            lines.push_back({l.id, {}, {}, {}, {}});
        }
        void finish() override {}
    } sink;
    filters::PathlineRequest r;
    r.ids = {1, 17, 1500, 2999, 3000};
    r.attributes = {"velocity"};
    const auto summary = filters::extract_pathlines(store, r, sink);
    ASSERT_EQ(summary.lines, r.ids.size());
    for (std::size_t l = 0; l < sink.lines.size(); ++l) {
        ASSERT_EQ(sink.steps[l].size(), 12u);
        for (std::size_t k = 0; k < 12; ++k) {
            const auto truth = c->particles(store.manifest().steps[k].time);
            const auto at = std::find(truth.id.begin(), truth.id.end(),
                                      static_cast<std::int32_t>(sink.lines[l].id));
            ASSERT_NE(at, truth.id.end());
            const auto& p = truth.position[static_cast<std::size_t>(at - truth.id.begin())];
            EXPECT_EQ(sink.xyz[l][3 * k], static_cast<float>(p.x));
            EXPECT_EQ(sink.xyz[l][3 * k + 1], static_cast<float>(p.y));
            EXPECT_EQ(sink.xyz[l][3 * k + 2], static_cast<float>(p.z));
        }
    }
    // A box query at a step returns exactly the particles inside, as brute force finds them.
    const store::Box box = {0.1, -0.05, -0.2, 0.3, 0.05, 0.0};
    const auto inside = store.read_step(4, {"radius"}, box);
    const auto full = store.read_step(4, {"radius"});
    std::vector<std::uint64_t> brute;
    for (std::size_t i = 0; i < full.count(); ++i) {
        const float* q = &full.position[3 * i];
        if (q[0] >= box[0] && q[0] <= box[3] && q[1] >= box[1] && q[1] <= box[4] &&
            q[2] >= box[2] && q[2] <= box[5]) {
            brute.push_back(full.ids[i]);
        }
    }
    auto got = inside.ids;
    std::sort(got.begin(), got.end());
    std::sort(brute.begin(), brute.end());
    EXPECT_FALSE(brute.empty());
    EXPECT_EQ(got, brute);
    EXPECT_EQ(inside.attributes.at(0).size(), got.size());
}

TEST(ConvertEnsight, RefusesWhatDoesNotFitTheRun) {
    const Variant v{"refuse",          "conveyor", 2000,  Dialect::gold,  Encoding::c_binary,
                    ByteOrder::little, true,       false, IdSource::order};
    const auto case_file = generate(v, 3);
    ConvertOptions o;
    o.progress = false;
    o.ids = IdSource::order;
    const auto out = testing::scratch_path("refuse.granary");
    fs::remove_all(out);
    try {
        (void)convert_ensight(case_file, out, o);
        FAIL() << "changing counts converted with --ids order";
    } catch (const ValueError& e) {
        EXPECT_THAT(e.what(), HasSubstr("--ids order needs the same particle count"));
    }
    EXPECT_FALSE(fs::exists(out)) << "a failed conversion must leave no store";
    o.ids = IdSource::variable;
    o.id_variable = "nonexistent";
    EXPECT_THROW((void)convert_ensight(case_file, out, o), ValueError);
}

// Converts the first 5 of 9 steps, appends the rest, and compares with a fresh conversion.
void expect_append_equals_fresh(const Variant& v) {
    SCOPED_TRACE(v.name);
    const auto case_file = generate(v, 9);
    // The run as it was after 5 steps: the same files, a case file listing 5 time values.
    const auto early = case_file.parent_path() / "early.case";
    {
        std::ifstream in(case_file);
        std::stringstream text;
        text << in.rdbuf();
        auto s = text.str();
        const auto at = s.find("number of steps:");
        ASSERT_NE(at, std::string::npos);
        const auto eol = s.find('\n', at);
        s.replace(at, eol - at, "number of steps: 5");
        const auto tv = s.find("time values:");
        ASSERT_NE(tv, std::string::npos);
        std::string times = "time values:";
        const auto full = ensight::EnsightRun::open(case_file);
        for (std::size_t k = 0; k < 5; ++k) {
            times += fmt::format(" {}", full.times()[k]);
        }
        s = s.substr(0, tv) + times + "\n";
        std::ofstream(early) << s;
    }
    const auto out = testing::scratch_path(std::string(v.name) + ".granary");
    fs::remove_all(out);
    ConvertOptions o;
    o.progress = false;
    o.ids = v.source;
    o.store.steps_per_chunk = 2;
    (void)convert_ensight(early, out, o);
    const auto before = store::read_manifest(out);
    ASSERT_EQ(before.steps.size(), 5u);
    const auto first_chunk_time = fs::last_write_time(out / before.chunks[0].file);
    const auto old_reader = store::Store::open(out);  // opened before the append
    o.append = true;
    const auto s = convert_ensight(case_file, out, o);
    EXPECT_EQ(s.steps_written, 4u);
    const auto after = store::Store::open(out);
    ASSERT_EQ(after.step_count(), 9u);
    EXPECT_EQ(fs::last_write_time(out / before.chunks[0].file), first_chunk_time);
    EXPECT_EQ(old_reader.step_count(), 5u);
    EXPECT_EQ(old_reader.read_step(4).ids, after.read_step(4).ids);
    // Equal to a fresh conversion of the whole run.
    const auto fresh_path = testing::scratch_path(std::string(v.name) + "-fresh.granary");
    fs::remove_all(fresh_path);
    o.append = false;
    (void)convert_ensight(case_file, fresh_path, o);
    const auto fresh = store::Store::open(fresh_path);
    for (std::size_t step = 0; step < 9; ++step) {
        // Chunk boundaries differ (so does the row order within them): compare by ID.
        const auto a = after.read_step(step);
        const auto b = fresh.read_step(step);
        ASSERT_EQ(a.count(), b.count());
        const auto ao = by_id(a.ids);
        const auto bo = by_id(b.ids);
        for (std::size_t k = 0; k < a.count(); ++k) {
            ASSERT_EQ(a.ids[ao[k]], b.ids[bo[k]]);
            ASSERT_TRUE(same_bits(&a.position[3 * ao[k]], &b.position[3 * bo[k]], 3));
            ASSERT_TRUE(same_bits(&a.attributes[1][3 * ao[k]], &b.attributes[1][3 * bo[k]], 3));
        }
    }
    EXPECT_EQ(after.manifest().ids.max, fresh.manifest().ids.max);
    EXPECT_EQ(after.manifest().ids.linked, fresh.manifest().ids.linked);
}

TEST(ConvertEnsight, AppendAddsNewStepsWithoutRewritingOldChunks) {
    expect_append_equals_fresh({"append", "ribbon-blender", 1200, Dialect::gold, Encoding::c_binary,
                                ByteOrder::little, true, true, IdSource::file});
}

TEST(ConvertEnsight, AppendWithTrackingContinuesTheIdsOfTheStoresLastStep) {
    expect_append_equals_fresh({"append-track", "conveyor", 3000, Dialect::gold, Encoding::c_binary,
                                ByteOrder::little, false, true, IdSource::track});
}

TEST(ConvertEnsight, AppendWithOrderIdsKeepsTheCountCheck) {
    expect_append_equals_fresh({"append-order", "ribbon-blender", 1000, Dialect::ensight6,
                                Encoding::c_binary, ByteOrder::big, false, false, IdSource::order});
}

TEST(ConvertEnsight, IdVariableGivesTheIdsAndIsNotKeptAsAnAttribute) {
    // As VTK's EnSight writer does: file-order numbers as IDs, the real IDs in a float variable.
    const auto dir = testing::scratch_path("id-variable");
    fs::create_directories(dir);
    const ensight::WriteOptions w{Dialect::gold, Encoding::c_binary, ByteOrder::little, IdMode::off,
                                  IdMode::off};
    ensight::CaseFile c;
    c.measured_file = "p.***.mgeo";
    ensight::Part wall;
    wall.number = 1;
    wall.name = "wall";
    wall.x = {0.0f, 1.0f, 1.0f, 0.0f};
    wall.y = {0.0f, 0.0f, 1.0f, 1.0f};
    wall.z = {0.0f, 0.0f, 0.0f, 0.0f};
    wall.blocks.push_back({ensight::ElementType::quad4, {0, 1, 2, 3}, {}, {}, {}});
    ensight::write_geometry(dir / "wall.geo", std::vector<ensight::Part>{wall}, w, "wall");
    c.model_file = "wall.geo";
    c.model_transient = false;
    c.variables = {{"scalar per measured node", "pid", "p.***.pid", true},
                   {"scalar per measured node", "radius", "p.***.radius", true}};
    std::vector<std::vector<float>> true_ids = {{40, 7, 1000, 3}, {7, 3, 40, 1000, 55}};
    for (int s = 0; s < 2; ++s) {
        const auto& ids = true_ids[static_cast<std::size_t>(s)];
        ensight::MeasuredParticles m;
        std::vector<float> radius;
        for (std::size_t i = 0; i < ids.size(); ++i) {
            m.ids.push_back(static_cast<std::int32_t>(i + 1));
            m.xyz.insert(m.xyz.end(), {ids[i], 2.0f * ids[i], static_cast<float>(s)});
            radius.push_back(0.001f * ids[i]);
        }
        ensight::write_measured_geometry(dir / ensight::step_file_name(c.measured_file, s), m, w,
                                         "particles");
        ensight::write_measured_variable(dir / ensight::step_file_name("p.***.pid", s), ids, 1, w,
                                         "pid");
        ensight::write_measured_variable(dir / ensight::step_file_name("p.***.radius", s), radius,
                                         1, w, "radius");
        c.times.push_back(0.5 * s);
    }
    ensight::write_case_file(dir / "p.case", c);
    ConvertOptions o;
    o.progress = false;
    o.ids = IdSource::variable;
    o.id_variable = "pid";
    const auto out = testing::scratch_path("id-variable.granary");
    fs::remove_all(out);
    (void)convert_ensight(dir / "p.case", out, o);
    const auto store = store::Store::open(out);
    EXPECT_EQ(store.attribute_names({}), std::vector<std::string>{"radius"});
    for (std::size_t s = 0; s < 2; ++s) {
        const auto p = store.read_step(s);
        ASSERT_EQ(p.count(), true_ids[s].size());
        for (std::size_t i = 0; i < p.count(); ++i) {
            // Each particle's x was written as its true ID, its radius as ID / 1000.
            EXPECT_EQ(static_cast<float>(p.ids[i]), p.position[3 * i]);
            EXPECT_EQ(p.attributes[0][i], 0.001f * static_cast<float>(p.ids[i]));
        }
    }
    EXPECT_EQ(store.manifest().ids.max, 1000u);
}

}  // namespace
}  // namespace granary::convert
