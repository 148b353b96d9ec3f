// Crash safety of `granary convert`, run as a user runs it and killed with SIGKILL at random
// moments spread over its real duration: a new store is either absent (at most a hidden staging
// folder is left) or whole; an appended store keeps every step it lists intact, holds between
// the old and the new step count, and a second --append completes it to exactly what a fresh
// conversion holds.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/error.h"
#include "formats/store/store_reader.h"
#include "formats/store/store_verify.h"
#include "tests/support/child_process.h"
#include "tests/support/scratch.h"

namespace granary::store {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr int kTrials = 20;
constexpr int kSteps = 24;
constexpr int kFirstSteps = 10;  // the steps of the store that --append extends

struct Ended {
    bool killed = false;  ///< the SIGKILL ended it (false: it had exited already)
    int exit_code = -1;
    double seconds = 0.0;
};

// Runs the granary binary with `args`, stdout and stderr to `log`; with `kill_after`, sends
// SIGKILL after that long (to the child alone, by its pid).
Ended run_granary(const std::vector<std::string>& args, const fs::path& log,
                  std::optional<std::chrono::microseconds> kill_after = std::nullopt) {
    const auto start = Clock::now();
    const pid_t pid = testing::spawn_logged(GRANARY_CLI, args, log);
    if (pid < 0) {
        return {};
    }
    if (kill_after) {
        std::this_thread::sleep_for(*kill_after);
        ::kill(pid, SIGKILL);  // a child that has exited is a zombie until waited: pid still ours
    }
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    Ended e;
    e.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    e.killed = WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
    e.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return e;
}

std::string text_of(const fs::path& file) {
    std::ifstream in(file);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

// A step as bit patterns, particles in ascending ID order: equal means bit-exact equal.
struct Canonical {
    std::vector<std::uint64_t> ids;
    std::vector<std::uint32_t> bits;  ///< per particle: position, then every attribute

    friend bool operator==(const Canonical&, const Canonical&) = default;
};

Canonical canonical(const ParticleStep& p) {
    const std::size_t n = p.count();
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return p.ids[a] < p.ids[b]; });
    std::vector<std::size_t> components = {3};
    std::size_t width = 3;
    for (const auto& a : p.attributes) {
        components.push_back(n == 0 ? 0 : a.size() / n);
        width += components.back();
    }
    Canonical c;
    c.ids.reserve(n);
    c.bits.resize(n * width);
    auto* out = c.bits.data();
    for (const auto i : order) {
        c.ids.push_back(p.ids[i]);
        std::memcpy(out, p.position.data() + 3 * i, 12);
        out += 3;
        for (std::size_t a = 0; a < p.attributes.size(); ++a) {
            const auto nc = components[a + 1];
            std::memcpy(out, p.attributes[a].data() + nc * i, nc * 4);
            out += nc;
        }
    }
    return c;
}

bool same_parts(const std::vector<PartStep>& a, const std::vector<PartStep>& b) {
    auto same_floats = [](const std::vector<float>& x, const std::vector<float>& y) {
        return x.size() == y.size() &&
               std::equal(x.begin(), x.end(), y.begin(), [](float u, float v) {
                   return std::bit_cast<std::uint32_t>(u) == std::bit_cast<std::uint32_t>(v);
               });
    };
    if (a.size() != b.size()) {
        return false;
    }
    for (std::size_t k = 0; k < a.size(); ++k) {
        if (a[k].number != b[k].number || a[k].name != b[k].name ||
            !same_floats(a[k].xyz, b[k].xyz) || a[k].elements != b[k].elements ||
            a[k].values.size() != b[k].values.size()) {
            return false;
        }
        for (std::size_t v = 0; v < a[k].values.size(); ++v) {
            if (!same_floats(a[k].values[v], b[k].values[v])) {
                return false;
            }
        }
    }
    return true;
}

// What a fresh, uninterrupted conversion holds: the truth every other store is held to.
struct Reference {
    Manifest manifest;
    std::vector<Canonical> steps;
    std::vector<std::vector<PartStep>> parts;
};

