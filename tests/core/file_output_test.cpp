// The file-output layer: staged files (buffered and positional writes, commit, errors), stale
// staging left by processes that are gone, and the lock file.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

#include "core/error.h"
#include "core/file_lock.h"
#include "core/staged_directory.h"
#include "core/staged_file.h"
#include "core/staging_registry.h"
#include "core/stale_staging.h"

namespace fs = std::filesystem;

namespace granary {
namespace {

fs::path fresh_folder(const std::string& name) {
    auto root =
        fs::temp_directory_path() / ("granary-test-" + name + "-" + std::to_string(::getpid()));
    fs::remove_all(root);
    fs::create_directories(root);
    return root;
}

std::string text_of(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::string> names_in(const fs::path& dir) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) {
        names.push_back(e.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
}

// The pid of a child that has exited and been reaped: a process that is gone.
std::int64_t dead_pid() {
    const pid_t child = ::fork();
    if (child == 0) {
        ::_exit(0);
    }
    int status = 0;
    ::waitpid(child, &status, 0);
    return child;
}

TEST(StagedFile, CommitsBufferedAndPositionalWritesUnderTheTargetName) {
    const auto root = fresh_folder("staged-file");
    const auto target = root / "out.bin";
    {
        StagedFile file(target, "tmp", 4);
        file.write("....");        // a placeholder header, filled in last
        file.write("ab");          // buffered
        file.write("cdefghijkl");  // larger than the buffer: written directly
        file.write_at(0, "HEAD", 4);
        EXPECT_FALSE(fs::exists(target));
        EXPECT_EQ(names_in(root).size(), 1u);
        EXPECT_EQ(file.bytes_written(), 16u);
        file.commit();
    }
    EXPECT_EQ(text_of(target), "HEADabcdefghijkl");
    EXPECT_EQ(names_in(root), std::vector<std::string>{"out.bin"});
}

TEST(StagedFile, ReplacesAnOldFileAndLeavesNothingWhenAbandoned) {
    const auto root = fresh_folder("staged-file-replace");
    const auto target = root / "out.txt";
    std::ofstream(target) << "old";
    {
        StagedFile file(target, "tmp", 1024);
        file.write("half");
    }
    EXPECT_EQ(text_of(target), "old");
    EXPECT_EQ(names_in(root), std::vector<std::string>{"out.txt"});
    StagedFile file(target, "tmp", 1024);
    file.write("new");
    file.commit();
    EXPECT_EQ(text_of(target), "new");
}

TEST(StagedFile, ErrorsNameThePathAndTheOsError) {
    const auto root = fresh_folder("staged-file-error");
    try {
        StagedFile file(root / "missing" / "out.txt", "tmp", 16);
        FAIL() << "a file in a missing folder was created";
    } catch (const IoError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find((root / "missing").string()), std::string::npos) << what;
        EXPECT_NE(what.find("No such file or directory"), std::string::npos) << what;
    }
    // The target's name is taken by a folder that is not empty: the rename fails, and says so.
    fs::create_directories(root / "taken" / "inside");
    StagedFile file(root / "taken", "tmp", 16);
    file.write("x");
    try {
        file.commit();
        FAIL() << "a file was renamed over a folder";
    } catch (const IoError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("cannot rename"), std::string::npos) << what;
        EXPECT_NE(what.find((root / "taken").string()), std::string::npos) << what;
    }
}

TEST(StagedDirectory, FilesCommittedInsideItAppearWithItAndAreKnownToBeInside) {
    const auto root = fresh_folder("staged-inside");
    const auto target = root / "run";
    {
        StagedDirectory out(target, false);
        // Relative spellings name the same folder.
        EXPECT_TRUE(staging::inside_registered_folder(out.path() / "sub" / ".." / "a.bin"));
        EXPECT_FALSE(staging::inside_registered_folder(out.path()));
        EXPECT_FALSE(staging::inside_registered_folder(root / "a.bin"));
        StagedFile file(out.path() / "a.bin", "tmp", 8);
        file.write("inside");
        file.commit();
        EXPECT_EQ(text_of(out.path() / "a.bin"), "inside");
        out.commit();
        EXPECT_FALSE(staging::inside_registered_folder(out.path() / "b.bin"));
    }
    EXPECT_EQ(text_of(target / "a.bin"), "inside");
    EXPECT_EQ(names_in(target), std::vector<std::string>{"a.bin"});
}

TEST(StagingName, ReadsTargetTagAndPid) {
    const auto n = parse_staging_name(".run.granary.partial-1234");
    ASSERT_TRUE(n);
    EXPECT_EQ(n->target, "run.granary");
    EXPECT_EQ(n->tag, "partial");
    EXPECT_EQ(n->pid, 1234);
    const auto f = parse_staging_name(".c000003.gch.tmp-77-12");
    ASSERT_TRUE(f);
    EXPECT_EQ(f->target, "c000003.gch");
    EXPECT_EQ(f->pid, 77);
    for (const char* other :
         {"run.granary", ".bashrc", ".run.partial-", ".run.partial-0", ".run.partial--5",
          ".run.partial-12x", ".run.Partial-12", ".run.partial-99999999999", ".run.tmp-5-"}) {
        EXPECT_FALSE(parse_staging_name(other)) << other;
    }
}

TEST(StaleStaging, RemovesWhatDeadProcessesLeftAndKeepsWhatLiveOnesWrite) {
    const auto root = fresh_folder("stale");
    const auto dead = dead_pid();
    ASSERT_FALSE(process_running(dead));
    ASSERT_TRUE(process_running(::getpid()));
    const auto mine = std::to_string(::getpid());
    const auto gone = std::to_string(dead);
    fs::create_directories(root / (".out.granary.partial-" + gone) / "chunks");
    std::ofstream(root / (".out.granary.partial-" + gone) / "chunks" / "c000000.gch") << "x";
    fs::create_directories(root / (".out.granary.partial-" + mine));
    std::ofstream(root / (".out.granary.tmp-" + gone + "-3")) << "x";
    std::ofstream(root / (".out.granary.tmp-" + mine + "-4")) << "x";
    fs::create_directories(root / (".other.granary.partial-" + gone));  // not ours to judge
    fs::create_directories(root / "out.granary");
    std::ofstream(root / ".hidden-notes") << "x";

    const auto removed = remove_stale_staging(root, "out.granary");
    EXPECT_EQ(removed.size(), 2u);
    EXPECT_EQ(names_in(root),
              (std::vector<std::string>{".hidden-notes", ".other.granary.partial-" + gone,
                                        ".out.granary.partial-" + mine,
                                        ".out.granary.tmp-" + mine + "-4", "out.granary"}));
    // Without a target name: every staged entry of a dead process (the inside of a store).
    EXPECT_EQ(remove_stale_staging(root).size(), 1u);
    EXPECT_FALSE(fs::exists(root / (".other.granary.partial-" + gone)));
    EXPECT_TRUE(remove_stale_staging(root / "absent").empty());
}

TEST(StaleStaging, ANewStagedDirectoryClearsItsTargetsStaleStaging) {
    const auto root = fresh_folder("stale-directory");
    const auto gone = std::to_string(dead_pid());
    fs::create_directories(root / (".run.partial-" + gone));
    fs::create_directories(root / (".run.old-" + gone));
    StagedDirectory out(root / "run", false);
    std::ofstream(out.path() / "a.txt") << "a";
    out.commit();
    EXPECT_EQ(names_in(root), std::vector<std::string>{"run"});
    EXPECT_EQ(text_of(root / "run" / "a.txt"), "a");
}

TEST(FileLock, IsExclusiveUntilReleasedAndNamesItsHolder) {
    const auto root = fresh_folder("lock");
    const auto path = root / "write.lock";
    {
        auto first = FileLock::acquire(path, false);
        ASSERT_TRUE(first);
        EXPECT_EQ(FileLock::holder(path), ::getpid());
        // Another open file description (as another process has) cannot take it.
        EXPECT_FALSE(FileLock::acquire(path, false));
        // Nor can a child process, which sees the same holder.
        const pid_t child = ::fork();
        if (child == 0) {
            const bool taken = FileLock::acquire(path, false).has_value();
            ::_exit(taken ? 1 : 0);
        }
        int status = 0;
        ::waitpid(child, &status, 0);
        EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    }
    EXPECT_TRUE(FileLock::acquire(path, false));
}

TEST(FileLock, AWaiterGetsTheLockWhenItsHolderExits) {
    const auto root = fresh_folder("lock-wait");
    const auto path = root / "write.lock";
    int ready[2];
    ASSERT_EQ(::pipe(ready), 0);
    const pid_t holder = ::fork();
    if (holder == 0) {
        auto lock = FileLock::acquire(path, false);
        const char c = lock ? 'y' : 'n';
        (void)!::write(ready[1], &c, 1);
        ::usleep(300000);
        ::_exit(0);  // the kernel drops the lock
    }
    char c = 0;
    ASSERT_EQ(::read(ready[0], &c, 1), 1);
    ASSERT_EQ(c, 'y');
    EXPECT_EQ(FileLock::holder(path), holder);
    EXPECT_FALSE(FileLock::acquire(path, false));
    const auto waited = FileLock::acquire(path, true);
    EXPECT_TRUE(waited);
    EXPECT_EQ(FileLock::holder(path), ::getpid());
    int status = 0;
    ::waitpid(holder, &status, 0);
    ::close(ready[0]);
    ::close(ready[1]);
}

}  // namespace
}  // namespace granary
