#include "converters/tracking/particle_tracker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "converters/tracking/link_recovery.h"
#include "core/error.h"
#include "core/log.h"
#include "formats/ensight/ensight_run.h"
#include "tests/support/scratch.h"
#include "tests/support/skip_policy.h"
#include "tools/generate/dem_case.h"
#include "tools/generate/run_writer.h"

namespace fs = std::filesystem;

namespace granary::tracking {
namespace {

using Ids = std::vector<std::uint64_t>;

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define GRANARY_TEST_SANITIZED 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(GRANARY_TEST_SANITIZED) || !defined(NDEBUG)
constexpr bool kFullSpeedBuild = false;
#else
constexpr bool kFullSpeedBuild = true;
#endif

// ---- Small analytic cases -------------------------------------------------------------------

/// A step built by hand: positions and velocities along x only, every radius `r`.
struct HandStep {
    std::vector<float> xyz, velocity, radius;

    HandStep(std::initializer_list<float> x, std::initializer_list<float> vx, float r) {
        for (const float v : x) {
            xyz.insert(xyz.end(), {v, 0.0F, 0.0F});
            radius.push_back(r);
        }
        for (const float v : vx) {
            velocity.insert(velocity.end(), {v, 0.0F, 0.0F});
        }
    }
    [[nodiscard]] StepParticles view() const { return {xyz, velocity, radius, {}, {}}; }
};

TEST(ParticleTracker, FirstStepIsNumberedOneToN) {
    ParticleTracker tracker;
    const HandStep s({0.0F, 1.0F, 2.0F}, {}, 0.1F);
    EXPECT_EQ(tracker.next(s.view(), 0.0), (Ids{1, 2, 3}));
    EXPECT_EQ(tracker.last_stats().born, 3u);
    EXPECT_EQ(tracker.last_stats().linked, 0u);
}

TEST(ParticleTracker, CrossingParticlesFollowTheirVelocities) {
    // A moves right and B left; after 0.75 s each is nearer the other's old place than its own.
    ParticleTracker tracker;
    tracker.next(HandStep({0.0F, 1.0F}, {1.0F, -1.0F}, 0.1F).view(), 0.0);
    // The next step lists B first.
    const auto ids = tracker.next(HandStep({0.25F, 0.75F}, {-1.0F, 1.0F}, 0.1F).view(), 0.75);
    EXPECT_EQ(ids, (Ids{2, 1}));
    EXPECT_EQ(tracker.last_stats().linked, 2u);
    EXPECT_EQ(tracker.last_stats().ambiguous, 0u);
}

TEST(ParticleTracker, ADisappearingParticleEndsAndTheOthersKeepTheirIds) {
    ParticleTracker tracker;
    tracker.next(HandStep({0.0F, 1.0F, 2.0F}, {}, 0.1F).view(), 0.0);
    const auto ids = tracker.next(HandStep({2.0F, 0.0F}, {}, 0.1F).view(), 0.1);
    EXPECT_EQ(ids, (Ids{3, 1}));
    EXPECT_EQ(tracker.last_stats().ended, 1u);
    EXPECT_EQ(tracker.last_stats().born, 0u);
}

TEST(ParticleTracker, AnAppearingParticleGetsTheNextNewIdAndIdsAreNeverReused) {
    ParticleTracker tracker;
    tracker.next(HandStep({0.0F, 1.0F}, {}, 0.1F).view(), 0.0);
    EXPECT_EQ(tracker.next(HandStep({5.0F, 1.0F, 0.0F}, {}, 0.1F).view(), 0.1), (Ids{3, 2, 1}));
    EXPECT_EQ(tracker.last_stats().born, 1u);
    // Particle 1 is gone for one step; where it was, a newcomer is a new particle.
    EXPECT_EQ(tracker.next(HandStep({5.0F, 1.0F}, {}, 0.1F).view(), 0.1), (Ids{3, 2}));
    EXPECT_EQ(tracker.next(HandStep({0.0F, 1.0F}, {}, 0.1F).view(), 0.1), (Ids{4, 2}));
    EXPECT_EQ(tracker.stats().born, 4u);
    EXPECT_EQ(tracker.stats().ended, 2u);
}

TEST(ParticleTracker, MatchingIsOneToOneWhenCandidatesCompete) {
    // Two previous particles reach one next particle; the nearer wins, and the link is
    // ambiguous: the other lies only 0.02 farther (a fifth of a radius).
    ParticleTracker tracker;
    tracker.next(HandStep({0.0F, 0.04F}, {}, 0.1F).view(), 0.0);
    EXPECT_EQ(tracker.next(HandStep({0.03F}, {}, 0.1F).view(), 0.1), (Ids{2}));
    EXPECT_EQ(tracker.last_stats().linked, 1u);
    EXPECT_EQ(tracker.last_stats().ambiguous, 1u);
    EXPECT_EQ(tracker.last_stats().ended, 1u);
    // One previous particle reaches two next ones: the nearer keeps its ID, the other is new.
    EXPECT_EQ(tracker.next(HandStep({0.06F, 0.035F}, {}, 0.1F).view(), 0.1), (Ids{3, 2}));
    EXPECT_EQ(tracker.last_stats().ambiguous, 1u);
    EXPECT_EQ(tracker.last_stats().born, 1u);
}

TEST(ParticleTracker, ZeroVelocityAndNoVelocityMatchByPositionAlone) {
    ParticleTracker with_zero;
    with_zero.next(HandStep({0.0F, 1.0F}, {0.0F, 0.0F}, 0.1F).view(), 0.0);
    EXPECT_EQ(with_zero.next(HandStep({1.02F, 0.01F}, {0.0F, 0.0F}, 0.1F).view(), 0.1),
              (Ids{2, 1}));
    EXPECT_EQ(with_zero.last_stats().linked, 2u);

    // Without radii the absolute search radius applies.
    ParticleTracker absolute({.search_fraction = 0.5, .search_radius = 0.015});
    const std::vector<float> a{0.0F, 0.0F, 0.0F, 1.0F, 0.0F, 0.0F};
    const std::vector<float> b{1.01F, 0.0F, 0.0F, 0.0F, 0.02F, 0.0F};
    absolute.next({a, {}, {}, {}, {}}, 0.0);
    EXPECT_EQ(absolute.next({b, {}, {}, {}, {}}, 0.1), (Ids{2, 3}));
    EXPECT_EQ(absolute.last_stats().ended, 1u);
}

TEST(ParticleTracker, AVelocityJumpWithinTheStepIsStillLinked) {
    // Falling at 2 m/s, the sphere lands 2 ms into a 10 ms step and stops: the trapezoid
    // prediction is 6 mm off (the gate here one radius, 5 mm), but the displacement lies
    // between v0·dt and v1·dt.
    ParticleTracker tracker({.search_fraction = 1.0});
    const std::vector<float> x0{0.0F, 0.0F, 0.004F, 0.1F, 0.0F, 0.0F};
    const std::vector<float> v0{0.0F, 0.0F, -2.0F, 0.0F, 0.0F, 0.0F};
    const std::vector<float> x1{0.1F, 0.0F, 0.0F, 0.0F, 0.0F, 0.0F};
    const std::vector<float> v1(6, 0.0F);
    const std::vector<float> r(2, 0.005F);
    tracker.next({x0, v0, r, {}, {}}, 0.0);
    EXPECT_EQ(tracker.next({x1, v1, r, {}, {}}, 0.01), (Ids{2, 1}));
    EXPECT_EQ(tracker.last_stats().linked, 2u);
    EXPECT_EQ(tracker.last_stats().velocity_jumps, 1u);
}

TEST(ParticleTracker, RejectsInconsistentInputAndStaysAsItWas) {
    EXPECT_THROW(ParticleTracker({.search_fraction = 0.0}), ValueError);
    EXPECT_THROW(ParticleTracker({.search_fraction = 0.5, .search_radius = -1.0}), ValueError);

    ParticleTracker tracker;
    const HandStep good({0.0F, 1.0F}, {0.0F, 0.0F}, 0.1F);
    tracker.next(good.view(), 0.0);
    const std::vector<float> four(4, 0.0F);
    const std::vector<float> six(6, 0.0F);
    const std::vector<float> one(1, 0.1F);
    const std::vector<float> two(2, 0.1F);
    EXPECT_THROW(tracker.next({four, {}, {}, {}, {}}, 0.1), ValueError);
    EXPECT_THROW(tracker.next({six, four, two, {}, {}}, 0.1), ValueError);
    EXPECT_THROW(tracker.next({six, six, one, {}, {}}, 0.1), ValueError);
    // No radii and no absolute search radius.
    EXPECT_THROW(tracker.next({six, six, {}, {}, {}}, 0.1), ValueError);
    EXPECT_THROW(tracker.next(good.view(), std::nan("")), ValueError);
    std::vector<float> bad = good.xyz;
    bad[4] = std::nanf("");
    EXPECT_THROW(tracker.next({bad, good.velocity, good.radius, {}, {}}, 0.1), ValueError);
    const std::vector<float> negative{0.1F, -0.1F};
    EXPECT_THROW(tracker.next({good.xyz, good.velocity, negative, {}, {}}, 0.1), ValueError);
    try {
        tracker.next({four, {}, {}, {}, {}}, 0.1);
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("xyz holds 4 values"), std::string::npos) << e.what();
    }
    // The failed calls changed nothing.
    EXPECT_EQ(tracker.next(good.view(), 0.1), (Ids{1, 2}));
    EXPECT_EQ(tracker.stats().born, 2u);
}

// ---- Many particles, every one moving ---------------------------------------------------------

TEST(ParticleTracker, LinksEveryParticleOfALargeAcceleratingCloud) {
    // A jittered lattice of spheres, each with its own velocity and constant acceleration, moving
    // up to two lattice spacings a step: position alone could not match them, the trapezoid
    // prediction is exact. Sanitizer and debug builds, many times slower, use fewer particles.
    constexpr std::size_t kSide = kFullSpeedBuild ? 100 : 40;
    constexpr std::size_t n = kSide * kSide * kSide;
    constexpr float spacing = 0.01F;
    constexpr float r = 0.003F;
    constexpr double dt = 0.01;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<float> jitter(-0.001F, 0.001F);
    std::uniform_real_distribution<float> speed(-2.0F * spacing / static_cast<float>(dt),
                                                2.0F * spacing / static_cast<float>(dt));
    std::uniform_real_distribution<float> accel(-50.0F, 50.0F);
    std::vector<float> x0(3 * n), v0(3 * n), x1(3 * n), v1(3 * n);
    const std::vector<float> radius(n, r);
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t lattice[3] = {i % kSide, (i / kSide) % kSide, i / (kSide * kSide)};
        const std::size_t k = order[i];  // where particle i lies in the next step
        for (std::size_t a = 0; a < 3; ++a) {
            const float x = static_cast<float>(lattice[a]) * spacing + jitter(rng);
            const float v = speed(rng);
            const float acc = accel(rng);
            x0[3 * i + a] = x;
            v0[3 * i + a] = v;
            x1[3 * k + a] =
                x + v * static_cast<float>(dt) + 0.5F * acc * static_cast<float>(dt * dt);
            v1[3 * k + a] = v + acc * static_cast<float>(dt);
        }
    }
    ParticleTracker tracker;
    tracker.next({x0, v0, radius, {}, {}}, 0.0);
    const auto start = std::chrono::steady_clock::now();
    const auto ids = tracker.next({x1, v1, radius, {}, {}}, dt);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::size_t recovered = 0;
    for (std::size_t i = 0; i < n; ++i) {
        recovered += ids[order[i]] == i + 1 ? 1 : 0;
    }
    EXPECT_EQ(recovered, n);
    RecordProperty("cloud_particles", std::to_string(n));
    RecordProperty("cloud_seconds_per_step", std::to_string(seconds));
}

