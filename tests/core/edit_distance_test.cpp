// Edit distances counted by hand, and the "did you mean" choice built on them.
#include <gtest/gtest.h>

#include <array>
#include <string_view>

#include "core/edit_distance.h"

namespace granary {
namespace {

TEST(EditDistance, CountsInsertionsDeletionsAndSubstitutions) {
    EXPECT_EQ(edit_distance("", ""), 0u);
    EXPECT_EQ(edit_distance("embree", "embree"), 0u);
    EXPECT_EQ(edit_distance("embre", "embree"), 1u);      // one insertion
    EXPECT_EQ(edit_distance("genrate", "generate"), 1u);  // one insertion
    EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);    // two substitutions, one insertion
    EXPECT_EQ(edit_distance("", "abc"), 3u);
}

TEST(EditDistance, ClosestNameIsTheNearestWithinTwoEdits) {
    constexpr std::array<std::string_view, 3> names = {"embree", "opengl", "vulkan"};
    EXPECT_EQ(closest_name("embre", names), "embree");
    EXPECT_EQ(closest_name("opngl", names), "opengl");
    EXPECT_EQ(closest_name("optix", names), "");  // more than two edits from every name
    EXPECT_EQ(closest_name("optix", names, 10), "opengl");
}

}  // namespace
}  // namespace granary