Reference read_reference(const fs::path& path) {
    const auto s = Store::open(path);
    Reference r;
    r.manifest = s.manifest();
    for (std::size_t i = 0; i < s.step_count(); ++i) {
        r.steps.push_back(canonical(s.read_step(i)));
        r.parts.push_back(s.read_parts(i));
    }
    return r;
}

// Every step `store` lists reads back bit-exact as the reference's step of the same number.
void expect_steps_match(const Store& store, const Reference& ref, const std::string& label) {
    ASSERT_LE(store.step_count(), ref.steps.size()) << label;
    for (std::size_t i = 0; i < store.step_count(); ++i) {
        EXPECT_EQ(store.manifest().steps[i].time, ref.manifest.steps[i].time) << label;
        EXPECT_TRUE(canonical(store.read_step(i)) == ref.steps[i])
            << label << ": step " << i << " differs from a fresh conversion";
        EXPECT_TRUE(same_parts(store.read_parts(i), ref.parts[i]))
            << label << ": the parts of step " << i << " differ from a fresh conversion";
    }
}

void expect_intact(const Store& store, const std::string& label) {
    const auto report = verify_store(store);
    EXPECT_TRUE(report.intact()) << label << ": " << report.problems_found << " problems";
    for (const auto& p : report.problems) {
        ADD_FAILURE() << label << ": " << describe(p);
    }
    EXPECT_EQ(report.steps_intact, store.step_count()) << label;
}

// Files in `chunks/` that the manifest does not list.
std::vector<std::string> unlisted_chunk_files(const fs::path& store, const Manifest& m) {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(store / "chunks")) {
        const auto name = "chunks/" + e.path().filename().string();
        if (std::none_of(m.chunks.begin(), m.chunks.end(),
                         [&](const ChunkInfo& c) { return c.file == name; })) {
            out.push_back(name);
        }
    }
    return out;
}

// A run written by `granary generate`.
fs::path generate(const std::string& case_name, int particles) {
    const auto dir = testing::scratch_path("run");
    fs::remove_all(dir);
    const auto ended =
        run_granary({"generate", case_name, dir.string(), "--particles", std::to_string(particles),
                     "--steps", std::to_string(kSteps), "--quiet"},
                    testing::scratch_path("generate.log"));
    EXPECT_EQ(ended.exit_code, 0) << text_of(testing::scratch_path("generate.log"));
    return dir / (case_name + ".case");
}

std::vector<std::string> convert_args(const fs::path& case_file, const fs::path& store,
                                      bool append) {
    std::vector<std::string> a = {
        "convert", case_file.string(), store.string(), "--steps-per-chunk", "2", "--quiet"};
    if (append) {
        a.emplace_back("--append");
    }
    return a;
}

