// Predicted column blocks: every float bit pattern survives both codecs and both predictors
// exactly; a good prediction packs small; damaged blocks are refused, never decoded short.
// Chunks built step by step: particles that appear later in a chunk, across brick boundaries,
// read back bit for bit by ID, in any order of steps, and damage spoils only the steps
// predicted from it.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <fstream>
#include <map>
#include <random>

#include "core/error.h"
#include "formats/store/chunk_file.h"
#include "formats/store/predicted_codec.h"
#include "formats/store/store_reader.h"
#include "formats/store/store_verify.h"
#include "formats/store/store_writer.h"
#include "tests/support/scratch.h"

namespace granary::store {
namespace {

using ::testing::HasSubstr;

std::vector<float> random_bits(std::size_t n, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::vector<float> v(n);
    for (auto& x : v) {
        x = std::bit_cast<float>(static_cast<std::uint32_t>(rng()));
    }
    // The edge cases among them: ±0, ±inf, a quiet and a signalling NaN, denormals.
    const std::uint32_t edges[] = {0x00000000u, 0x80000000u, 0x7f800000u, 0xff800000u,
                                   0x7fc00001u, 0x7f800001u, 0x00000001u, 0x807fffffu};
    for (std::size_t i = 0; i < std::size(edges) && i < n; ++i) {
        v[i] = std::bit_cast<float>(edges[i]);
    }
    return v;
}

bool same_bits(std::span<const float> a, std::span<const float> b) {
    return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](float x, float y) {
               return std::bit_cast<std::uint32_t>(x) == std::bit_cast<std::uint32_t>(y);
           });
}

TEST(PredictedCodec, EveryBitPatternRoundTripsWithBothCodecsAndPredictors) {
    for (const std::size_t n : {std::size_t{3}, std::size_t{96}, std::size_t{4096 * 3 + 21}}) {
        const auto values = random_bits(n, 1);
        const auto previous = random_bits(n, 2);
        const auto v0 = random_bits(n, 3);
        const auto v1 = random_bits(n, 4);
        for (const auto predictor : {Predictor::previous, Predictor::trapezoid}) {
            Prediction p{predictor, previous, v0, v1, 2, 0.005f};
            for (const auto codec : {Codec::predicted_pack, Codec::predicted_zstd}) {
                const auto b = encode_predicted(values, 3, p, codec, 1, 1000);
                ASSERT_TRUE(b.has_value());
                EXPECT_EQ(predicted_header(b->stored()).velocity_attribute,
                          predictor == Predictor::trapezoid ? 2 : 0);
                std::vector<float> out(n);
                decode_predicted(codec, b->stored(), 3, p, out);
                EXPECT_TRUE(same_bits(out, values)) << codec_name(codec) << " n " << n;
            }
        }
    }
}

TEST(PredictedCodec, AGoodPredictionPacksSmallAndAPoorOneIsDeclined) {
    // Particles moving at constant velocity between frames: the trapezoid predicts them to
    // within a few float steps.
    const std::size_t n = 3 * 4096;
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> place(0.05f, 0.45f);
    std::uniform_real_distribution<float> speed(-0.5f, 0.5f);
    std::vector<float> before(n), velocity(n), now(n);
    for (std::size_t i = 0; i < n; ++i) {
        before[i] = place(rng);
        velocity[i] = speed(rng);
        now[i] = before[i] + 0.01f * velocity[i];
    }
    Prediction p{Predictor::trapezoid, before, velocity, velocity, 1, 0.005f};
    const auto packed = encode_predicted(now, 3, p, Codec::predicted_pack, 1);
    ASSERT_TRUE(packed.has_value());
    EXPECT_LT(packed->stored().size(), n * 4 / 6);  // under 6 bits of 32 a value
    std::vector<float> out(n);
    decode_predicted(Codec::predicted_pack, packed->stored(), 3, p, out);
    EXPECT_TRUE(same_bits(out, now));
    // Unrelated values: the residuals are as wide as the values, so the block is declined.
    const auto noise = random_bits(n, 9);
    EXPECT_FALSE(encode_predicted(noise, 3, p, Codec::predicted_pack, 1).has_value());
}

