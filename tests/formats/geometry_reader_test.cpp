// Reads EnSight geometry files: our writer's output in every dialect/encoding/byte order read
// back, the real sample files of ../shared/ensight-samples (facts from its README), and broken
// files that must give a FormatError naming the file and where.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "formats/ensight/binary_input.h"
#include "formats/ensight/file_bytes.h"
#include "formats/ensight/geometry_reader.h"
#include "formats/ensight/geometry_writer.h"
#include "tests/support/scratch.h"
#include "tests/support/skip_policy.h"

namespace fs = std::filesystem;

namespace granary::ensight {
namespace {

using ::testing::HasSubstr;

fs::path scratch(const std::string& name) {
    return granary::testing::scratch_path(name);
}

std::string slurp(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

void spit(const fs::path& path, const std::string& bytes) {
    fs::remove(path);  // a fresh file: truncating one in place is slow on some file systems
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

StepSource source_of(const fs::path& path, std::size_t offset = 0, std::size_t line = 1) {
    auto file = FileBytes::open(path);
    const auto sniffed = sniff_encoding(*file);
    return StepSource{file, offset, line, sniffed.encoding, sniffed.byte_order};
}

Geometry read(const fs::path& path, Dialect dialect, std::size_t offset = 0, std::size_t line = 1) {
    return read_geometry(source_of(path, offset, line), dialect);
}

// Reads `path` as `encoding` (a cut file may be too short to sniff).
Geometry read_as(const fs::path& path, Dialect dialect, Encoding encoding) {
    return read_geometry(StepSource{FileBytes::open(path), 0, 1, encoding, std::nullopt}, dialect);
}

// The FormatError message of reading `path`, or "" if it reads.
std::string error_of(const fs::path& path, Dialect dialect,
                     std::optional<Encoding> encoding = std::nullopt) {
    try {
        if (encoding) {
            read_as(path, dialect, *encoding);
        } else {
            read(path, dialect);
        }
    } catch (const FormatError& e) {
        return e.what();
    }
    return "";
}

std::size_t count_elements(const Geometry& g, ElementType type) {
    std::size_t n = 0;
    for (const auto& p : g.parts) {
        for (const auto& b : p.blocks) {
            if (b.type == type) {
                n += b.element_count();
            }
        }
    }
    return n;
}

std::size_t count_nodes(const Geometry& g) {
    std::size_t n = 0;
    for (const auto& p : g.parts) {
        n += p.node_count();
    }
    return n;
}

// Checks the invariants every result must satisfy: connectivity inside the part's nodes,
// counts consistent with the connectivity.
void expect_consistent(const Geometry& g) {
    for (const auto& p : g.parts) {
        ASSERT_EQ(p.y.size(), p.node_count());
        ASSERT_EQ(p.z.size(), p.node_count());
        for (const auto& b : p.blocks) {
            for (const auto n : b.connectivity) {
                ASSERT_GE(n, 0);
                ASSERT_LT(static_cast<std::size_t>(n), p.node_count());
            }
            const int npe = nodes_per_element(b.type);
            if (npe > 0) {
                EXPECT_EQ(b.connectivity.size() % static_cast<std::size_t>(npe), 0u);
                EXPECT_TRUE(b.counts.empty());
            } else {
                std::size_t sum = 0;
                for (const auto c : b.type == ElementType::nsided ? b.counts : b.face_counts) {
                    sum += static_cast<std::size_t>(c);
                }
                EXPECT_EQ(sum, b.connectivity.size());
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Round trip through our writer

Part mixed_part(int number, float shift) {
    // Two hexa8 sharing a face, a tetra4, a penta6 and a pyramid5 on top, two tria3 and a quad4
    // on the side, a bar2 and a point: every node used.
    Part p;
    p.number = number;
    p.name = fmt::format("mixed part {}", number);
    const float pts[][3] = {
        {0, 0, 0},       {1, 0, 0},    {1, 1, 0},    {0, 1, 0},       {0, 0, 1},         {1, 0, 1},
        {1, 1, 1},       {0, 1, 1},    {2, 0, 0},    {2, 1, 0},       {2, 0, 1},         {2, 1, 1},
        {0.5f, 0.5f, 2}, {1.5f, 0, 2}, {1.5f, 1, 2}, {-1e-7f, 3, -2}, {-123.456f, 7, 8},
    };
    int id = 1000 * number;
    for (const auto& q : pts) {
        p.x.push_back(q[0] + shift);
        p.y.push_back(-q[1] * 1.25e-3f);  // negative values touch their neighbours in ASCII
        p.z.push_back(q[2] * 3.5e4f);
        id += 7;  // sparse, and far from positions
        p.node_ids.push_back(id);
    }
    auto block = [](ElementType t, std::vector<std::int32_t> conn, std::int32_t first_id) {
        ElementBlock b;
        b.type = t;
        b.connectivity = std::move(conn);
        for (std::size_t e = 0; e < b.element_count(); ++e) {
            b.ids.push_back(first_id + static_cast<std::int32_t>(e) * 3);
        }
        return b;
    };
    p.blocks.push_back(block(ElementType::hexa8, {0, 1, 2, 3, 4, 5, 6, 7, 1, 8, 9, 2, 5, 10, 11, 6},
                             100 * number + 1));
    p.blocks.push_back(block(ElementType::tetra4, {4, 5, 7, 12}, 100 * number + 20));
    p.blocks.push_back(block(ElementType::penta6, {5, 10, 13, 6, 11, 14}, 100 * number + 30));
    p.blocks.push_back(block(ElementType::pyramid5, {4, 5, 6, 7, 12}, 100 * number + 40));
    p.blocks.push_back(block(ElementType::tria3, {0, 1, 5, 0, 5, 4}, 100 * number + 50));
    p.blocks.push_back(block(ElementType::quad4, {3, 2, 6, 7}, 100 * number + 60));
    p.blocks.push_back(block(ElementType::bar2, {15, 16}, 100 * number + 70));
    p.blocks.push_back(block(ElementType::point, {16}, 100 * number + 80));
    return p;
}

struct Variant {
    Dialect dialect;
    Encoding encoding;
    ByteOrder order;
    IdMode ids;
};

std::string variant_name(const ::testing::TestParamInfo<Variant>& info) {
    const auto& v = info.param;
    std::string s = v.dialect == Dialect::ensight6 ? "Es6" : "Gold";
    s += v.encoding == Encoding::ascii      ? "Ascii"
         : v.encoding == Encoding::c_binary ? "CBinary"
                                            : "Fortran";
    if (v.encoding != Encoding::ascii) {
        s += v.order == ByteOrder::little ? "Little" : "Big";
    }
    s += v.ids == IdMode::given ? "IdsGiven" : "IdsOff";
    return s;
}

std::vector<Variant> all_variants() {
    std::vector<Variant> out;
    for (const auto d : {Dialect::ensight6, Dialect::gold}) {
        for (const auto e : {Encoding::ascii, Encoding::c_binary, Encoding::fortran_binary}) {
            for (const auto o : {ByteOrder::little, ByteOrder::big}) {
                if (e == Encoding::ascii && o == ByteOrder::big) {
                    continue;
                }
                for (const auto ids : {IdMode::off, IdMode::given}) {
                    out.push_back({d, e, o, ids});
                }
            }
        }
    }
    return out;
}

class RoundTrip : public ::testing::TestWithParam<Variant> {};

void expect_close(float expected, float actual, bool exact) {
    if (exact) {
        EXPECT_EQ(std::bit_cast<std::uint32_t>(expected), std::bit_cast<std::uint32_t>(actual));
    } else {
        EXPECT_NEAR(expected, actual, 6e-6 * std::fabs(expected) + 1e-35);
    }
}

TEST_P(RoundTrip, ReadsBackWhatWasWritten) {
    const auto v = GetParam();
    const WriteOptions o{v.dialect, v.encoding, v.order, v.ids, v.ids};
    const std::vector<Part> parts = {mixed_part(1, 0.0f), mixed_part(3, 10.0f)};
    const auto path = scratch("rt-" + variant_name({v, 0}) + ".geo");
    write_geometry(path, parts, o, "round trip");
    const auto g = read(path, v.dialect);
    expect_consistent(g);

    EXPECT_EQ(g.description1, "round trip");
    EXPECT_EQ(g.node_ids, v.ids);
    EXPECT_EQ(g.element_ids, v.ids);
    EXPECT_TRUE(g.unsupported_parts.empty());
    EXPECT_EQ(g.end_offset, fs::file_size(path));
    if (v.encoding == Encoding::ascii) {
        EXPECT_FALSE(g.byte_order.has_value());
    } else {
        EXPECT_EQ(g.byte_order, v.order);
    }
    ASSERT_EQ(g.parts.size(), parts.size());
    std::int32_t global = 0;
    for (std::size_t i = 0; i < parts.size(); ++i) {
        const auto& w = parts[i];
        const auto& r = g.parts[i];
        EXPECT_EQ(r.number, w.number);
        EXPECT_EQ(r.name, w.name);
        ASSERT_EQ(r.node_count(), w.node_count());
        for (std::size_t n = 0; n < w.node_count(); ++n) {
            const bool exact = v.encoding != Encoding::ascii;
            expect_close(w.x[n], r.x[n], exact);
            expect_close(w.y[n], r.y[n], exact);
            expect_close(w.z[n], r.z[n], exact);
        }
        if (v.ids == IdMode::given) {
            EXPECT_EQ(r.node_ids, w.node_ids);
        } else {
            EXPECT_TRUE(r.node_ids.empty());
        }
        if (v.dialect == Dialect::ensight6) {
            // Every node is used, so the part's nodes are its slice of the global list.
            ASSERT_EQ(r.source_nodes.size(), w.node_count());
            for (std::size_t n = 0; n < w.node_count(); ++n) {
                EXPECT_EQ(r.source_nodes[n], global + static_cast<std::int32_t>(n));
            }
        } else {
            EXPECT_TRUE(r.source_nodes.empty());
        }
        global += static_cast<std::int32_t>(w.node_count());
        ASSERT_EQ(r.blocks.size(), w.blocks.size());
        for (std::size_t b = 0; b < w.blocks.size(); ++b) {
            EXPECT_EQ(r.blocks[b].type, w.blocks[b].type);
            EXPECT_EQ(r.blocks[b].connectivity, w.blocks[b].connectivity);
            if (v.ids == IdMode::given) {
                EXPECT_EQ(r.blocks[b].ids, w.blocks[b].ids);
            } else {
                EXPECT_TRUE(r.blocks[b].ids.empty());
            }
        }
    }
}

INSTANTIATE_TEST_SUITE_P(AllVariants, RoundTrip, ::testing::ValuesIn(all_variants()), variant_name);

TEST(RoundTrip, GoldPartWithoutElements) {
    Part cloud;
    cloud.number = 2;
    cloud.name = "cloud";
    cloud.x = {1, 2, 3};
    cloud.y = {4, 5, 6};
    cloud.z = {7, 8, 9};
    cloud.node_ids = {5, 6, 7};
    const std::vector<Part> parts = {cloud, mixed_part(4, 1.0f)};
    for (const auto e : {Encoding::ascii, Encoding::c_binary, Encoding::fortran_binary}) {
        const auto path = scratch("cloud.geo");
        write_geometry(path, parts, {Dialect::gold, e, ByteOrder::big}, "cloud");
        const auto g = read(path, Dialect::gold);
        ASSERT_EQ(g.parts.size(), 2u);
        EXPECT_EQ(g.parts[0].x, cloud.x);
        EXPECT_TRUE(g.parts[0].blocks.empty());
        EXPECT_EQ(g.parts[1].blocks.size(), 8u);
    }
}

// EnSight 6 parts that share nodes and leave some unused: each part keeps only its own, in
// ascending global order.
TEST(RoundTrip, Es6PartsKeepOnlyTheirNodesInGlobalOrder) {
    const std::string text =
        "shared nodes\n"
        "second line\n"
        "node id given\n"
        "element id off\n"
        "coordinates\n"
        "       5\n"
        "      50 1.00000e+00 0.00000e+00 0.00000e+00\n"
        "      40 2.00000e+00 0.00000e+00 0.00000e+00\n"
        "      30 3.00000e+00 0.00000e+00 0.00000e+00\n"
        "      20 4.00000e+00 0.00000e+00 0.00000e+00\n"
        "      10 5.00000e+00 0.00000e+00 0.00000e+00\n"
        "part 7\n"
        "first\n"
        "tria3\n"
        "       1\n"
        "      10      30      50\n"
        "part 8\n"
        "second\n"
        "bar2\n"
        "       1\n"
        "      30      20\n";
    const auto path = scratch("shared.geo");
    spit(path, text);
    const auto g = read(path, Dialect::ensight6);
    ASSERT_EQ(g.parts.size(), 2u);
    EXPECT_EQ(g.parts[0].number, 7);
    EXPECT_EQ(g.parts[0].source_nodes, (std::vector<std::int32_t>{0, 2, 4}));
    EXPECT_EQ(g.parts[0].node_ids, (std::vector<std::int32_t>{50, 30, 10}));
    EXPECT_EQ(g.parts[0].x, (std::vector<float>{1, 3, 5}));
    EXPECT_EQ(g.parts[0].blocks[0].connectivity, (std::vector<std::int32_t>{2, 1, 0}));
    EXPECT_EQ(g.parts[1].source_nodes, (std::vector<std::int32_t>{2, 3}));
    EXPECT_EQ(g.parts[1].blocks[0].connectivity, (std::vector<std::int32_t>{0, 1}));
    EXPECT_EQ(g.end_line, 22u);
}

// Free-format lines (writers that ignore the widths) and `ignore` ids.
TEST(RoundTrip, FreeFormatAsciiAndIgnoredIds) {
    const std::string text =
        "free format\n"
        "\n"
        "node id ignore\n"
        "element id ignore\n"
        "coordinates\n"
        "3\n"
        "123456789 1.5 -2.5e-3 3\n"
        "7 4.0 5.0 6.0\n"
        "       9  7.0  8.0  9.0\n"
        "part 1\n"
        "p\n"
        "tria3\n"
        "1\n"
        "555 3 2 1\n";
    const auto path = scratch("free.geo");
    spit(path, text);
    const auto g = read(path, Dialect::ensight6);
    ASSERT_EQ(g.parts.size(), 1u);
    const auto& p = g.parts[0];
    EXPECT_EQ(g.node_ids, IdMode::ignore);
    EXPECT_TRUE(p.node_ids.empty());
    EXPECT_TRUE(p.blocks[0].ids.empty());
    EXPECT_EQ(p.x, (std::vector<float>{1.5f, 4.0f, 7.0f}));
    EXPECT_EQ(p.y[0], -2.5e-3f);
    EXPECT_EQ(p.blocks[0].connectivity, (std::vector<std::int32_t>{2, 1, 0}));
}

TEST(RoundTrip, GoldAsciiPolygonsPolyhedraAndGhosts) {
    const std::string text =
        "poly\n"
        "hedra\n"
        "node id off\n"
        "element id given\n"
        "extents\n"
        " 0.00000e+00 1.00000e+00\n"
        " 0.00000e+00 1.00000e+00\n"
        " 0.00000e+00 1.00000e+00\n"
        "part\n"
        "         1\n"
        "tet as nfaced\n"
        "coordinates\n"
        "         4\n"
        "0\n1\n0\n0\n"
        "0\n0\n1\n0\n"
        "0\n0\n0\n1\n"
        "nsided\n"
        "         2\n"
        "        11\n"
        "        12\n"
        "         3\n"
        "         4\n"
        "         1         2         3\n"
        "1 2 4 3\n"
        "nfaced\n"
        "         1\n"
        "        21\n"
        "         4\n"
        "         3\n"
        "         3\n"
        "         3\n"
        "         3\n"
        "         1         3         2\n"
        "         1         2         4\n"
        "         2         3         4\n"
        "         1         4         3\n"
        "g_tria3\n"
        "         1\n"
        "        31\n"
        "         1         2         4\n";
    const auto path = scratch("poly.geo");
    spit(path, text);
    const auto g = read(path, Dialect::gold);
    expect_consistent(g);
    ASSERT_EQ(g.parts.size(), 1u);
    const auto& blocks = g.parts[0].blocks;
    ASSERT_EQ(blocks.size(), 3u);
    EXPECT_EQ(blocks[0].type, ElementType::nsided);
    EXPECT_EQ(blocks[0].counts, (std::vector<std::int32_t>{3, 4}));
    EXPECT_EQ(blocks[0].ids, (std::vector<std::int32_t>{11, 12}));
    EXPECT_EQ(blocks[0].connectivity, (std::vector<std::int32_t>{0, 1, 2, 0, 1, 3, 2}));
    EXPECT_EQ(blocks[1].type, ElementType::nfaced);
    EXPECT_EQ(blocks[1].counts, (std::vector<std::int32_t>{4}));
    EXPECT_EQ(blocks[1].face_counts, (std::vector<std::int32_t>{3, 3, 3, 3}));
    EXPECT_EQ(blocks[1].connectivity.size(), 12u);
    EXPECT_EQ(blocks[2].type, ElementType::tria3);  // the ghost is kept as an element
    EXPECT_EQ(blocks[2].ids, (std::vector<std::int32_t>{31}));
}

// Single-file transient: BEGIN/END TIME STEP blocks, read one after the other from end_offset.
TEST(RoundTrip, SingleFileTransientSteps) {
    const std::vector<Part> step0 = {mixed_part(1, 0.0f)};
    const std::vector<Part> step1 = {mixed_part(1, 5.0f), mixed_part(2, 9.0f)};
    for (const auto e : {Encoding::ascii, Encoding::c_binary, Encoding::fortran_binary}) {
        for (const auto d : {Dialect::ensight6, Dialect::gold}) {
            const WriteOptions o{d, e, ByteOrder::big, IdMode::given, IdMode::given};
            const auto a = scratch("step0.geo");
            const auto b = scratch("step1.geo");
            write_geometry(a, step0, o, "step 0");
            write_geometry(b, step1, o, "step 1");
            std::string out;
            auto wrap = [&](const std::string& body, bool first) {
                if (e == Encoding::ascii) {
                    out += "BEGIN TIME STEP\n" + body + "END TIME STEP\n";
                    return;
                }
                // The banner once at the top, then one BEGIN … END block per step.
                const std::size_t banner = e == Encoding::fortran_binary ? 88 : 80;
                auto marker = [&](const char* text) {
                    std::string s(80, '\0');
                    std::memcpy(s.data(), text, std::strlen(text));
                    if (e == Encoding::fortran_binary) {
                        const std::string m("\0\0\0\x50", 4);
                        return m + s + m;
                    }
                    return s;
                };
                if (first) {
                    out += body.substr(0, banner);
                }
                out += marker("BEGIN TIME STEP") + body.substr(banner) + marker("END TIME STEP");
            };
            wrap(slurp(a), true);
            wrap(slurp(b), false);
            const auto path = scratch("transient.geo");
            spit(path, out);

            const auto g0 = read(path, d);
            ASSERT_EQ(g0.parts.size(), 1u);
            EXPECT_EQ(g0.description1, "step 0");
            const auto g1 = read(path, d, g0.end_offset, g0.end_line);
            ASSERT_EQ(g1.parts.size(), 2u);
            EXPECT_EQ(g1.description1, "step 1");
            EXPECT_EQ(g1.parts[0].x[0], 5.0f);
            EXPECT_EQ(g1.parts[1].node_ids, step1[1].node_ids);
            EXPECT_EQ(g1.end_offset, out.size());
            if (e == Encoding::ascii) {
                EXPECT_EQ(g1.end_line,
                          static_cast<std::size_t>(std::count(out.begin(), out.end(), '\n') + 1));
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Layouts our writer does not produce, built item by item

class Records {
  public:
    Records(Encoding encoding, ByteOrder order)
        : fortran_(encoding == Encoding::fortran_binary), order_(order) {}

    Records& str(std::string_view text) {
        std::string s(80, '\0');
        std::memcpy(s.data(), text.data(), text.size());
        record(s);
        return *this;
    }
    Records& ints(const std::vector<std::int32_t>& values) {
        std::string s;
        for (const auto v : values) {
            s += word(static_cast<std::uint32_t>(v));
        }
        record(s);
        return *this;
    }
    Records& floats(const std::vector<float>& values) {
        std::string s;
        for (const auto v : values) {
            s += word(std::bit_cast<std::uint32_t>(v));
        }
        record(s);
        return *this;
    }
    [[nodiscard]] const std::string& bytes() const { return bytes_; }

  private:
    std::string word(std::uint32_t v) const {
        if ((order_ == ByteOrder::big) != (std::endian::native == std::endian::big)) {
            v = __builtin_bswap32(v);
        }
        std::string s(4, '\0');
        std::memcpy(s.data(), &v, 4);
        return s;
    }
    void record(const std::string& payload) {
        const auto marker = word(static_cast<std::uint32_t>(payload.size()));
        bytes_ += fortran_ ? marker + payload + marker : payload;
    }

    bool fortran_;
    ByteOrder order_;
    std::string bytes_;
};

TEST(Structured, GoldBinaryBlocksOfEveryKindAreSkippedExactly) {
    for (const auto e : {Encoding::c_binary, Encoding::fortran_binary}) {
        for (const auto o : {ByteOrder::little, ByteOrder::big}) {
            Records r(e, o);
            r.str(e == Encoding::c_binary ? "C Binary" : "Fortran Binary")
                .str("structured")
                .str("and not")
                .str("node id given")
                .str("element id given")
                .str("extents")
                .floats({0, 1, 0, 1, 0, 1});
            // 3 x 2 x 1 nodes, 2 cells, by range; uniform: origin and spacing.
            r.str("part").ints({1}).str("uniform grid");
            r.str("block uniform iblanked with_ghost range").ints({1, 3, 2, 3, 5, 5});
            r.floats({0, 0, 0}).floats({1, 1, 1}).ints({1, 1, 1, 1, 1, 1});
            r.str("ghost_flags").ints({0, 0}).str("node_ids").ints({1, 2, 3, 4, 5, 6});
            r.str("element_ids").ints({1, 2});
            r.str("part").ints({2}).str("rectilinear grid").str("block rectilinear");
            r.ints({2, 3, 2}).floats({0, 1}).floats({0, 1, 2}).floats({0, 1});
            r.str("part").ints({3}).str("curvilinear grid").str("block");
            r.ints({2, 1, 1}).floats({0, 1}).floats({2, 3}).floats({4, 5});
            r.str("part").ints({4}).str("triangle").str("coordinates").ints({3});
            r.ints({40, 50, 60}).floats({1, 2, 3}).floats({4, 5, 6}).floats({7, 8, 9});
            r.str("g_tria3").ints({1}).ints({77}).ints({3, 1, 2});
            const auto path = scratch("structured.geo");
            spit(path, r.bytes());
            const auto g = read(path, Dialect::gold);
            EXPECT_EQ(
                g.unsupported_parts,
                (std::vector<std::string>{"uniform grid", "rectilinear grid", "curvilinear grid"}));
            ASSERT_EQ(g.parts.size(), 1u);
            EXPECT_EQ(g.parts[0].number, 4);
            EXPECT_EQ(g.parts[0].node_ids, (std::vector<std::int32_t>{40, 50, 60}));
            EXPECT_EQ(g.parts[0].z, (std::vector<float>{7, 8, 9}));
            EXPECT_EQ(g.parts[0].blocks[0].connectivity, (std::vector<std::int32_t>{2, 0, 1}));
            EXPECT_EQ(g.byte_order, o);
            EXPECT_EQ(g.end_offset, r.bytes().size());
        }
    }
}

TEST(Structured, Es6BinaryBlockWithComponentRecords) {
    for (const auto e : {Encoding::c_binary, Encoding::fortran_binary}) {
        for (const auto o : {ByteOrder::little, ByteOrder::big}) {
            Records r(e, o);
            r.str(e == Encoding::c_binary ? "C Binary" : "Fortran Binary")
                .str("es6")
                .str("structured")
                .str("node id off")
                .str("element id off")
                .str("coordinates")
                .ints({3})
                .floats({0, 0, 0, 1, 0, 0, 0, 1, 0});
            r.str("part 1").str("grid").str("block iblanked").ints({2, 2, 1});
            r.floats({0, 1, 0, 1}).floats({0, 0, 1, 1}).floats({0, 0, 0, 0}).ints({1, 1, 1, 1});
            r.str("part 2").str("triangle").str("tria3").ints({1}).ints({1, 2, 3});
            const auto path = scratch("structured6.geo");
            spit(path, r.bytes());
            const auto g = read(path, Dialect::ensight6);
            EXPECT_EQ(g.unsupported_parts, (std::vector<std::string>{"grid"}));
            ASSERT_EQ(g.parts.size(), 1u);
            EXPECT_EQ(g.parts[0].number, 2);
            EXPECT_EQ(g.parts[0].x, (std::vector<float>{0, 1, 0}));
            EXPECT_EQ(g.parts[0].source_nodes, (std::vector<std::int32_t>{0, 1, 2}));
            EXPECT_EQ(g.byte_order, o);
        }
    }
}

TEST(Structured, AsciiBlocksAreSkippedUpToTheNextPart) {
    const std::string text =
        "a\nb\nnode id given\nelement id given\n"
        "part\n         1\ngrid\nblock uniform with_ghost\n         2         2         1\n"
        " 0.00000e+00\n 0.00000e+00\n 0.00000e+00\n 1.00000e+00\n 1.00000e+00\n 1.00000e+00\n"
        "ghost_flags\n         0\nnode_ids\n1\n2\n3\n4\nelement_ids\n1\n"
        "part\n         2\npoints\ncoordinates\n         1\n         9\n 1.0\n 2.0\n 3.0\n"
        "point\n         1\n         5\n         1\n";
    const auto path = scratch("structured.geo");
    spit(path, text);
    const auto g = read(path, Dialect::gold);
    EXPECT_EQ(g.unsupported_parts, (std::vector<std::string>{"grid"}));
    ASSERT_EQ(g.parts.size(), 1u);
    EXPECT_EQ(g.parts[0].node_ids, (std::vector<std::int32_t>{9}));
    EXPECT_EQ(g.parts[0].blocks[0].ids, (std::vector<std::int32_t>{5}));

    spit(path, "a\nb\nnode id off\nelement id off\npart\n1\ngrid\nblock\n1 1 1\n0\n0\nzero\n");
    EXPECT_THAT(error_of(path, Dialect::gold),
                HasSubstr(", line 12: unexpected line 'zero' in the structured part 1 'grid'"));
}

// Counts and part numbers that read as plausible in both byte orders: the file's structure
// decides.
TEST(ByteOrderDetection, AmbiguousNumbersAreSettledByTheStructure) {
    // Gold, little-endian part number 65536 reads as 256 big-endian.
    Part p = mixed_part(1, 0.0f);
    p.number = 65536;
    const auto path = scratch("order.geo");
    write_geometry(path, std::vector<Part>{p},
                   {Dialect::gold, Encoding::c_binary, ByteOrder::little, IdMode::off, IdMode::off},
                   "order");
    auto g = read(path, Dialect::gold);
    EXPECT_EQ(g.byte_order, ByteOrder::little);
    EXPECT_EQ(g.parts.at(0).number, 65536);

    // EnSight 6, little-endian node count 65536 reads as 256 big-endian, and both fit the file.
    Part big;
    big.number = 1;
    big.name = "many nodes";
    for (int i = 0; i < 65536; ++i) {
        big.x.push_back(static_cast<float>(i));
        big.y.push_back(1.0f);
        big.z.push_back(2.0f);
    }
    big.blocks.push_back({ElementType::point, {65535}, {}, {}, {}});
    write_geometry(
        path, std::vector<Part>{big},
        {Dialect::ensight6, Encoding::c_binary, ByteOrder::little, IdMode::off, IdMode::off},
        "order");
    g = read(path, Dialect::ensight6);
    EXPECT_EQ(g.byte_order, ByteOrder::little);
    ASSERT_EQ(g.parts.at(0).node_count(), 1u);
    EXPECT_EQ(g.parts[0].x[0], 65535.0f);
    EXPECT_EQ(g.parts[0].source_nodes[0], 65535);
}

// ---------------------------------------------------------------------------------------------
// Real samples

class Samples : public ::testing::Test {
  protected:
    void SetUp() override {
        root_ = GRANARY_SAMPLES_DIR;
        if (!fs::is_directory(root_)) {
            GRANARY_SKIP_UNLESS_REQUIRED("samples folder " + root_.string() + " not found");
        }
    }
    fs::path at(const std::string& rel) const { return root_ / rel; }

    fs::path root_;
};

// EnSight 6 parts hold only the nodes their elements use (blow's global list has one node no
// element uses), so they are compared with the Gold reference through source_nodes.
void expect_blow(const Geometry& g, const Geometry& reference, Dialect d, bool exact,
                 const std::string& what, bool step0 = true) {
    SCOPED_TRACE(what);
    expect_consistent(g);
    ASSERT_EQ(g.parts.size(), 1u);
    EXPECT_EQ(count_elements(g, ElementType::quad4), 129u);
    EXPECT_EQ(count_elements(g, ElementType::tria3), 928u);
    EXPECT_EQ(g.node_ids, IdMode::off);
    const auto& p = g.parts[0];
    const auto& r = reference.parts[0];
    ASSERT_EQ(r.node_count(), 687u);
    std::set<std::int32_t> used;
    for (const auto& b : r.blocks) {
        used.insert(b.connectivity.begin(), b.connectivity.end());
    }
    std::vector<std::int32_t> global(p.node_count());
    if (d == Dialect::gold) {
        ASSERT_EQ(p.node_count(), 687u);
        for (std::size_t n = 0; n < global.size(); ++n) {
            global[n] = static_cast<std::int32_t>(n);
        }
    } else {
        ASSERT_EQ(p.node_count(), used.size());
        EXPECT_EQ(p.source_nodes, std::vector<std::int32_t>(used.begin(), used.end()));
        global = p.source_nodes;
    }
    if (step0) {
        EXPECT_EQ(p.x[0], 5.0f);
        EXPECT_EQ(p.y[0], 7.0f);
        EXPECT_EQ(p.z[0], 10.0f);
    }
    for (std::size_t n = 0; n < p.node_count(); ++n) {
        const auto gn = static_cast<std::size_t>(global[n]);
        expect_close(r.x[gn], p.x[n], exact);
        expect_close(r.y[gn], p.y[n], exact);
        expect_close(r.z[gn], p.z[n], exact);
    }
    ASSERT_EQ(p.blocks.size(), r.blocks.size());
    for (std::size_t b = 0; b < r.blocks.size(); ++b) {
        std::vector<std::int32_t> conn;
        for (const auto n : p.blocks[b].connectivity) {
            conn.push_back(global[static_cast<std::size_t>(n)]);
        }
        EXPECT_EQ(conn, r.blocks[b].connectivity);
    }
}

TEST_F(Samples, BlowAllSevenVariantsAgree) {
    struct File {
        const char* name;
        Dialect dialect;
        bool transient;
    };
    const File files[] = {
        {"vtkdata-blow/blow1_ascii.geo", Dialect::gold, true},
        {"vtkdata-blow/blow1_bin.geo", Dialect::gold, true},
        {"vtkdata-blow/blow2_ascii.geo000", Dialect::gold, false},
        {"vtkdata-blow/blow2_bin.geo000", Dialect::gold, false},
        {"vtkdata-blow/blow3_bin.geo", Dialect::ensight6, true},
        {"vtkdata-blow/blow4_bin.geo000", Dialect::ensight6, false},
        {"vtkdata-blow/blow5_ascii.geo", Dialect::ensight6, false},
    };
    const auto reference = read(at("vtkdata-blow/blow2_bin.geo000"), Dialect::gold);
    EXPECT_EQ(reference.byte_order, ByteOrder::big);
    const auto reference1 = read(at("vtkdata-blow/blow2_bin.geo001"), Dialect::gold);
    for (const auto& f : files) {
        const auto path = at(f.name);
        const bool ascii = std::string(f.name).find("ascii") != std::string::npos;
        const auto g = read(path, f.dialect);
        expect_blow(g, reference, f.dialect, !ascii, f.name);
        if (!ascii) {
            EXPECT_EQ(g.byte_order, ByteOrder::big) << f.name;
        }
        if (f.transient) {
            // Step 1 starts where step 0 stopped and ends the file.
            EXPECT_LT(g.end_offset, fs::file_size(path));
            const auto g1 = read(path, f.dialect, g.end_offset, g.end_line);
            expect_blow(g1, reference1, f.dialect, !ascii, std::string(f.name) + " step 1", false);
            EXPECT_EQ(g1.end_offset, fs::file_size(path));
        } else {
            EXPECT_EQ(g.end_offset, fs::file_size(path));
        }
    }
}

TEST_F(Samples, Elements6EveryTypeWithTouchingThreeDigitExponents) {
    const auto g = read(at("vtkdata-elements-manual/elements6.geo"), Dialect::ensight6);
    expect_consistent(g);
    EXPECT_EQ(g.node_ids, IdMode::assign);
    ASSERT_EQ(g.parts.size(), 1u);
    const auto& p = g.parts[0];
    const std::vector<ElementType> types = {
        ElementType::point,   ElementType::bar2,     ElementType::bar3,      ElementType::tria3,
        ElementType::tria6,   ElementType::quad4,    ElementType::quad8,     ElementType::tetra4,
        ElementType::tetra10, ElementType::pyramid5, ElementType::pyramid13, ElementType::hexa8,
        ElementType::hexa20,  ElementType::penta6,   ElementType::penta15};
    std::set<ElementType> seen;
    for (const auto& b : p.blocks) {
        EXPECT_EQ(b.element_count(), 1u) << keyword(b.type);
        seen.insert(b.type);
    }
    EXPECT_EQ(seen, std::set<ElementType>(types.begin(), types.end()));
    ASSERT_FALSE(p.source_nodes.empty());
    EXPECT_LT(p.source_nodes.back(), 108);
    // Global node 2 (0-based 1) is "2.00000e+0006.00000e+0000.00000e+000"; node 9 has 5e-1.
    for (std::size_t i = 0; i < p.node_count(); ++i) {
        if (p.source_nodes[i] == 1) {
            EXPECT_EQ(p.x[i], 2.0f);
            EXPECT_EQ(p.y[i], 6.0f);
        }
        if (p.source_nodes[i] == 8) {
            EXPECT_EQ(p.x[i], 0.5f);
            EXPECT_EQ(p.y[i], 5.0f);
        }
    }
}

TEST_F(Samples, ElementsGoldWithNsided) {
    const auto g = read(at("vtkdata-elements-manual/elements.geo"), Dialect::gold);
    expect_consistent(g);
    ASSERT_EQ(g.parts.size(), 2u);
    EXPECT_EQ(g.parts[0].blocks.size(), 15u);
    EXPECT_EQ(g.parts[1].name, "nsided element");
    ASSERT_EQ(g.parts[1].blocks.size(), 1u);
    EXPECT_EQ(g.parts[1].blocks[0].type, ElementType::nsided);
    EXPECT_EQ(g.parts[1].blocks[0].counts, (std::vector<std::int32_t>{4}));
    EXPECT_EQ(g.parts[1].blocks[0].connectivity, (std::vector<std::int32_t>{0, 1, 2, 3}));
    EXPECT_EQ(g.parts[1].x[0], 6.0f);
}

void expect_manual_example(const Geometry& g, Dialect d) {
    expect_consistent(g);
    EXPECT_EQ(g.node_ids, IdMode::given);
    EXPECT_EQ(g.element_ids, IdMode::given);
    ASSERT_EQ(g.parts.size(), 2u);
    ASSERT_EQ(g.unsupported_parts.size(), 1u);
    EXPECT_THAT(g.unsupported_parts[0], HasSubstr("3D struct-part"));
    const auto& p1 = g.parts[0];
    ASSERT_EQ(p1.blocks.size(), 2u);
    EXPECT_EQ(p1.blocks[0].type, ElementType::tria3);
    EXPECT_EQ(p1.blocks[0].ids, (std::vector<std::int32_t>{102, 103}));
    EXPECT_EQ(p1.blocks[1].type, ElementType::hexa8);
    EXPECT_EQ(p1.blocks[1].ids, (std::vector<std::int32_t>{104}));
    // Element 102 is nodes 15 20 22 = (4,0,0) (5,0,0) (5,1,0), whatever the order of the list.
    const auto& c = p1.blocks[0].connectivity;
    const std::vector<std::int32_t> want_ids = {15, 20, 22};
    const std::vector<float> want_x = {4, 5, 5};
    const std::vector<float> want_y = {0, 0, 1};
    for (std::size_t k = 0; k < 3; ++k) {
        const auto n = static_cast<std::size_t>(c[k]);
        EXPECT_EQ(p1.node_ids[n], want_ids[k]);
        EXPECT_EQ(p1.x[n], want_x[k]);
        EXPECT_EQ(p1.y[n], want_y[k]);
    }
    // Hexa 104 is 20 40 44 22 60 61 62 63.
    std::vector<std::int32_t> hexa_ids;
    for (const auto n : p1.blocks[1].connectivity) {
        hexa_ids.push_back(p1.node_ids[static_cast<std::size_t>(n)]);
    }
    EXPECT_EQ(hexa_ids, (std::vector<std::int32_t>{20, 40, 44, 22, 60, 61, 62, 63}));
    const auto& p2 = g.parts[1];
    ASSERT_EQ(p2.blocks.size(), 1u);
    EXPECT_EQ(p2.blocks[0].type, ElementType::bar2);
    EXPECT_EQ(p2.blocks[0].ids, (std::vector<std::int32_t>{101}));
    std::vector<std::int32_t> bar_ids;
    for (const auto n : p2.blocks[0].connectivity) {
        bar_ids.push_back(p2.node_ids[static_cast<std::size_t>(n)]);
    }
    EXPECT_EQ(bar_ids, d == Dialect::ensight6 ? (std::vector<std::int32_t>{31, 15})
                                              : (std::vector<std::int32_t>{31, 15}));
}

TEST_F(Samples, ManualExampleEnSight6AndGold) {
    const auto g6 = read(at("vtkdata-elements-manual/manual-example/en6.geo"), Dialect::ensight6);
    expect_manual_example(g6, Dialect::ensight6);
    // EnSight 6 parts take their nodes from the unordered global list: 15 31 20 40 22 44 55 …
    EXPECT_EQ(g6.parts[1].source_nodes, (std::vector<std::int32_t>{0, 1}));
    const auto gg = read(at("vtkdata-elements-manual/manual-example/engold.geo"), Dialect::gold);
    expect_manual_example(gg, Dialect::gold);
    EXPECT_EQ(gg.parts[0].node_count(), 10u);
}

TEST_F(Samples, TinyGeoFortranStyleTouchingNegatives) {
    const auto g = read(at("covise-tiny-ens6/TINY.GEO"), Dialect::ensight6);
    expect_consistent(g);
    EXPECT_EQ(g.node_ids, IdMode::given);
    ASSERT_EQ(g.parts.size(), 2u);
    EXPECT_EQ(g.parts[0].name, "All Fluid Elements");
    EXPECT_EQ(count_elements(g, ElementType::hexa8), 9184u);
    EXPECT_EQ(count_elements(g, ElementType::quad4), 3640u);
    std::set<std::int32_t> used;
    std::int32_t max_id = 0;
    for (const auto& p : g.parts) {
        used.insert(p.source_nodes.begin(), p.source_nodes.end());
        for (const auto id : p.node_ids) {
            max_id = std::max(max_id, id);
        }
    }
    EXPECT_EQ(used.size(), 11118u);
    EXPECT_EQ(*used.rbegin(), 11117);
    EXPECT_EQ(max_id, 11243);
    // Line "      21-0.82041E-10 0.40000E+00 0.00000E+00": node id 21 touches a negative x.
    const auto& p = g.parts[0];
    bool found = false;
    for (std::size_t i = 0; i < p.node_count(); ++i) {
        if (p.node_ids[i] == 21) {
            found = true;
            EXPECT_FLOAT_EQ(p.x[i], -0.82041e-10f);
            EXPECT_FLOAT_EQ(p.y[i], 0.4f);
        }
    }
    EXPECT_TRUE(found);
    EXPECT_EQ(p.blocks[0].ids.front(), 1);
}

TEST_F(Samples, FvmPolyhedraAsciiAndBlankPaddedBinaryAgree) {
    const auto b = read(at("vtkdata-misc/test_bin.geo"), Dialect::gold);
    const auto a = read(at("vtkdata-misc/test.geo"), Dialect::gold);
    EXPECT_EQ(b.byte_order, ByteOrder::little);
    for (const auto* g : {&a, &b}) {
        expect_consistent(*g);
        ASSERT_EQ(g->parts.size(), 2u);
        EXPECT_EQ(g->parts[0].name, "Volume");
        EXPECT_EQ(g->parts[1].name, "Surface");
        EXPECT_EQ(count_nodes(*g), 537u);
        EXPECT_EQ(count_elements(*g, ElementType::hexa8), 122u);
        EXPECT_EQ(count_elements(*g, ElementType::nfaced), 18u);
        EXPECT_EQ(count_elements(*g, ElementType::quad4), 133u);
        EXPECT_EQ(count_elements(*g, ElementType::nsided), 18u);
    }
    for (std::size_t i = 0; i < 2; ++i) {
        const auto& pa = a.parts[i];
        const auto& pb = b.parts[i];
        ASSERT_EQ(pa.node_count(), pb.node_count());
        for (std::size_t n = 0; n < pa.node_count(); ++n) {
            expect_close(pb.x[n], pa.x[n], false);
            expect_close(pb.z[n], pa.z[n], false);
        }
        ASSERT_EQ(pa.blocks.size(), pb.blocks.size());
        for (std::size_t k = 0; k < pa.blocks.size(); ++k) {
            EXPECT_EQ(pa.blocks[k].connectivity, pb.blocks[k].connectivity);
            EXPECT_EQ(pa.blocks[k].counts, pb.blocks[k].counts);
            EXPECT_EQ(pa.blocks[k].face_counts, pb.blocks[k].face_counts);
        }
    }
}

TEST_F(Samples, LShapePointPartsInATimeStep) {
    const auto path = at("vtkdata-misc/LShape_geometry.geo");
    const auto g = read(path, Dialect::gold);
    expect_consistent(g);
    EXPECT_EQ(g.byte_order, ByteOrder::little);
    EXPECT_EQ(g.node_ids, IdMode::given);
    ASSERT_EQ(g.parts.size(), 5u);
    EXPECT_EQ(g.parts[0].name, "all");
    EXPECT_EQ(count_elements(g, ElementType::hexa8), 3u);
    EXPECT_EQ(count_elements(g, ElementType::point), 40u);
    for (std::size_t i = 1; i < 5; ++i) {
        ASSERT_EQ(g.parts[i].blocks.size(), 1u);
        EXPECT_EQ(g.parts[i].blocks[0].type, ElementType::point);
    }
    EXPECT_EQ(g.end_offset, fs::file_size(path));  // the one step ends the file
}

TEST_F(Samples, OpenFoamCavity) {
    const auto g = read(at("ensight-reader-casefiles/cavity/geometry"), Dialect::gold);
    expect_consistent(g);
    EXPECT_EQ(g.node_ids, IdMode::assign);
    ASSERT_EQ(g.parts.size(), 3u);
    EXPECT_EQ(g.parts[0].name, "internalMesh");
    EXPECT_EQ(count_elements(g, ElementType::hexa8), 400u);
    EXPECT_EQ(count_elements(g, ElementType::quad4), 80u);
    EXPECT_EQ(count_nodes(g), 1046u);
}

TEST_F(Samples, CellTypesEveryTypeIncludingPolyhedra) {
    const auto g = read(at("ensight-reader-casefiles/cell_types/cell_types.geo"), Dialect::gold);
    expect_consistent(g);
    ASSERT_EQ(g.parts.size(), 1u);
    EXPECT_EQ(g.parts[0].node_count(), 130u);
    std::set<ElementType> seen;
    for (const auto& b : g.parts[0].blocks) {
        EXPECT_GT(b.element_count(), 0u);
        seen.insert(b.type);
    }
    EXPECT_EQ(seen.size(), 17u);
}

TEST_F(Samples, SphereIdsGiven) {
    const auto g = read(at("ensight-reader-casefiles/sphere/sphere.0.00000.geo"), Dialect::gold);
    expect_consistent(g);
    EXPECT_EQ(g.node_ids, IdMode::given);
    EXPECT_EQ(count_nodes(g), 50u);
    EXPECT_EQ(count_elements(g, ElementType::tria3), 96u);
    ASSERT_EQ(g.parts.size(), 1u);
    EXPECT_EQ(g.parts[0].node_ids.size(), 50u);
    EXPECT_EQ(g.parts[0].blocks[0].ids.size(), 96u);
}

TEST_F(Samples, GeometryShapes) {
    const auto g = read(at("ensight-reader-casefiles/geometry_shapes/case/geometry_shapes.geo"),
                        Dialect::gold);
    expect_consistent(g);
    EXPECT_GT(count_elements(g, ElementType::tria3), 0u);
    EXPECT_GT(count_elements(g, ElementType::quad4), 0u);
    EXPECT_GT(count_elements(g, ElementType::nsided), 0u);
}

TEST_F(Samples, GuardRail) {
    const auto g = read(at("pyensight-guard-rail/crash.geo"), Dialect::gold);
    expect_consistent(g);
    EXPECT_EQ(g.byte_order, ByteOrder::little);
    EXPECT_EQ(g.parts.size(), 15u);
    EXPECT_EQ(count_nodes(g), 8178u);
    EXPECT_EQ(count_elements(g, ElementType::hexa8), 658u);
    EXPECT_EQ(count_elements(g, ElementType::quad4), 5939u);
    EXPECT_EQ(g.parts[14].name, "guardrail");
}

TEST_F(Samples, StructuredPartsAreReportedAndSkipped) {
    struct File {
        const char* name;
        Dialect dialect;
        std::size_t blocks;
    };
    const File files[] = {
        {"vtkdata-misc/office6_bin.geo", Dialect::ensight6, 1},
        {"vtkdata-misc/office_ascii.geo", Dialect::gold, 1},
        {"vtkdata-misc/office_bin.geo", Dialect::gold, 1},
        {"vtkdata-misc/naca.gold.bin.geo", Dialect::gold, 3},
        {"vtkdata-misc/RectGrid_ascii.geo", Dialect::gold, 1},
        {"vtkdata-misc/RectGrid_bin.geo", Dialect::gold, 1},
    };
    for (const auto& f : files) {
        SCOPED_TRACE(f.name);
        const auto path = at(f.name);
        const auto g = read(path, f.dialect);
        EXPECT_TRUE(g.parts.empty());
        EXPECT_EQ(g.unsupported_parts.size(), f.blocks);
        EXPECT_EQ(g.end_offset, fs::file_size(path));
        if (std::string(f.name).find("bin") != std::string::npos) {
            EXPECT_EQ(g.byte_order, ByteOrder::big);
        }
    }
    const auto naca = read(at("vtkdata-misc/naca.gold.bin.geo"), Dialect::gold);
    EXPECT_EQ(naca.unsupported_parts[1], "block 2, Mins/Maxs=(I:1/241,J:1/65,K:1/1)");
}

TEST_F(Samples, EveryTruncationOfASampleFailsCleanly) {
    // Cut the polyhedra sample at many lengths: each cut is a FormatError or (at a section
    // boundary) a shorter geometry; never a crash.
    const auto full_bytes = slurp(at("vtkdata-misc/test_bin.geo"));
    const auto full = read(at("vtkdata-misc/test_bin.geo"), Dialect::gold);
    const auto path = scratch("cut-sample.geo");
    std::size_t errors = 0;
    std::size_t tries = 0;
    for (std::size_t len = 0; len < full_bytes.size(); len += 37) {
        spit(path, full_bytes.substr(0, len));
        ++tries;
        try {
            const auto g = read_as(path, Dialect::gold, Encoding::c_binary);
            EXPECT_LT(count_elements(g, ElementType::nsided) + g.parts.size(),
                      count_elements(full, ElementType::nsided) + full.parts.size());
        } catch (const FormatError& e) {
            EXPECT_THAT(e.what(), HasSubstr(path.string()));
            EXPECT_THAT(e.what(), HasSubstr("byte "));
            ++errors;
        }
    }
    EXPECT_GE(errors + 2, tries);
}

// ---------------------------------------------------------------------------------------------
// Broken input

std::int32_t be_or_le(std::int32_t v, ByteOrder o) {
    auto u = static_cast<std::uint32_t>(v);
    if ((o == ByteOrder::big) != (std::endian::native == std::endian::big)) {
        u = __builtin_bswap32(u);
    }
    return static_cast<std::int32_t>(u);
}

void poke_int(std::string& bytes, std::size_t at, std::int32_t v, ByteOrder o) {
    const auto raw = be_or_le(v, o);
    std::memcpy(bytes.data() + at, &raw, 4);
}

// The offset of the 80-byte string `text` (C binary).
std::size_t string_at(const std::string& bytes, const std::string& text, std::size_t from = 0) {
    std::string padded(80, '\0');
    std::memcpy(padded.data(), text.data(), text.size());
    const auto at = bytes.find(padded, from);
    EXPECT_NE(at, std::string::npos) << text;
    return at;
}

TEST(BadInput, EveryTruncationOfABinaryFileIsAFormatError) {
    for (const auto d : {Dialect::ensight6, Dialect::gold}) {
        for (const auto e : {Encoding::c_binary, Encoding::fortran_binary}) {
            const WriteOptions o{d, e, ByteOrder::big, IdMode::given, IdMode::given};
            const std::vector<Part> parts = {mixed_part(1, 0.0f), mixed_part(2, 1.0f)};
            const auto full_path = scratch("full.geo");
            write_geometry(full_path, parts, o, "full");
            const auto bytes = slurp(full_path);
            const auto full = read(full_path, d);
            const auto path = scratch("cut.geo");
            std::size_t shorter = 0;
            for (std::size_t len = 0; len < bytes.size(); ++len) {
                spit(path, bytes.substr(0, len));
                try {
                    const auto g = read_as(path, d, e);
                    // Only a cut exactly between two sections reads, and then as less.
                    std::size_t blocks = 0;
                    for (const auto& p : g.parts) {
                        blocks += p.blocks.size() + 1;
                    }
                    EXPECT_LT(blocks, 18u) << len;
                    ++shorter;
                } catch (const FormatError& err) {
                    EXPECT_THAT(err.what(), HasSubstr(path.string())) << len;
                    EXPECT_THAT(err.what(), HasSubstr(", byte ")) << len;
                }
            }
            // Gold parts may end after their coordinates: one boundary per block and part.
            EXPECT_LE(shorter, 18u);
            // Cuts inside arrays and strings always fail.
            for (const auto len :
                 {bytes.size() - 1, bytes.size() - 3, bytes.size() / 2 + 1, std::size_t{40}}) {
                spit(path, bytes.substr(0, len));
                EXPECT_THAT(error_of(path, d, e), HasSubstr(", byte ")) << len;
            }
        }
    }
}

TEST(BadInput, EveryTruncationOfAnAsciiFileIsAFormatErrorOrLess) {
    for (const auto d : {Dialect::ensight6, Dialect::gold}) {
        const WriteOptions o{d, Encoding::ascii, ByteOrder::little, IdMode::given, IdMode::given};
        const auto full_path = scratch("full.geo");
        write_geometry(full_path, std::vector<Part>{mixed_part(1, 0.0f)}, o, "full");
        const auto text = slurp(full_path);
        const auto path = scratch("cut.geo");
        for (std::size_t len = 0; len < text.size(); len += 3) {
            spit(path, text.substr(0, len));
            try {
                read(path, d);
            } catch (const FormatError& err) {
                EXPECT_THAT(err.what(), HasSubstr(path.string()));
                EXPECT_THAT(err.what(), HasSubstr(", line "));
            }
        }
        spit(path, text.substr(0, text.size() / 2));
        EXPECT_THAT(error_of(path, d), HasSubstr(", line "));
    }
}

struct Patched {
    fs::path path;
    std::string bytes;
};

Patched gold_binary(IdMode ids = IdMode::off) {
    const WriteOptions o{Dialect::gold, Encoding::c_binary, ByteOrder::little, ids, ids};
    Patched p{scratch("patched.geo"), {}};
    write_geometry(p.path, std::vector<Part>{mixed_part(1, 0.0f)}, o, "patched");
    p.bytes = slurp(p.path);
    return p;
}

TEST(BadInput, CountLargerThanTheFile) {
    auto p = gold_binary();
    const auto at = string_at(p.bytes, "coordinates") + 80;
    poke_int(p.bytes, at, 1'000'000'000, ByteOrder::little);
    spit(p.path, p.bytes);
    const auto msg = error_of(p.path, Dialect::gold);
    EXPECT_THAT(msg, HasSubstr(p.path.string()));
    EXPECT_THAT(msg, HasSubstr(fmt::format("byte {}", at)));
    EXPECT_THAT(msg, HasSubstr("node count of part 1 is 1000000000"));
}

TEST(BadInput, NegativeCount) {
    auto p = gold_binary();
    const auto at = string_at(p.bytes, "tria3") + 80;
    poke_int(p.bytes, at, -3, ByteOrder::little);
    spit(p.path, p.bytes);
    const auto msg = error_of(p.path, Dialect::gold);
    EXPECT_THAT(msg, HasSubstr(fmt::format("byte {}", at)));
    EXPECT_THAT(msg, HasSubstr("element count of tria3 of part 1 is negative"));
}

TEST(BadInput, ConnectivityToAMissingNode) {
    auto p = gold_binary();
    const auto at = string_at(p.bytes, "quad4") + 84 + 8;  // the third node of the quad
    poke_int(p.bytes, at, 18, ByteOrder::little);
    spit(p.path, p.bytes);
    const auto msg = error_of(p.path, Dialect::gold);
    EXPECT_THAT(msg, HasSubstr(fmt::format("byte {}", at)));
    EXPECT_THAT(msg, HasSubstr("refers to node 18, but part 1 has 17 nodes"));

    poke_int(p.bytes, at, 0, ByteOrder::little);
    spit(p.path, p.bytes);
    EXPECT_THAT(error_of(p.path, Dialect::gold), HasSubstr("refers to node 0"));
}

TEST(BadInput, UnknownElementKeywordBinary) {
    auto p = gold_binary();
    const auto at = string_at(p.bytes, "tetra4");
    p.bytes[at + 5] = '5';  // "tetra5"
    spit(p.path, p.bytes);
    const auto msg = error_of(p.path, Dialect::gold);
    EXPECT_THAT(msg, HasSubstr(fmt::format("byte {}", at)));
    EXPECT_THAT(msg, HasSubstr("expected an EnSight Gold element type, 'part' or 'END TIME STEP', "
                               "found 'tetra5'"));
}

TEST(BadInput, NsidedCountsNegativeOrTooLarge) {
    const auto head = std::string(
                          "x\ny\nnode id off\nelement id off\npart\n1\np\ncoordinates\n3\n"
                          "0\n1\n0\n0\n0\n1\n0\n0\n0\n") +
                      "nsided\n2\n3\n";
    const auto path = scratch("nsided.geo");
    spit(path, head + "-1\n1 2 3\n\n");
    auto msg = error_of(path, Dialect::gold);
    EXPECT_THAT(msg, HasSubstr("line 22"));
    EXPECT_THAT(msg, HasSubstr("count -1 is negative"));
    spit(path, head + "99999\n1 2 3\n1 2 3\n");
    msg = error_of(path, Dialect::gold);
    EXPECT_THAT(msg, HasSubstr("more than the rest of the file can hold"));
    // Polyhedron whose face counts run past the file.
    spit(path, head.substr(0, head.find("nsided")) + "nfaced\n1\n400000\n");
    EXPECT_THAT(error_of(path, Dialect::gold), HasSubstr("more than the rest of the file"));
    // A polygon line with fewer nodes than its count says.
    spit(path, head + "4\n1 2 3\n1 2 3\n\n\n\n\n\n");
    EXPECT_THAT(error_of(path, Dialect::gold), HasSubstr("line 24"));

    // Binary: counts that add up to more than what follows.
    auto p = gold_binary();
    const std::vector<Part> none;
    const auto at = string_at(p.bytes, "point");
    std::string poly = p.bytes.substr(0, at);
    std::string kw(80, '\0');
    std::memcpy(kw.data(), "nsided", 6);
    poly += kw;
    std::string ints(12, '\0');
    poke_int(ints, 0, 2, ByteOrder::little);
    poke_int(ints, 4, 3, ByteOrder::little);
    poke_int(ints, 8, 1'000'000, ByteOrder::little);
    poly += ints;
    poly += std::string(40, '\0');
    spit(p.path, poly);
    msg = error_of(p.path, Dialect::gold);
    EXPECT_THAT(msg, HasSubstr(fmt::format("byte {}", at + 88)));
    EXPECT_THAT(msg, HasSubstr("node counts of nsided of part 1 add up to more than"));
}

TEST(BadInput, UnknownElementKeywordAscii) {
    const WriteOptions o{Dialect::gold, Encoding::ascii, ByteOrder::little, IdMode::off,
                         IdMode::off};
    const auto path = scratch("ascii-bad.geo");
    write_geometry(path, std::vector<Part>{mixed_part(1, 0.0f)}, o, "bad");
    auto text = slurp(path);
    for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
             {"\ntetra4\n", "\ntetra\n"}, {"\ntetra4\n", "\ntetra44\n"}}) {
        auto t = text;
        const auto at = t.find(from);
        ASSERT_NE(at, std::string::npos);
        t.replace(at, from.size(), to);
        spit(path, t);
        const auto line =
            std::count(t.begin(), t.begin() + static_cast<std::ptrdiff_t>(at) + 1, '\n') + 1;
        const auto msg = error_of(path, Dialect::gold);
        EXPECT_THAT(msg, HasSubstr(path.string()));
        EXPECT_THAT(msg, HasSubstr(fmt::format(", line {}:", line)));
        EXPECT_THAT(msg, HasSubstr("expected an EnSight Gold element type"));
    }
}

TEST(BadInput, Es6IdNotListed) {
    const WriteOptions o{Dialect::ensight6, Encoding::ascii, ByteOrder::little, IdMode::given,
                         IdMode::off};
    const auto path = scratch("es6-bad.geo");
    write_geometry(path, std::vector<Part>{mixed_part(1, 0.0f)}, o, "bad");
    auto text = slurp(path);
    // The tria3's first row is nodes 0 1 5 → ids 1007 1014 1042.
    const auto at = text.find("    1007    1014    1042");
    ASSERT_NE(at, std::string::npos);
    text.replace(at, 8, "    1008");
    spit(path, text);
    const auto line =
        std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n') + 1;
    const auto msg = error_of(path, Dialect::ensight6);
    EXPECT_THAT(msg, HasSubstr(fmt::format("{}, line {}:", path.string(), line)));
    EXPECT_THAT(msg, HasSubstr("refers to node id 1008, which the coordinates list does not hold"));

    // The same in binary: the id is named with its byte offset.
    const WriteOptions ob{Dialect::ensight6, Encoding::c_binary, ByteOrder::big, IdMode::given,
                          IdMode::off};
    write_geometry(path, std::vector<Part>{mixed_part(1, 0.0f)}, ob, "bad");
    auto bytes = slurp(path);
    const auto conn = string_at(bytes, "tria3") + 84;
    poke_int(bytes, conn + 4, 999, ByteOrder::big);
    spit(path, bytes);
    const auto bmsg = error_of(path, Dialect::ensight6);
    EXPECT_THAT(bmsg, HasSubstr(fmt::format("byte {}", conn + 4)));
    EXPECT_THAT(bmsg, HasSubstr("node id 999"));
}

TEST(BadInput, AsciiCountBeyondTheFile) {
    const std::string text =
        "a\nb\nnode id off\nelement id off\ncoordinates\n  999999\n"
        " 1.00000e+00 2.00000e+00 3.00000e+00\n";
    const auto path = scratch("count.geo");
    spit(path, text);
    const auto msg = error_of(path, Dialect::ensight6);
    EXPECT_THAT(msg, HasSubstr(fmt::format("{}, line 6:", path.string())));
    EXPECT_THAT(msg, HasSubstr("node count is 999999"));
    spit(path, "a\nb\nnode id off\nelement id off\ncoordinates\n  -4\n");
    EXPECT_THAT(error_of(path, Dialect::ensight6), HasSubstr("node count is -4"));
}

TEST(BadInput, HeaderAndKeywordErrors) {
    const auto path = scratch("header.geo");
    spit(path, "a\nb\nnode id maybe\nelement id off\n");
    EXPECT_THAT(error_of(path, Dialect::gold),
                HasSubstr(", line 3: expected 'node id off|given|assign|ignore'"));
    spit(path,
         "a\nb\nnode id off\nelement id off\npart\n1\np\ncoordinates\n0\nhexa8\n1\n"
         "1 2 3 4 5 6 7 8\n");
    EXPECT_THAT(error_of(path, Dialect::gold),
                HasSubstr(", line 12: an element of hexa8 of part 1 refers to node 1, but part 1 "
                          "has 0 nodes"));
    spit(path, "a\nb\nnode id off\nelement id off\ncoordinates\n0\npart x\n");
    EXPECT_THAT(error_of(path, Dialect::ensight6), HasSubstr(", line 7: expected 'part <number>'"));
    spit(path, "BEGIN TIME STEP\na\nb\nnode id off\nelement id off\n");
    EXPECT_THAT(error_of(path, Dialect::gold), HasSubstr("'END TIME STEP' is missing"));
    spit(path, "a\nb\nnode id off\nelement id off\npart\n1\np\nblock bent\n");
    EXPECT_THAT(error_of(path, Dialect::gold),
                HasSubstr("unknown qualifier 'bent' in 'block bent'; structured parts are not "
                          "supported"));
    spit(path, "");
    EXPECT_THAT(error_of(path, Dialect::gold), HasSubstr(", line 1: the file ends"));
}

TEST(BadInput, DuplicateEs6NodeId) {
    const auto path = scratch("dup.geo");
    spit(path,
         "a\nb\nnode id given\nelement id off\ncoordinates\n2\n"
         "       5 1.00000e+00 2.00000e+00 3.00000e+00\n"
         "       5 1.00000e+00 2.00000e+00 3.00000e+00\n");
    EXPECT_THAT(error_of(path, Dialect::ensight6),
                HasSubstr(", line 8: node id 5 is listed twice"));
}

}  // namespace
}  // namespace granary::ensight