TEST(ParticleTracker, AWrongTimeStepEndsEveryMovingParticleQuickly) {
    // dt a thousand times too large sends every prediction far off: nothing links, and the
    // velocity-jump search, which would then compare every pair, gives up.
    constexpr std::size_t kSide = 20;
    constexpr std::size_t n = kSide * kSide * kSide;
    std::vector<float> xyz(3 * n), velocity(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t lattice[3] = {i % kSide, (i / kSide) % kSide, i / (kSide * kSide)};
        for (std::size_t a = 0; a < 3; ++a) {
            xyz[3 * i + a] = static_cast<float>(lattice[a]) * 0.01F;
        }
        velocity[3 * i] = 1.0F;
    }
    const std::vector<float> radius(n, 0.003F);
    ParticleTracker tracker;
    tracker.next({xyz, velocity, radius, {}, {}}, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
        xyz[3 * i] += 0.01F;  // moved 10 ms at 1 m/s
    }
    log::set_level(log::Level::error);  // the warning is expected
    tracker.next({xyz, velocity, radius, {}, {}}, 10.0);
    log::set_level(log::Level::info);
    EXPECT_EQ(tracker.last_stats().linked, 0u);
    EXPECT_EQ(tracker.last_stats().velocity_jumps, 0u);
    EXPECT_EQ(tracker.last_stats().born, n);
}

