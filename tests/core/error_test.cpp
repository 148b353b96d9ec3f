#include "core/error.h"

#include <gtest/gtest.h>

namespace granary {
namespace {

TEST(Error, GathersContextOutermostFirst) {
    try {
        with_context("reading step 12 of blender.case", [] {
            with_context("parsing blender0012.geo", [] {
                throw FormatError("blender0012.geo", 88, std::nullopt, "bad float 'x1.0'");
            });
        });
        FAIL() << "no exception";
    } catch (const Error& e) {
        EXPECT_EQ(e.full_message(),
                  "reading step 12 of blender.case: parsing blender0012.geo: "
                  "blender0012.geo, line 88: bad float 'x1.0'");
    }
}

TEST(Error, FormatErrorNamesTheByteOffset) {
    const FormatError e("p.mgeo", std::nullopt, 4096, "count 7 exceeds the 12 bytes left");
    EXPECT_STREQ(e.what(), "p.mgeo, byte 4096: count 7 exceeds the 12 bytes left");
}

}  // namespace
}  // namespace granary