TEST(PredictedCodec, DamagedBlocksAreRefused) {
    const auto values = random_bits(300, 5);
    const auto previous = random_bits(300, 6);
    Prediction p{Predictor::previous, previous, {}, {}, 0, 0.0f};
    const auto b = encode_predicted(values, 3, p, Codec::predicted_pack, 1, 1000);
    ASSERT_TRUE(b.has_value());
    std::vector<float> out(300);
    auto bytes = std::vector<std::byte>(b->stored().begin(), b->stored().end());
    auto cut = bytes;
    cut.resize(cut.size() - 4);
    EXPECT_THROW(decode_predicted(Codec::predicted_pack, cut, 3, p, out), ValueError);
    auto wide = bytes;
    wide[kPredictedHeaderSize] = std::byte{33};  // a group 33 bits wide
    EXPECT_THROW(decode_predicted(Codec::predicted_pack, wide, 3, p, out), ValueError);
    auto other = bytes;
    other[0] = std::byte{7};  // an unknown predictor
    EXPECT_THROW(decode_predicted(Codec::predicted_pack, other, 3, p, out), ValueError);
    EXPECT_THROW(decode_predicted(
                     Codec::predicted_pack, bytes, 3,
                     Prediction{Predictor::trapezoid, previous, previous, previous, 0, 1.0f}, out),
                 ValueError);
}

// A run whose particles move smoothly, some of them appearing only at later steps (IDs 1000+
// from step 2 on, 40 more each step), with few rows per brick so that newcomers fill partial
// bricks and open new ones within a chunk.
std::vector<StepContent> run_with_newcomers(std::size_t steps) {
    std::vector<StepContent> run;
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (std::size_t s = 0; s < steps; ++s) {
        StepContent c;
        c.particles.time = 0.01 * static_cast<double>(s);
        const std::size_t born = s >= 2 ? 40 * (s - 1) : 0;
        std::vector<std::uint64_t> ids;
        for (std::uint64_t i = 0; i < 150; ++i) {
            ids.push_back(i + 1);
        }
        for (std::uint64_t i = 0; i < born; ++i) {
            ids.push_back(1000 + i);
        }
        std::shuffle(ids.begin(), ids.end(), rng);
        c.particles.attributes.resize(2);
        for (const auto id : ids) {
            const auto t = static_cast<float>(c.particles.time);
            const auto f = static_cast<float>(id);
            c.particles.ids.push_back(id);
            c.particles.position.insert(c.particles.position.end(),
                                        {0.001f * f + t, 0.5f + 0.2f * t, u(rng) * 1e-6f});
            c.particles.attributes[0].insert(c.particles.attributes[0].end(), {1.0f, 0.2f, u(rng)});
            c.particles.attributes[1].push_back(f < 1000 ? 0.001f : 0.002f);
        }
        run.push_back(std::move(c));
    }
    return run;
}

std::filesystem::path write_store(const std::filesystem::path& dir,
                                  const std::vector<StepContent>& run, Codec predicted,
                                  double precision = 0.0, bool tracks = false) {
    Manifest header;
    header.generator = "predicted_test";
    header.attributes = {{"position", ValueType::float32, 3, Codec::raw, {}, {}},
                         {"velocity", ValueType::float32, 3, Codec::lz4, {}, {}},
                         {"radius", ValueType::float32, 1, Codec::lz4, {}, {}}};
    StoreOptions options;
    options.brick_rows = 64;
    options.steps_per_chunk = 5;
    options.predicted_codec = predicted;
    options.position_precision = precision;
    options.tracks = tracks;
    const auto path = dir / "run.granary";
    StoreWriter writer(path, header, options, false);
    writer.predict_positions_from("velocity");
    for (std::size_t first = 0, number = 0; first < run.size(); first += 5, ++number) {
        auto builder = writer.start_chunk(number);
        for (std::size_t s = first; s < std::min(run.size(), first + 5); ++s) {
            builder.add(run[s], false);
        }
        writer.commit(writer.finish_chunk(number, std::move(builder)));
    }
    writer.finish();
    return path;
}

// Step `s` read back matches the run's particles bit for bit, matched by ID.
void expect_step(const Store& store, const std::vector<StepContent>& run, std::size_t s) {
    const auto p = store.read_step(s);
    const auto& want = run[s].particles;
    ASSERT_EQ(p.count(), want.count()) << "step " << s;
    std::map<std::uint64_t, std::size_t> at;
    for (std::size_t i = 0; i < want.count(); ++i) {
        at[want.ids[i]] = i;
    }
    for (std::size_t i = 0; i < p.count(); ++i) {
        ASSERT_EQ(at.count(p.ids[i]), 1u) << "step " << s << " ID " << p.ids[i];
        const auto j = at[p.ids[i]];
        ASSERT_TRUE(same_bits(std::span(p.position).subspan(3 * i, 3),
                              std::span(want.position).subspan(3 * j, 3)));
        ASSERT_TRUE(same_bits(std::span(p.attributes[0]).subspan(3 * i, 3),
                              std::span(want.attributes[0]).subspan(3 * j, 3)));
        ASSERT_EQ(std::bit_cast<std::uint32_t>(p.attributes[1][i]),
                  std::bit_cast<std::uint32_t>(want.attributes[1][j]));
    }
}