// ---- Generated runs with their true IDs hidden ----------------------------------------------

/// How well the tracker recovered a run's true identities.
struct Recovery : LinkRecovery {
    std::size_t particles = 0;  ///< in the first step
    double track_seconds = 0.0;
    TrackingStats stats;  ///< the tracker's, without the first step
};

const std::vector<float>& variable(const ensight::StepData& data, const std::string& name) {
    if (const auto* v = data.find_variable(name)) {
        return v->particle_values;
    }
    ADD_FAILURE() << "no variable " << name;
    static const std::vector<float> none;
    return none;
}

/// Checks the tracker's promises on one step's IDs: none given twice, none reused after it
/// ended, new ones above every ID given before.
class IdPromises {
  public:
    void check(const std::vector<std::uint64_t>& ids) {
        std::set<std::uint64_t> used;
        for (const auto id : ids) {
            EXPECT_TRUE(used.insert(id).second) << "ID " << id << " given twice";
            EXPECT_FALSE(retired_.contains(id)) << "ID " << id << " reused";
            highest_ = std::max(highest_, id);
        }
        for (const auto id : before_) {
            if (!used.contains(id)) {
                retired_.insert(id);
            }
        }
        before_ = std::move(used);
    }
    [[nodiscard]] std::uint64_t highest() const { return highest_; }

