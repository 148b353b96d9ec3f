// The backend table: every backend has a row, compiled in or with the reason it is absent.
#include "backends/registry.h"

#include "core/error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

namespace granary::render {
namespace {

using ::testing::HasSubstr;

std::string create_error(std::string_view name) {
    try {
        (void)create_renderer(name);
    } catch (const ValueError& e) {
        return e.what();
    }
    return "";
}

TEST(Registry, ListsEmbreeAndOpenGL) {
    const auto table = backend_table();
    ASSERT_EQ(table.size(), 2u);
    EXPECT_EQ(table[0].name, "embree");
    EXPECT_EQ(table[1].name, "opengl");
    for (const auto& e : table) {
        EXPECT_FALSE(e.help.empty());
        EXPECT_EQ(e.compiled_in, e.create != nullptr) << e.name;
        if (!e.compiled_in) {
            EXPECT_FALSE(e.absent_reason.empty()) << e.name;
        }
    }
}

TEST(Registry, UnknownNamesListTheValidOnesAndTheClosest) {
    EXPECT_EQ(create_error("embre"),
              "unknown backend 'embre'; valid: embree, opengl (did you mean 'embree'?)");
    EXPECT_EQ(create_error("opngl"),
              "unknown backend 'opngl'; valid: embree, opengl (did you mean 'opengl'?)");
    EXPECT_EQ(create_error("vulkan"), "unknown backend 'vulkan'; valid: embree, opengl");
}

TEST(Registry, AbsentBackendsSayWhy) {
    for (const auto& e : backend_table()) {
        if (e.compiled_in) {
            const auto r = create_renderer(e.name);
            ASSERT_NE(r, nullptr);
            EXPECT_EQ(r->name(), e.name);
        } else {
            EXPECT_THAT(create_error(e.name), HasSubstr(std::string(e.absent_reason)));
        }
    }
}

}  // namespace
}  // namespace granary::render