TEST(ChunkBuilder, ParticlesAppearingLaterReadBackExactlyInAnyOrderOfSteps) {
    const auto dir = granary::testing::scratch_path("predicted-newcomers");
    const auto run = run_with_newcomers(12);
    for (const auto codec : {Codec::predicted_pack, Codec::predicted_zstd, Codec::raw}) {
        const auto path = write_store(dir / std::string(codec_name(codec)), run, codec);
        const auto store = Store::open(path);
        ASSERT_EQ(store.step_count(), run.size());
        for (std::size_t s = 0; s < run.size(); ++s) {
            expect_step(store, run, s);
        }
        for (std::size_t s = run.size(); s-- > 0;) {  // backwards: each chain decoded anew
            expect_step(store, run, s);
        }
        EXPECT_TRUE(verify_store(store).intact());
        // Particles born at step 7 have rows only in chunk 1 (steps 5-9) and are absent at
        // its steps 5 and 6.
        const auto t = store.read_trajectories(std::vector<std::uint64_t>{1000 + 200}, 0, 11, {});
        ASSERT_EQ(t.ids.size(), 1u);
        for (std::size_t s = 0; s < 12; ++s) {
            EXPECT_EQ(t.present[t.at(0, s)] != 0, s >= 7) << "step " << s;
        }
    }
}

// Every particle at every step (each step read straight into the output), positions moving
// with their velocities, so the trapezoid predicts them from the velocity's chain.
std::vector<StepContent> steady_run(std::size_t steps) {
    std::vector<StepContent> run;
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::vector<float> x(3 * 300);
    for (auto& v : x) {
        v = u(rng);
    }
    for (std::size_t s = 0; s < steps; ++s) {
        StepContent c;
        c.particles.time = 0.01 * static_cast<double>(s);
        c.particles.attributes.resize(2);
        for (std::uint64_t i = 0; i < 300; ++i) {
            c.particles.ids.push_back(i + 1);
            for (int a = 0; a < 3; ++a) {
                const float v = 0.5f * u(rng);
                x[3 * i + a] += 0.01f * v;
                c.particles.position.push_back(x[3 * i + a]);
                c.particles.attributes[0].push_back(v);
            }
            c.particles.attributes[1].push_back(0.001f * static_cast<float>(1 + i % 3));
        }
        run.push_back(std::move(c));
    }
    return run;
}

// A read that does not keep the decoded columns drops each brick's as soon as it has taken
// them: every step still reads back exactly, in any order and mixed with reads that keep.
TEST(ChunkBuilder, ReadsThatDoNotKeepTheDecodedColumnsReadBackExactly) {
    const auto dir = granary::testing::scratch_path("predicted-no-keep");
    const auto run = steady_run(12);
    for (const auto codec : {Codec::predicted_pack, Codec::predicted_zstd}) {
        const auto path = write_store(dir / std::string(codec_name(codec)), run, codec);
        const auto store = Store::open(path);
        store.keep_decoded(false);
        for (std::size_t s = 0; s < run.size(); ++s) {
            expect_step(store, run, s);
        }
        for (const std::size_t s : {9, 3, 4, 11, 0, 7}) {
            expect_step(store, run, s);
        }
        store.keep_decoded(true);
        expect_step(store, run, 6);
        store.keep_decoded(false);
        expect_step(store, run, 8);  // on from what the keeping read left
        store.keep_decoded(true);
        expect_step(store, run, 7);  // the dropped chain decoded again
        store.release_decoded();
        expect_step(store, run, 9);
    }
}