  private:
    std::set<std::uint64_t> before_;
    std::set<std::uint64_t> retired_;
    std::uint64_t highest_ = 0;
};

/// Tracks `steps(step) → (StepParticles, true IDs)` over `count` steps `times` apart and scores
/// the tracker against the true IDs it was not shown.
template <typename StepAt>
Recovery track_and_score(std::size_t count, const std::vector<double>& times, StepAt&& step_at) {
    Recovery result;
    ParticleTracker tracker;
    LinkScorer scorer;
    IdPromises promises;
    for (std::size_t step = 0; step < count; ++step) {
        std::vector<std::int64_t> truth;
        const auto particles = step_at(step, truth);
        const double dt = step == 0 ? 0.0 : times[step] - times[step - 1];
        const auto t0 = std::chrono::steady_clock::now();
        const auto ids = tracker.next(particles, dt);
        result.track_seconds +=
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        EXPECT_EQ(ids.size(), truth.size());
        promises.check(ids);
        scorer.add_step(truth, ids);
        if (step == 0) {
            result.particles = ids.size();
        } else {
            result.stats += tracker.last_stats();
        }
    }
    EXPECT_EQ(promises.highest(), tracker.stats().born);
    static_cast<LinkRecovery&>(result) = scorer.result();
    return result;
}

