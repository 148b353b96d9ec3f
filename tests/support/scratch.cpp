#include "tests/support/scratch.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>

namespace granary::testing {

std::filesystem::path scratch_path(const std::string& name) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string test = info == nullptr ? std::string("no-test")
                                       : std::string(info->test_suite_name()) + "." + info->name();
    for (auto& c : test) {
        c = c == '/' ? '_' : c;
    }
    const auto dir = std::filesystem::temp_directory_path() /
                     ("granary-tests-" + std::to_string(::getpid())) / test;
    std::filesystem::create_directories(dir);
    return dir / name;
}

std::vector<std::string> folder_entries(const std::filesystem::path& dir) {
    std::vector<std::string> names;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
}

}  // namespace granary::testing
