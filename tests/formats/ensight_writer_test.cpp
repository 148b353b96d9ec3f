// Checks the bytes the EnSight writer produces against the layouts of ensight-format.md, read
// back with the independent ByteReader and plain line parsing.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "core/error.h"
#include "formats/ensight/case_file_writer.h"
#include "formats/ensight/geometry_writer.h"
#include "formats/ensight/variable_writer.h"
#include "tests/formats/byte_reader.h"
#include "tests/support/scratch.h"

namespace fs = std::filesystem;

namespace granary::ensight {
namespace {

using granary::testing::ByteReader;
using granary::testing::read_lines;

fs::path scratch(const std::string& name) {
    return granary::testing::scratch_path(name);
}

MeasuredParticles three_particles() {
    // Particle 2 has a negative x, so in ASCII it runs straight into its id (§6.3).
    return {{1, 2, 7}, {1e-3f, 2e-3f, 0.0f, -1.5e-3f, 2e-3f, 1e-3f, 0.0f, 0.0f, 5e-3f}};
}

// A part with two triangles over four nodes, ids far from positions so that a reader which
// confuses ids and positions fails.
Part two_triangles(int number) {
    Part p;
    p.number = number;
    p.name = "plate";
    p.x = {0.0f, 1.0f, 1.0f, 0.0f};
    p.y = {0.0f, 0.0f, 1.0f, 1.0f};
    p.z = {0.5f, 0.5f, 0.5f, -0.5f};
    p.node_ids = {101 * number, 102 * number, 103 * number, 104 * number};
    p.blocks.push_back({ElementType::tria3, {0, 1, 2, 0, 2, 3}, {11, 12}, {}, {}});
    return p;
}

struct BinaryVariant {
    Encoding encoding;
    ByteOrder order;
};

class MeasuredBinary : public ::testing::TestWithParam<BinaryVariant> {};

TEST_P(MeasuredBinary, IdsThenInterleavedCoordinates) {
    const auto v = GetParam();
    const WriteOptions o{Dialect::gold, v.encoding, v.order, IdMode::given, IdMode::given};
    const auto path = scratch("m.mgeo");
    const auto m = three_particles();
    write_measured_geometry(path, m, o, "particles at t=0.001");
    ByteReader r(path, v.order == ByteOrder::big, v.encoding == Encoding::fortran_binary);
    EXPECT_EQ(r.string80(), v.encoding == Encoding::fortran_binary ? "Fortran Binary" : "C Binary");
    EXPECT_EQ(r.string80(), "particles at t=0.001");
    EXPECT_EQ(r.string80(), "particle coordinates");
    ASSERT_EQ(r.int32(), 3);
    EXPECT_EQ(r.int32s(3), m.ids);
    EXPECT_EQ(r.float32s(9), m.xyz);
    EXPECT_TRUE(r.at_end());

    const auto var = scratch("m.velocity");
    write_measured_variable(var, m.xyz, 3, o, "velocity");
    ByteReader rv(var, v.order == ByteOrder::big, v.encoding == Encoding::fortran_binary);
    EXPECT_EQ(rv.string80(), "velocity");  // no "C Binary" line in variable files
    EXPECT_EQ(rv.float32s(9), m.xyz);
    EXPECT_TRUE(rv.at_end());
}

INSTANTIATE_TEST_SUITE_P(
    AllBinary, MeasuredBinary,
    ::testing::Values(BinaryVariant{Encoding::c_binary, ByteOrder::little},
                      BinaryVariant{Encoding::c_binary, ByteOrder::big},
                      BinaryVariant{Encoding::fortran_binary, ByteOrder::little},
                      BinaryVariant{Encoding::fortran_binary, ByteOrder::big}));

TEST(MeasuredAscii, FixedColumnsEightThenThreeTimesTwelve) {
    const WriteOptions o{Dialect::ensight6, Encoding::ascii, ByteOrder::little, IdMode::given,
                         IdMode::given};
    const auto path = scratch("m_ascii.mgeo");
    const auto m = three_particles();
    write_measured_geometry(path, m, o, "particles at t=0.001");
    const auto lines = read_lines(path);
    ASSERT_EQ(lines.size(), 6u);
    EXPECT_EQ(lines[1], "particle coordinates");
    EXPECT_EQ(lines[2], "       3");
    EXPECT_EQ(lines[4], "       2-1.50000e-03 2.00000e-03 1.00000e-03");
    for (std::size_t i = 0; i < 3; ++i) {
        const auto& line = lines[3 + i];
        ASSERT_EQ(line.size(), 44u);
        EXPECT_EQ(std::stoi(line.substr(0, 8)), m.ids[i]);
        for (std::size_t c = 0; c < 3; ++c) {
            EXPECT_FLOAT_EQ(std::stof(line.substr(8 + 12 * c, 12)), m.xyz[3 * i + c]);
        }
    }
    const auto var = scratch("m_ascii.velocity");
    write_measured_variable(var, m.xyz, 3, o, "velocity");
    const auto vlines = read_lines(var);
    ASSERT_EQ(vlines.size(), 3u);  // description, 6 values, 3 values
    EXPECT_EQ(vlines[1].size(), 72u);
    EXPECT_EQ(vlines[2].size(), 36u);
}

TEST(GeometryEnsight6Binary, GlobalInterleavedNodesAndConnectivityById) {
    const WriteOptions o{Dialect::ensight6, Encoding::c_binary, ByteOrder::big, IdMode::given,
                         IdMode::given};
    const auto path = scratch("e6.geo");
    const std::vector<Part> parts{two_triangles(1), two_triangles(2)};
    write_geometry(path, parts, o, "two plates");
    ByteReader r(path, true, false);
    EXPECT_EQ(r.string80(), "C Binary");
    EXPECT_EQ(r.string80(), "two plates");
    r.string80();
    EXPECT_EQ(r.string80(), "node id given");
    EXPECT_EQ(r.string80(), "element id given");
    EXPECT_EQ(r.string80(), "coordinates");
    ASSERT_EQ(r.int32(), 8);
    EXPECT_EQ(r.int32s(8), (std::vector<std::int32_t>{101, 102, 103, 104, 202, 204, 206, 208}));
    const auto xyz = r.float32s(24);
    EXPECT_EQ(xyz[3], 1.0f);    // node 2: x
    EXPECT_EQ(xyz[11], -0.5f);  // node 4: z
    for (const int number : {1, 2}) {
        EXPECT_EQ(r.string80(), "part " + std::to_string(number));
        EXPECT_EQ(r.string80(), "plate");
        EXPECT_EQ(r.string80(), "tria3");
        ASSERT_EQ(r.int32(), 2);
        EXPECT_EQ(r.int32s(2), (std::vector<std::int32_t>{11, 12}));
        const int k = number;
        EXPECT_EQ(r.int32s(6), (std::vector<std::int32_t>{101 * k, 102 * k, 103 * k, 101 * k,
                                                          103 * k, 104 * k}));
    }
    EXPECT_TRUE(r.at_end());
}

TEST(GeometryGoldFortran, PartsWithComponentBlocksAndLocalConnectivity) {
    const WriteOptions o{Dialect::gold, Encoding::fortran_binary, ByteOrder::little, IdMode::off,
                         IdMode::off};
    const auto path = scratch("gold.geo");
    const std::vector<Part> parts{two_triangles(3)};
    write_geometry(path, parts, o, "one plate");
    ByteReader r(path, false, true);
    EXPECT_EQ(r.string80(), "Fortran Binary");
    EXPECT_EQ(r.string80(), "one plate");
    r.string80();
    EXPECT_EQ(r.string80(), "node id off");
    EXPECT_EQ(r.string80(), "element id off");
    EXPECT_EQ(r.string80(), "part");
    EXPECT_EQ(r.int32(), 3);
    EXPECT_EQ(r.string80(), "plate");
    EXPECT_EQ(r.string80(), "coordinates");
    ASSERT_EQ(r.int32(), 4);
    EXPECT_EQ(r.float32s(4), parts[0].x);
    EXPECT_EQ(r.float32s(4), parts[0].y);
    EXPECT_EQ(r.float32s(4), parts[0].z);
    EXPECT_EQ(r.string80(), "tria3");
    ASSERT_EQ(r.int32(), 2);
    EXPECT_EQ(r.int32s(6), (std::vector<std::int32_t>{1, 2, 3, 1, 3, 4}));
    EXPECT_TRUE(r.at_end());
}

TEST(GeometryGoldAscii, TenColumnIntegersOneValuePerLine) {
    const WriteOptions o{Dialect::gold, Encoding::ascii, ByteOrder::little, IdMode::given,
                         IdMode::given};
    const auto path = scratch("gold_ascii.geo");
    const std::vector<Part> parts{two_triangles(1)};
    write_geometry(path, parts, o, "one plate");
    const auto l = read_lines(path);
    ASSERT_EQ(l.size(), 4u + 3u + 2u + 4u + 12u + 2u + 2u + 2u);
    EXPECT_EQ(l[4], "part");
    EXPECT_EQ(l[5], "         1");
    EXPECT_EQ(l[7], "coordinates");
    EXPECT_EQ(l[8], "         4");
    EXPECT_EQ(l[9], "       101");
    EXPECT_EQ(l[13], " 0.00000e+00");
    EXPECT_EQ(l[24], "-5.00000e-01");
    EXPECT_EQ(l[25], "tria3");
    EXPECT_EQ(l[26], "         2");
    EXPECT_EQ(l[27], "        11");
    EXPECT_EQ(l[29], "         1         2         3");
}

TEST(NodeVariable, GoldBlocksPerPartAndEnsight6OneInterleavedList) {
    const std::vector<Part> parts{two_triangles(1), two_triangles(2)};
    std::vector<std::vector<float>> values(2);
    for (std::size_t p = 0; p < 2; ++p) {
        for (int n = 0; n < 4; ++n) {
            for (int c = 0; c < 3; ++c) {
                values[p].push_back(static_cast<float>(100 * p + 10 * n + c));
            }
        }
    }
    const auto gold = scratch("gold.vel");
    write_node_variable(
        gold, parts, values, 3,
        {Dialect::gold, Encoding::c_binary, ByteOrder::little, IdMode::off, IdMode::off},
        "gas_velocity");
    ByteReader r(gold, false, false);
    EXPECT_EQ(r.string80(), "gas_velocity");
    for (int p = 0; p < 2; ++p) {
        EXPECT_EQ(r.string80(), "part");
        EXPECT_EQ(r.int32(), p + 1);
        EXPECT_EQ(r.string80(), "coordinates");
        for (int c = 0; c < 3; ++c) {
            const auto block = r.float32s(4);
            for (int n = 0; n < 4; ++n) {
                EXPECT_EQ(block[n], static_cast<float>(100 * p + 10 * n + c));
            }
        }
    }
    EXPECT_TRUE(r.at_end());

    const auto e6 = scratch("e6.vel");
    write_node_variable(
        e6, parts, values, 3,
        {Dialect::ensight6, Encoding::ascii, ByteOrder::little, IdMode::off, IdMode::off},
        "gas_velocity");
    const auto l = read_lines(e6);
    ASSERT_EQ(l.size(), 1u + 4u);                            // 24 values, six per line
    EXPECT_FLOAT_EQ(std::stof(l[3].substr(0, 12)), 100.0f);  // value 12: part 2, node 1, x
}

TEST(Writer, RefusesWhatWouldBeUnreadable) {
    const WriteOptions gold{};
    auto bad = two_triangles(1);
    bad.blocks[0].connectivity[4] = 9;
    EXPECT_THROW(write_geometry(scratch("bad.geo"), std::vector<Part>{bad}, gold, "x"), ValueError);
    auto no_ids = two_triangles(1);
    no_ids.node_ids.clear();
    EXPECT_THROW(validate_parts(std::vector<Part>{no_ids}, gold), ValueError);
    // EnSight 6 connectivity names ids across parts, so they must be unique over the model.
    const WriteOptions e6{Dialect::ensight6, Encoding::c_binary, ByteOrder::little, IdMode::given,
                          IdMode::given};
    auto twin = two_triangles(2);
    twin.node_ids = two_triangles(1).node_ids;
    EXPECT_THROW(validate_parts(std::vector<Part>{two_triangles(1), twin}, e6), ValueError);
    // An id that needs nine columns cannot be written in EnSight 6 ASCII's %8d.
    MeasuredParticles wide{{123456789}, {0.0f, 0.0f, 0.0f}};
    const WriteOptions ascii{Dialect::ensight6, Encoding::ascii, ByteOrder::little, IdMode::given,
                             IdMode::given};
    EXPECT_THROW(write_measured_geometry(scratch("wide.mgeo"), wide, ascii, "x"), ValueError);
    EXPECT_THROW(write_geometry(fs::path("/nonexistent-dir/x.geo"), std::vector<Part>{}, gold, "x"),
                 IoError);
}

TEST(CaseFile, NamesEveryFileAndListsTheTimes) {
    CaseFile c;
    c.dialect = Dialect::ensight6;
    c.model_file = "walls.geo";
    c.measured_file = "particles.*****.mgeo";
    c.variables = {{"scalar per measured node", "diameter", "particles.*****.diam"}};
    c.times = {0.0, 0.001, 0.002, 0.003, 0.004, 0.005};
    c.start_number = 0;
    c.increment = 10;
    const auto path = scratch("run.case");
    write_case_file(path, c);
    const auto l = read_lines(path);
    const std::vector<std::string> expected{"FORMAT",
                                            "type: ensight",
                                            "",
                                            "GEOMETRY",
                                            "model: walls.geo",
                                            "measured: 1 particles.*****.mgeo",
                                            "",
                                            "VARIABLE",
                                            "scalar per measured node: 1 diameter "
                                            "particles.*****.diam",
                                            "",
                                            "TIME",
                                            "time set: 1",
                                            "number of steps: 6",
                                            "filename start number: 0",
                                            "filename increment: 10",
                                            "time values:",
                                            "0 0.001 0.002 0.003 0.004",
                                            "0.005"};
    EXPECT_EQ(l, expected);
    EXPECT_EQ(step_file_name("particles.*****.mgeo", 20), "particles.00020.mgeo");
    EXPECT_EQ(step_file_name("data/***/U", 7), "data/007/U");
    EXPECT_THROW(step_file_name("p.**", 100), ValueError);
    c.variables[0].name = "two words";
    EXPECT_THROW(write_case_file(path, c), ValueError);
}

}  // namespace
}  // namespace granary::ensight