/// Writes `name` with shuffled file order and true IDs, then tracks it from xyz, velocity and
/// radius (and angular velocity and material where `everything`) and scores the tracker
/// against the IDs it was not shown.
Recovery track_generated(const std::string& name, std::int64_t particles, int steps,
                         double dt = 0.0, bool everything = false) {
    const fs::path dir = granary::testing::scratch_path(name);
    fs::create_directories(dir);
    const auto dem = generate::make_case(name, {particles, 3});
    generate::RunOptions options;
    options.steps = steps;
    options.shuffle = true;
    options.particle_ids = true;
    options.progress = false;
    if (dt > 0.0) {
        options.dt = dt;
    }
    const auto summary = generate::write_run(*dem, dir, options);
    const auto run = ensight::EnsightRun::open(dir / summary.case_file);

    ensight::StepSelection selection;
    selection.geometry = false;
    selection.variables = {"radius", "velocity", "angular_velocity", "material"};
    selection.all_variables = false;
    ensight::StepData data;
    const auto result =
        track_and_score(run.step_count(), run.times(), [&](std::size_t step, auto& truth) {
            data = run.load(step, selection);
            const auto& p = *data.particles;
            truth.assign(p.ids.begin(), p.ids.end());
            return StepParticles{
                p.xyz, variable(data, "velocity"), variable(data, "radius"),
                everything ? variable(data, "angular_velocity") : std::span<const float>{},
                everything ? variable(data, "material") : std::span<const float>{}};
        });
    fs::remove_all(dir);
    return result;
}

void record(const std::string& name, const Recovery& r, int steps) {
    ::testing::Test::RecordProperty(name + "_particles", std::to_string(r.particles));
    ::testing::Test::RecordProperty(name + "_steps", std::to_string(steps));
    ::testing::Test::RecordProperty(name + "_true_links", std::to_string(r.true_links));
    ::testing::Test::RecordProperty(name + "_recovery_percent", std::to_string(100.0 * r.rate()));
    ::testing::Test::RecordProperty(name + "_false_links", std::to_string(r.false_links));
    ::testing::Test::RecordProperty(name + "_ambiguous", std::to_string(r.stats.ambiguous));
    ::testing::Test::RecordProperty(name + "_velocity_jumps",
                                    std::to_string(r.stats.velocity_jumps));
    ::testing::Test::RecordProperty(name + "_track_seconds", std::to_string(r.track_seconds));
}

TEST(ParticleTrackerOnGeneratedRuns, RibbonBlender) {
    constexpr int steps = 10;
    const auto r = track_generated("ribbon-blender", 4000, steps);
    record("ribbon_blender", r, steps);
    EXPECT_EQ(r.true_links, 4000u * (steps - 1));
    EXPECT_GE(r.rate(), 0.999);
    EXPECT_LE(r.false_links, 2u) << "measured: 0 of 36000 links";
}

TEST(ParticleTrackerOnGeneratedRuns, ConveyorWithBirthsAndDeaths) {
    constexpr int steps = 20;
    const auto r = track_generated("conveyor", 0, steps);
    record("conveyor", r, steps);
    EXPECT_GE(r.rate(), 0.999);
    ::testing::Test::RecordProperty("conveyor_true_born", std::to_string(r.true_born));
    ::testing::Test::RecordProperty("conveyor_born", std::to_string(r.stats.born));
    ::testing::Test::RecordProperty("conveyor_true_ended", std::to_string(r.true_ended));
    ::testing::Test::RecordProperty("conveyor_ended", std::to_string(r.stats.ended));
    // The run has births and deaths. A newcomer given a leaver's ID is a false link (and hides
    // one birth and one death); counted directly against the true IDs, not through the counts.
    EXPECT_GT(r.true_born, 100u);
    EXPECT_GT(r.true_ended, 100u);
    EXPECT_LE(r.false_links, 2u) << "measured: 0 of 474736 links";
    // Each missed or false link moves both counts by one: measured, born = 579 and ended = 608
    // exactly as in the truth.
    const double slack = 2.0;
    EXPECT_NEAR(static_cast<double>(r.stats.born), static_cast<double>(r.true_born), slack);
    EXPECT_NEAR(static_cast<double>(r.stats.ended), static_cast<double>(r.true_ended), slack);
}

