#include "core/staged_directory.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/error.h"

namespace fs = std::filesystem;

namespace granary {
namespace {

fs::path fresh_folder(const std::string& name) {
    const auto root = fs::temp_directory_path() / ("granary-test-" + name);
    fs::remove_all(root);
    fs::create_directories(root);
    return root;
}

TEST(StagedDirectory, AppearsUnderItsNameOnlyWhenCommitted) {
    const auto root = fresh_folder("staged-commit");
    const auto target = root / "run";
    {
        StagedDirectory out(target, false);
        std::ofstream(out.path() / "a.txt") << "data";
        EXPECT_FALSE(fs::exists(target));
        out.commit();
    }
    EXPECT_TRUE(fs::exists(target / "a.txt"));
    EXPECT_EQ(std::distance(fs::directory_iterator(root), fs::directory_iterator()), 1);
}

TEST(StagedDirectory, LeavesNothingWhenAbandoned) {
    const auto root = fresh_folder("staged-abandon");
    const auto target = root / "run";
    try {
        StagedDirectory out(target, false);
        std::ofstream(out.path() / "half.txt") << "half";
        throw IoError("disk full");
    } catch (const IoError&) {
    }
    EXPECT_FALSE(fs::exists(target));
    EXPECT_TRUE(fs::is_empty(root));
}

TEST(StagedDirectory, RefusesAnExistingFolderUnlessReplacing) {
    const auto root = fresh_folder("staged-replace");
    const auto target = root / "run";
    fs::create_directories(target);
    std::ofstream(target / "old.txt") << "old";
    EXPECT_THROW(StagedDirectory(target, false), ValueError);
    EXPECT_TRUE(fs::exists(target / "old.txt"));
    StagedDirectory out(target, true);
    std::ofstream(out.path() / "new.txt") << "new";
    out.commit();
    EXPECT_TRUE(fs::exists(target / "new.txt"));
    EXPECT_FALSE(fs::exists(target / "old.txt"));
    EXPECT_EQ(std::distance(fs::directory_iterator(root), fs::directory_iterator()), 1);
}

}  // namespace
}  // namespace granary
