// Writers of one store take turns: `granary convert --append` (the real binary) holds the
// store's lock file for the whole append, so a second append fails at once with a clear
// message or, with --wait, waits; either way the store ends valid with exactly the steps
// expected. An append also removes the staging that dead writers left and keeps what a live
// process is writing.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/file_lock.h"
#include "formats/store/store_reader.h"
#include "formats/store/store_writer.h"
#include "tests/support/child_process.h"
#include "tests/support/scratch.h"

namespace granary::store {
namespace {

namespace fs = std::filesystem;

constexpr int kSteps = 12;
constexpr int kFirstSteps = 4;  // the steps of the store that --append extends

// The granary binary running with `args`, stdout and stderr to `log`.
class Granary {
  public:
    Granary(const std::vector<std::string>& args, fs::path log)
        : log_(std::move(log)), pid_(testing::spawn_logged(GRANARY_CLI, args, log_)) {}
    Granary(const Granary&) = delete;
    Granary& operator=(const Granary&) = delete;
    ~Granary() {
        if (pid_ > 0) {
            ::kill(pid_, SIGKILL);
            (void)exit_code();
        }
    }

    // Whether it is still running (it has neither exited nor been waited for).
    [[nodiscard]] bool running() const {
        int status = 0;
        return pid_ > 0 && ::waitpid(pid_, &status, WNOHANG) == 0;
    }
    // Waits for it; its exit code, -1 if it did not exit normally.
    int exit_code() {
        int status = 0;
        while (pid_ > 0 && ::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
        }
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    [[nodiscard]] std::string output() const {
        std::ifstream in(log_);
        std::stringstream s;
        s << in.rdbuf();
        return s.str();
    }

  private:
    fs::path log_;
    pid_t pid_ = -1;
};

int run(const std::vector<std::string>& args, const std::string& log_name, std::string* output) {
    Granary g(args, testing::scratch_path(log_name));
    const int code = g.exit_code();
    *output = g.output();
    return code;
}

// A ribbon-blender run of `steps` steps (the same kinematics, so its first steps are those of
// every longer run).
fs::path generate(int steps, int particles) {
    const auto dir =
        testing::scratch_path("run-" + std::to_string(steps) + "-" + std::to_string(particles));
    std::string out;
    EXPECT_EQ(run({"generate", "ribbon-blender", dir.string(), "--particles",
                   std::to_string(particles), "--steps", std::to_string(steps), "--quiet"},
                  "generate.log", &out),
              0)
        << out;
    return dir / "ribbon-blender.case";
}

std::vector<std::string> append_args(const fs::path& case_file, const fs::path& store) {
    return {"convert", case_file.string(), store.string(), "--append", "--steps-per-chunk",
            "2",       "--quiet"};
}

// A store holding the first steps, and the case file of the whole run.
struct Setup {
    fs::path full_case;
    fs::path store;
};

Setup make_base(int particles) {
    Setup s{generate(kSteps, particles), testing::scratch_path("base.granary")};
    std::string out;
    EXPECT_EQ(run({"convert", generate(kFirstSteps, particles).string(), s.store.string(),
                   "--steps-per-chunk", "2", "--quiet"},
                  "base.log", &out),
              0)
        << out;
    EXPECT_EQ(Store::open(s.store).step_count(), static_cast<std::size_t>(kFirstSteps));
    return s;
}

void expect_valid_with_steps(const fs::path& store, std::size_t steps, const std::string& label) {
    std::string out;
    EXPECT_EQ(run({"verify", store.string()}, "verify.log", &out), 0) << label << ": " << out;
    EXPECT_NE(out.find("intact"), std::string::npos) << label << ": " << out;
    EXPECT_EQ(Store::open(store).step_count(), steps) << label;
}

TEST(AppendLock, OtherWritersFailAtOnceWhileTheLockIsHeld) {
    const auto s = make_base(2000);
    {
        const auto held = FileLock::acquire(s.store / kLockName, false);
        ASSERT_TRUE(held);
        std::string out;
        const auto start = std::chrono::steady_clock::now();
        EXPECT_EQ(run(append_args(s.full_case, s.store), "refused.log", &out), 1) << out;
        EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(20));
        EXPECT_NE(
            out.find("store '" + s.store.string() + "' is being written by another process (pid " +
                     std::to_string(::getpid()) + ")"),
            std::string::npos)
            << out;
        EXPECT_NE(out.find("--wait"), std::string::npos) << out;
        // Untouched: the refused append wrote nothing.
        expect_valid_with_steps(s.store, kFirstSteps, "after the refused append");
        // Nor may a --force conversion replace the store under its writer.
        EXPECT_EQ(run({"convert", s.full_case.string(), s.store.string(), "--force", "--quiet"},
                      "replace.log", &out),
                  1)
            << out;
        EXPECT_NE(out.find("is being written by another process (pid " +
                           std::to_string(::getpid()) + ")"),
                  std::string::npos)
            << out;
        expect_valid_with_steps(s.store, kFirstSteps, "after the refused replacement");
    }
    std::string out;
    EXPECT_EQ(run(append_args(s.full_case, s.store), "append.log", &out), 0) << out;
    expect_valid_with_steps(s.store, kSteps, "after the append");
}

TEST(AppendLock, WaitWaitsForTheHolderThenAppends) {
    const auto s = make_base(2000);
    auto args = append_args(s.full_case, s.store);
    args.emplace_back("--wait");
    std::optional<FileLock> held = FileLock::acquire(s.store / kLockName, false);
    ASSERT_TRUE(held);
    Granary waiting(args, testing::scratch_path("waiting.log"));
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    EXPECT_TRUE(waiting.running()) << waiting.output();
    EXPECT_EQ(Store::open(s.store).step_count(), static_cast<std::size_t>(kFirstSteps));
    held.reset();
    EXPECT_EQ(waiting.exit_code(), 0) << waiting.output();
    EXPECT_NE(waiting.output().find("waiting for it to finish"), std::string::npos)
        << waiting.output();
    expect_valid_with_steps(s.store, kSteps, "after the waiting append");
}

// The particle count of each step from `first` on (the two runs appended differ in it).
std::vector<std::uint64_t> counts_from(const fs::path& store, std::size_t first) {
    const auto m = Store::open(store).manifest();
    std::vector<std::uint64_t> counts;
    for (std::size_t i = first; i < m.steps.size(); ++i) {
        counts.push_back(m.steps[i].particles);
    }
    return counts;
}

TEST(AppendLock, TwoAppendsStartedTogetherEndWithExactlyOneRunsSteps) {
    // Two runs whose first steps have the store's times: either may extend it, but the store
    // must end holding the steps of one of them, whole, never a mix.
    const auto s = make_base(20000);
    const auto other_case = generate(kSteps, 10000);
    const std::vector<std::uint64_t> all_first(kSteps - kFirstSteps, 20000);
    const std::vector<std::uint64_t> all_other(kSteps - kFirstSteps, 10000);
    int refused = 0;
    int waited = 0;
    // The second starts at moments spread over the first's run: at once, and when the first
    // has listed some of its chunks (which an unserialised second append would mix with its
    // own, or overwrite under the first's manifest).
    for (const int round : {0, 1, 2, 3, 4, 5, 6, 7}) {
        const bool wait = round % 2 == 1;
        const auto delay = std::chrono::milliseconds(40 * (round / 2));
        const auto store = testing::scratch_path("together.granary");
        fs::remove_all(store);
        fs::copy(s.store, store, fs::copy_options::recursive);
        auto args = append_args(s.full_case, store);
        auto other_args = append_args(other_case, store);
        if (wait) {
            args.emplace_back("--wait");
            other_args.emplace_back("--wait");
        }
        Granary first(args, testing::scratch_path("first.log"));
        std::this_thread::sleep_for(delay);
        Granary second(other_args, testing::scratch_path("second.log"));
        const int a = first.exit_code();
        const int b = second.exit_code();
        const auto label = std::string(wait ? "with --wait" : "without --wait") + ", " +
                           std::to_string(delay.count()) + " ms apart: " + first.output() + " / " +
                           second.output();
        // One appends; the other waits and finds nothing left to add, or is refused whole.
        EXPECT_TRUE(a == 0 || b == 0) << label;
        for (const auto& [code, g] : {std::pair{a, &first}, std::pair{b, &second}}) {
            if (code != 0) {
                ++refused;
                EXPECT_FALSE(wait) << label;
                EXPECT_EQ(code, 1) << label;
                EXPECT_NE(g->output().find("is being written by another process"),
                          std::string::npos)
                    << label;
            }
        }
        const auto both = first.output() + second.output();
        waited += wait && both.find("waiting for it to finish") != std::string::npos ? 1 : 0;
        expect_valid_with_steps(store, kSteps, label);
        const auto counts = counts_from(store, kFirstSteps);
        EXPECT_TRUE(counts == all_first || counts == all_other)
            << label << ": the appended steps mix the two runs";
    }
    std::printf(
        "two appends at once: one refused in %d of 4 rounds without --wait, one waited "
        "in %d of 4 with --wait\n",
        refused, waited);
}

TEST(AppendLock, AnAppendRemovesWhatDeadWritersLeftAndKeepsWhatLiveOnesWrite) {
    const auto s = make_base(2000);
    const pid_t child = ::fork();
    if (child == 0) {
        ::_exit(0);
    }
    int status = 0;
    ::waitpid(child, &status, 0);
    const auto gone = std::to_string(child);
    const auto mine = std::to_string(::getpid());
    const auto beside = s.store.parent_path();
    const std::vector<fs::path> stale = {beside / (".base.granary.partial-" + gone),
                                         s.store / (".manifest.json.tmp-" + gone + "-0"),
                                         s.store / "chunks" / (".c000002.gch.tmp-" + gone + "-1")};
    const std::vector<fs::path> live = {beside / (".base.granary.partial-" + mine),
                                        s.store / "chunks" / (".c000002.gch.tmp-" + mine + "-2")};
    fs::create_directories(stale[0] / "chunks");
    fs::create_directories(live[0]);
    for (const auto& file : {stale[1], stale[2], live[1]}) {
        std::ofstream(file) << "half a file";
    }
    std::string out;
    EXPECT_EQ(run(append_args(s.full_case, s.store), "append.log", &out), 0) << out;
    for (const auto& p : stale) {
        EXPECT_FALSE(fs::exists(p)) << p;
        EXPECT_NE(out.find("removed '" + p.string() + "', left by process " + gone),
                  std::string::npos)
            << out;
    }
    for (const auto& p : live) {
        EXPECT_TRUE(fs::exists(p)) << p;
    }
    expect_valid_with_steps(s.store, kSteps, "after the append");
}

}  // namespace
}  // namespace granary::store