TEST(ParticleTrackerOnGeneratedRuns, SpoutedBed) {
    constexpr int steps = 40;
    const auto r = track_generated("spouted-bed", 0, steps);
    record("spouted_bed", r, steps);
    EXPECT_GE(r.rate(), 0.999);
    // The jet packs particles densely: measured, 4 of 195000 links swap two particles' IDs.
    EXPECT_LE(r.false_links, 8u);
}

}  // namespace
}  // namespace granary::tracking

namespace granary::tracking {
namespace {

// ---- Collisional flow -------------------------------------------------------------------------

TEST(ParticleTrackerOnCollisionalFlow, RotatingDrumAtAFrameIntervalOfSeveralRadii) {
    // A soft-sphere DEM drum (tools/generate/rotating_drum.h): polydisperse, avalanching, speeds
    // changing by their own size within a frame. At 0.02 s the fastest move ~6–9 radii a frame.
    constexpr int steps = 12;
    const auto r =
        track_generated("rotating-drum", kFullSpeedBuild ? 2000 : 600, steps, 0.02, true);
    record("rotating_drum", r, steps);
    EXPECT_EQ(r.true_born, 0u);
    EXPECT_GE(r.rate(), 0.999);
    EXPECT_LE(r.false_links, r.true_links / 1000);
    // The tracker's own estimate of its accuracy is in the right range.
    ::testing::Test::RecordProperty("rotating_drum_expected_wrong",
                                    std::to_string(r.stats.expected_wrong));
    EXPECT_LE(r.stats.expected_wrong, 0.01 * static_cast<double>(r.true_links));
}

/// Interleaves a part's node coordinates.
std::vector<float> interleaved(const ensight::Part& part) {
    std::vector<float> xyz(3 * part.node_count());
    for (std::size_t n = 0; n < part.node_count(); ++n) {
        xyz[3 * n] = part.x[n];
        xyz[3 * n + 1] = part.y[n];
        xyz[3 * n + 2] = part.z[n];
    }
    return xyz;
}

const std::vector<float>& part_variable(const ensight::StepData& data, const std::string& name) {
    if (const auto* v = data.find_variable(name)) {
        return v->part_values.at(0);
    }
    ADD_FAILURE() << "no variable " << name;
    static const std::vector<float> none;
    return none;
}

TEST(ParticleTrackerOnCollisionalFlow, RealChuteRunOfLiggghtsExportedByVtk) {
    // ../shared/real-runs/README.md: 6,000 polydisperse spheres avalanching down an incline, 71
    // frames 0.01 s apart, the fastest moving ~12 radii a frame, the order reshuffled every
    // frame. The tracker sees positions, velocities, radii, types and angular velocities; the
    // true IDs (id_n) are hidden from it.
    const fs::path case_file = fs::path(GRANARY_REAL_RUNS_DIR) / "chute/chute.0.case";
    if (!fs::exists(case_file)) {
        GRANARY_SKIP_UNLESS_REQUIRED("the real run " + case_file.string() + " is absent");
    }
    const auto run = ensight::EnsightRun::open(case_file);
    ensight::StepData data;
    std::vector<float> xyz;
    const auto r =
        track_and_score(run.step_count(), run.times(), [&](std::size_t step, auto& truth) {
            data = run.load(step);
            xyz = interleaved(data.geometry->parts.at(0));
            const auto& id = part_variable(data, "id_n");
            truth.assign(id.begin(), id.end());
            return StepParticles{
                xyz, part_variable(data, "velocity_n"), part_variable(data, "radius_n"),
                part_variable(data, "angular_velocity_n"), part_variable(data, "type_n")};
        });
    record("chute", r, static_cast<int>(run.step_count()));
    ::testing::Test::RecordProperty("chute_expected_wrong", std::to_string(r.stats.expected_wrong));
    EXPECT_EQ(r.true_links, 6000u * 70u);
    EXPECT_GE(r.rate(), 0.999);
    EXPECT_LE(r.false_links, r.true_links / 1000);
}

}  // namespace
}  // namespace granary::tracking