// The same case file listing only its first `steps` time values (its files are the same).
fs::path first_steps_case(const fs::path& case_file, int steps) {
    std::istringstream in(text_of(case_file));
    std::ostringstream out;
    std::string line;
    bool in_times = false;
    int times_kept = 0;
    while (std::getline(in, line)) {
        if (line.rfind("number of steps:", 0) == 0) {
            out << "number of steps: " << steps << "\n";
            continue;
        }
        if (line.rfind("time values:", 0) == 0) {
            in_times = true;
            out << "time values:\n";
            std::istringstream values(line.substr(12));
            std::string v;
            while (values >> v && times_kept < steps) {
                out << v << "\n";
                ++times_kept;
            }
            continue;
        }
        if (in_times) {
            std::istringstream values(line);
            std::string v;
            bool number = false;
            while (values >> v) {
                number = true;
                if (times_kept < steps) {
                    out << v << "\n";
                    ++times_kept;
                }
            }
            if (number || line.empty()) {
                continue;
            }
            in_times = false;
        }
        out << line << "\n";
    }
    EXPECT_EQ(times_kept, steps) << "the case file's time values were not found";
    auto path = case_file.parent_path() / ("first-" + case_file.filename().string());
    std::ofstream(path) << out.str();
    return path;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

std::vector<std::string> directory_names(const fs::path& dir) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) {
        names.push_back(e.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
}

void fresh_conversion_trials(const std::string& case_name, int particles, std::uint32_t seed) {
    const auto case_file = generate(case_name, particles);
    ASSERT_TRUE(fs::exists(case_file));
    const auto reference_path = testing::scratch_path("reference.granary");
    const auto reference = run_granary(convert_args(case_file, reference_path, false),
                                       testing::scratch_path("reference.log"));
    ASSERT_EQ(reference.exit_code, 0) << text_of(testing::scratch_path("reference.log"));
    // How long a conversion takes: the median of three, as the machine's load varies.
    std::vector<double> durations = {reference.seconds};
    for (int k = 0; k < 2; ++k) {
        const auto path = testing::scratch_path("timing.granary");
        durations.push_back(
            run_granary(convert_args(case_file, path, false), testing::scratch_path("timing.log"))
                .seconds);
        fs::remove_all(path);
    }
    const auto seconds = median(durations);
    const auto ref = read_reference(reference_path);
    ASSERT_EQ(ref.steps.size(), static_cast<std::size_t>(kSteps));
    {
        const auto s = Store::open(reference_path);
        expect_intact(s, "the reference");
    }

    // Kills spread over the whole run and a little past it, so that some land in the last
    // moments (the manifest, the rename) and some miss.
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> when(0.0, 1.1 * seconds);
    int absent = 0;
    int complete = 0;
    int kill_missed = 0;
    for (int t = 0; t < kTrials; ++t) {
        const auto dir = testing::scratch_path("trial-" + std::to_string(t));
        fs::create_directories(dir);
        const auto out = dir / "out.granary";
        const auto delay = std::chrono::microseconds(static_cast<long>(1e6 * when(rng)));
        const auto ended =
            run_granary(convert_args(case_file, out, false), dir / "convert.log", delay);
        const auto label =
            "trial " + std::to_string(t) + " (kill after " + std::to_string(delay.count()) + " us)";
        if (!ended.killed) {
            ++kill_missed;
            EXPECT_EQ(ended.exit_code, 0) << label << ": " << text_of(dir / "convert.log");
        }
        const auto check = run_granary({"verify", out.string()}, dir / "verify.log");
        if (!fs::exists(out)) {
            ++absent;
            EXPECT_TRUE(ended.killed) << label << ": an uninterrupted conversion left no store";
            EXPECT_THROW((void)Store::open(out), IoError) << label;
            // Only the staging folder may be left, hidden, and never under the store's name.
            for (const auto& name : directory_names(dir)) {
                EXPECT_TRUE(name == "convert.log" || name == "verify.log" ||
                            name.rfind(".out.granary.partial-", 0) == 0)
                    << label << ": left '" << name << "'";
            }
            EXPECT_EQ(check.exit_code, 1) << label << ": granary verify on an absent store";
            EXPECT_NE(text_of(dir / "verify.log").find("absent or incomplete"), std::string::npos)
                << label << ": " << text_of(dir / "verify.log");
        } else {
            ++complete;
            const auto s = Store::open(out);
            // A new store appears whole or not at all: never some of its steps.
            EXPECT_EQ(s.step_count(), static_cast<std::size_t>(kSteps)) << label;
            expect_intact(s, label);
            EXPECT_EQ(check.exit_code, 0) << label << ": " << text_of(dir / "verify.log");
            // Chunk files equal the reference's byte for byte (same size and directory, whose
            // block checksums verify_store has just checked the blocks against).
            ASSERT_EQ(s.manifest().chunks.size(), ref.manifest.chunks.size()) << label;
            for (std::size_t c = 0; c < ref.manifest.chunks.size(); ++c) {
                EXPECT_EQ(s.manifest().chunks[c].seal.bytes, ref.manifest.chunks[c].seal.bytes);
                EXPECT_EQ(s.manifest().chunks[c].seal.directory_hash,
                          ref.manifest.chunks[c].seal.directory_hash)
                    << label << ": chunk " << c;
            }
            for (std::size_t i = 0; i < s.step_count(); ++i) {
                EXPECT_EQ(s.manifest().steps[i].particles, ref.manifest.steps[i].particles);
            }
            EXPECT_TRUE(unlisted_chunk_files(out, s.manifest()).empty()) << label;
        }
        fs::remove_all(dir);
    }
    std::printf("%s: %d trials over %.2f s: %d absent, %d complete (%d ended before the kill)\n",
                case_name.c_str(), kTrials, seconds, absent, complete, kill_missed);
    ::testing::Test::RecordProperty("trials", kTrials);
    ::testing::Test::RecordProperty("absent", absent);
    ::testing::Test::RecordProperty("complete", complete);
    ::testing::Test::RecordProperty("kill_missed", kill_missed);
    ::testing::Test::RecordProperty("convert_ms", static_cast<int>(1000 * seconds));
    // The delays cover the run: some kills must land before the end and leave no store.
    EXPECT_GT(absent, 0);
    if (!::testing::Test::HasFailure()) {  // tens of MB; kept for a look when something failed
        fs::remove_all(testing::scratch_path("run").parent_path());
    }
}

void append_trials(const std::string& case_name, int particles, std::uint32_t seed) {
    const auto case_file = generate(case_name, particles);
    ASSERT_TRUE(fs::exists(case_file));
    const auto first_case = first_steps_case(case_file, kFirstSteps);
    const auto reference_path = testing::scratch_path("reference.granary");
    ASSERT_EQ(run_granary(convert_args(case_file, reference_path, false),
                          testing::scratch_path("reference.log"))
                  .exit_code,
              0)
        << text_of(testing::scratch_path("reference.log"));
    const auto ref = read_reference(reference_path);
    ASSERT_EQ(ref.steps.size(), static_cast<std::size_t>(kSteps));
    const auto base = testing::scratch_path("base.granary");
    ASSERT_EQ(run_granary(convert_args(first_case, base, false), testing::scratch_path("base.log"))
                  .exit_code,
              0)
        << text_of(testing::scratch_path("base.log"));
    ASSERT_EQ(Store::open(base).step_count(), static_cast<std::size_t>(kFirstSteps));
    // Appends without a kill: that they give what the trials expect, and how long they take
    // (the median of three, as the machine's load varies).
    std::vector<double> durations;
    for (int k = 0; k < 3; ++k) {
        const auto timed_path = testing::scratch_path("timed.granary");
        fs::remove_all(timed_path);
        fs::copy(base, timed_path, fs::copy_options::recursive);
        const auto timed = run_granary(convert_args(case_file, timed_path, true),
                                       testing::scratch_path("timed.log"));
        ASSERT_EQ(timed.exit_code, 0) << text_of(testing::scratch_path("timed.log"));
        durations.push_back(timed.seconds);
        if (k == 0) {
            const auto s = Store::open(timed_path);
            ASSERT_EQ(s.step_count(), static_cast<std::size_t>(kSteps));
            expect_steps_match(s, ref, "an uninterrupted append");
        }
    }
    const auto seconds = median(durations);

    // Kills spread over the whole run and a little past it, so that some land in the last
    // moments (the manifest, the rename) and some miss.
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> when(0.0, 1.1 * seconds);
    int unchanged = 0;
    int partial = 0;
    int complete = 0;
    int kill_missed = 0;
    int manifest_temporaries = 0;
    for (int t = 0; t < kTrials; ++t) {
        const auto dir = testing::scratch_path("trial-" + std::to_string(t));
        fs::create_directories(dir);
        const auto out = dir / "out.granary";
        fs::copy(base, out, fs::copy_options::recursive);
        const auto delay = std::chrono::microseconds(static_cast<long>(1e6 * when(rng)));
        const auto label = "append trial " + std::to_string(t) + " (kill after " +
                           std::to_string(delay.count()) + " us)";
        const auto ended =
            run_granary(convert_args(case_file, out, true), dir / "append.log", delay);
        if (!ended.killed) {
            ++kill_missed;
            EXPECT_EQ(ended.exit_code, 0) << label << ": " << text_of(dir / "append.log");
        }
        {
            // The store is there, opens, and every step it lists is intact and right.
            ASSERT_TRUE(fs::exists(out / kManifestName)) << label;
            const auto s = Store::open(out);
            const auto n = s.step_count();
            EXPECT_GE(n, static_cast<std::size_t>(kFirstSteps)) << label;
            EXPECT_LE(n, static_cast<std::size_t>(kSteps)) << label;
            expect_intact(s, label);
            expect_steps_match(s, ref, label);
            EXPECT_EQ(run_granary({"verify", out.string()}, dir / "verify.log").exit_code, 0)
                << label << ": " << text_of(dir / "verify.log");
            if (n == static_cast<std::size_t>(kFirstSteps)) {
                ++unchanged;
            } else if (n == static_cast<std::size_t>(kSteps)) {
                ++complete;
            } else {
                ++partial;
            }
        }
        for (const auto& name : directory_names(out)) {
            manifest_temporaries += name.rfind(".manifest.json.tmp-", 0) == 0 ? 1 : 0;
        }
        // A second --append, not interrupted, completes it.
        const auto again = run_granary(convert_args(case_file, out, true), dir / "again.log");
        EXPECT_EQ(again.exit_code, 0) << label << ": " << text_of(dir / "again.log");
        {
            const auto s = Store::open(out);
            EXPECT_EQ(s.step_count(), static_cast<std::size_t>(kSteps)) << label;
            expect_intact(s, label + ", appended again");
            expect_steps_match(s, ref, label + ", appended again");
            // What the killed run left in chunks/ (unlisted chunks, temporaries) is gone.
            EXPECT_EQ(unlisted_chunk_files(out, s.manifest()), std::vector<std::string>{}) << label;
        }
        fs::remove_all(dir);
    }
    std::printf(
        "%s --append: %d trials over %.2f s: %d unchanged, %d partial, %d complete (%d ended "
        "before the kill); %d left a manifest temporary\n",
        case_name.c_str(), kTrials, seconds, unchanged, partial, complete, kill_missed,
        manifest_temporaries);
    ::testing::Test::RecordProperty("trials", kTrials);
    ::testing::Test::RecordProperty("unchanged", unchanged);
    ::testing::Test::RecordProperty("partial_append", partial);
    ::testing::Test::RecordProperty("complete", complete);
    ::testing::Test::RecordProperty("kill_missed", kill_missed);
    ::testing::Test::RecordProperty("manifest_temporaries_left", manifest_temporaries);
    ::testing::Test::RecordProperty("append_ms", static_cast<int>(1000 * seconds));
    EXPECT_GT(partial, 0) << "no kill landed between two chunks of the append";
    if (!::testing::Test::HasFailure()) {
        fs::remove_all(testing::scratch_path("run").parent_path());
    }
}

TEST(StoreCrash, KilledConversionLeavesNoStoreOrAWholeOne) {
    fresh_conversion_trials("ribbon-blender", 20000, 1001);
}

TEST(StoreCrash, KilledConversionOfChangingCountsLeavesNoStoreOrAWholeOne) {
    fresh_conversion_trials("conveyor", 20000, 1002);
}

TEST(StoreCrash, KilledAppendKeepsEveryListedStepAndASecondAppendCompletesIt) {
    append_trials("ribbon-blender", 10000, 2001);
}

TEST(StoreCrash, KilledAppendOfChangingCountsKeepsEveryListedStep) {
    append_trials("conveyor", 10000, 2002);
}

}  // namespace
}  // namespace granary::store