TEST(ChunkBuilder, APositionPrecisionKeepsEveryPositionWithinItAndEverythingElseExact) {
    const auto dir = granary::testing::scratch_path("predicted-precision");
    const auto run = run_with_newcomers(12);
    const double precision = 1e-5;
    const auto path = write_store(dir, run, Codec::predicted_pack, precision);
    const auto store = Store::open(path);
    EXPECT_EQ(store.manifest().attributes[0].precision, precision);
    double worst = 0.0;
    for (std::size_t s = 0; s < run.size(); ++s) {
        const auto p = store.read_step(s);
        const auto& want = run[s].particles;
        std::map<std::uint64_t, std::size_t> at;
        for (std::size_t i = 0; i < want.count(); ++i) {
            at[want.ids[i]] = i;
        }
        ASSERT_EQ(p.count(), want.count());
        for (std::size_t i = 0; i < p.count(); ++i) {
            const auto j = at.at(p.ids[i]);
            for (int k = 0; k < 3; ++k) {
                worst = std::max(worst, std::abs(double{p.position[3 * i + k]} -
                                                 double{want.position[3 * j + k]}));
            }
            ASSERT_TRUE(same_bits(std::span(p.attributes[0]).subspan(3 * i, 3),
                                  std::span(want.attributes[0]).subspan(3 * j, 3)));
        }
    }
    EXPECT_LE(worst, precision);
    EXPECT_GT(worst, precision / 10);  // rounded, not kept exactly
    EXPECT_TRUE(verify_store(store).intact());
    // Bounds and ranges are of the rounded positions a reader gets.
    const auto p = store.read_step(11);
    const auto& b = *store.manifest().steps[11].bounds;
    for (std::size_t i = 0; i < p.count(); ++i) {
        EXPECT_GE(p.position[3 * i], b[0]);
        EXPECT_LE(p.position[3 * i], b[3]);
    }
    // Tracks hold the same rounded positions as the columns.
    const auto tracked =
        Store::open(write_store(dir / "tracked", run, Codec::predicted_pack, precision, true));
    const auto ids = tracked.particle_ids(0, 11);
    const auto t = tracked.read_trajectories(ids, 0, 11, {});
    for (std::size_t s = 0; s < run.size(); ++s) {
        const auto step = tracked.read_step(s);
        for (std::size_t i = 0; i < step.count(); ++i) {
            const auto k = static_cast<std::size_t>(
                std::lower_bound(t.ids.begin(), t.ids.end(), step.ids[i]) - t.ids.begin());
            ASSERT_TRUE(same_bits(std::span(t.position).subspan(3 * t.at(k, s), 3),
                                  std::span(step.position).subspan(3 * i, 3)))
                << "step " << s << " ID " << step.ids[i] << " " << t.position[3 * t.at(k, s)]
                << " vs " << step.position[3 * i];
        }
    }
    const auto quanta = dir / "fine";
    EXPECT_THAT([&] { (void)write_store(quanta, run, Codec::predicted_pack, 1e-12); },
                ::testing::ThrowsMessage<ValueError>(HasSubstr("finer than float32 holds")));
}

TEST(ChunkBuilder, AStepListingAnIdTwiceIsRefusedNamingIt) {
    const auto dir = granary::testing::scratch_path("predicted-twice");
    auto run = run_with_newcomers(3);
    run[2].particles.ids[5] = run[2].particles.ids[9];
    EXPECT_THAT([&] { (void)write_store(dir, run, Codec::predicted_pack); },
                ::testing::ThrowsMessage<ValueError>(HasSubstr(
                    fmt::format("step 2 of the chunk (t = 0.02) lists particle ID {} twice",
                                run[2].particles.ids[9]))));
}

TEST(ChunkBuilder, DamageSpoilsOnlyTheLaterStepsOfItsChunkAndBrick) {
    const auto dir = granary::testing::scratch_path("predicted-damage");
    const auto run = run_with_newcomers(10);
    const auto path = write_store(dir, run, Codec::predicted_pack);
    const auto manifest = read_manifest(path);
    const auto& chunk = manifest.chunks[0];
    {
        const ChunkReader r(path / chunk.file, chunk.seal);
        const auto* e = r.find({BlockKind::column, 1, 0, "velocity"});
        ASSERT_NE(e, nullptr);
        ASSERT_TRUE(is_predicted(e->codec));
        std::fstream f(path / chunk.file, std::ios::in | std::ios::out | std::ios::binary);
        f.seekp(static_cast<std::streamoff>(e->offset + e->stored_size / 2));
        char c = 0;
        f.read(&c, 1);
        f.seekp(static_cast<std::streamoff>(e->offset + e->stored_size / 2));
        c = static_cast<char>(c ^ 0x5a);
        f.write(&c, 1);
    }
    const auto store = Store::open(path);
    expect_step(store, run, 0);  // before the damaged block
    for (std::size_t s = 1; s < 5; ++s) {
        EXPECT_THAT([&] { (void)store.read_step(s); },
                    ::testing::ThrowsMessage<FormatError>(HasSubstr("column block 'velocity'")))
            << "step " << s;
    }
    for (std::size_t s = 5; s < run.size(); ++s) {
        expect_step(store, run, s);  // another chunk
    }
    const auto report = verify_store(store);
    EXPECT_EQ(report.steps_intact, run.size() - 4);
    std::size_t undecodable = 0;
    for (const auto& p : report.problems) {
        undecodable += p.reason.find("cannot be decoded") != std::string::npos ? 1 : 0;
    }
    // Velocity and position of brick 0 at steps 2, 3 and 4 (positions are predicted with the
    // velocity, so step 1's fail with it).
    EXPECT_EQ(undecodable, 6u);
}

}  // namespace
}  // namespace granary::store
