// Reads measured geometry, measured variables and per-node / per-element variables: round trips
// through our writers in every dialect, encoding and byte order; hand-written files for what
// the writers do not produce (undef, partial, per-element sections, tensors); the real samples
// in shared/ensight-samples; and broken input, which must always give a FormatError that says
// where and what was expected.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "core/error.h"
#include "formats/ensight/binary_input.h"
#include "formats/ensight/file_bytes.h"
#include "formats/ensight/geometry_reader.h"
#include "formats/ensight/geometry_writer.h"
#include "formats/ensight/variable_reader.h"
#include "formats/ensight/variable_writer.h"
#include "tests/support/skip_policy.h"

namespace fs = std::filesystem;

namespace granary::ensight {
namespace {

// ---------------------------------------------------------------------------------------------
// Helpers

/// This process's scratch folder, removed when the test program exits.
const fs::path& scratch_root() {
    struct Root {
        fs::path path = fs::temp_directory_path() /
                        fmt::format("granary-variable-reader-{}", static_cast<long>(::getpid()));
        ~Root() {
            std::error_code ec;
            fs::remove_all(path, ec);
        }
    };
    static const Root root;
    return root.path;
}

/// A scratch file unique to this process and test (ctest runs tests in parallel).
fs::path scratch(const std::string& name) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string test = fmt::format("{}.{}", info->test_suite_name(), info->name());
    for (auto& c : test) {
        if (c == '/') {
            c = '_';
        }
    }
    const auto dir = scratch_root() / test;
    fs::create_directories(dir);
    return dir / name;
}

StepSource file_source(const fs::path& path, Encoding encoding,
                       std::optional<ByteOrder> order = std::nullopt) {
    return {FileBytes::open(path), 0, 1, encoding, order};
}

StepSource memory_source(const std::string& bytes, Encoding encoding,
                         std::optional<ByteOrder> order = std::nullopt,
                         const std::string& name = "hand.var") {
    return {FileBytes::from_memory(bytes, name), 0, 1, encoding, order};
}

std::string slurp(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// Runs `f`, expects a FormatError and returns its message.
template <typename F>
std::string format_error(F&& f) {
    try {
        f();
    } catch (const FormatError& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "expected a FormatError, got: " << e.what();
        return {};
    }
    ADD_FAILURE() << "expected a FormatError, nothing was thrown";
    return {};
}

/// ASCII values within %12.5e rounding; binary exactly.
void expect_values(const std::vector<float>& got, const std::vector<float>& want, bool exact,
                   const std::string& where) {
    ASSERT_EQ(got.size(), want.size()) << where;
    for (std::size_t i = 0; i < got.size(); ++i) {
        if (std::isnan(want[i])) {
            EXPECT_TRUE(std::isnan(got[i])) << where << " value " << i << " = " << got[i];
        } else if (exact) {
            EXPECT_EQ(got[i], want[i]) << where << " value " << i;
        } else {
            EXPECT_NEAR(got[i], want[i], 6e-6 * std::fabs(want[i]) + 1e-37)
                << where << " value " << i;
        }
    }
}

struct Variant {
    Dialect dialect;
    Encoding encoding;
    ByteOrder order;
};

std::string variant_name(const ::testing::TestParamInfo<Variant>& info) {
    const auto& v = info.param;
    const char* e = v.encoding == Encoding::ascii      ? "ascii"
                    : v.encoding == Encoding::c_binary ? "cbinary"
                                                       : "fbinary";
    return fmt::format("{}_{}_{}", v.dialect == Dialect::gold ? "gold" : "ens6", e,
                       v.order == ByteOrder::big ? "big" : "little");
}

std::vector<Variant> all_variants() {
    std::vector<Variant> out;
    for (const auto d : {Dialect::ensight6, Dialect::gold}) {
        out.push_back({d, Encoding::ascii, ByteOrder::little});
        for (const auto e : {Encoding::c_binary, Encoding::fortran_binary}) {
            for (const auto o : {ByteOrder::little, ByteOrder::big}) {
                out.push_back({d, e, o});
            }
        }
    }
    return out;
}

/// Builds a variable file by hand in any encoding: the same calls give the ASCII lines or the
/// binary items (80-byte strings, ints and arrays, each its own record in Fortran).
class HandFile {
  public:
    HandFile(Encoding encoding, ByteOrder order, bool six_per_line = false)
        : encoding_(encoding), order_(order), six_(six_per_line) {}

    HandFile& text(std::string_view s) {
        if (ascii()) {
            bytes_ += fmt::format("{}\n", s);
        } else {
            std::string b(80, '\0');
            std::memcpy(b.data(), s.data(), std::min<std::size_t>(s.size(), 80));
            record(b);
        }
        return *this;
    }
    HandFile& integer(std::int32_t v) {
        if (ascii()) {
            bytes_ += fmt::format("{:10d}\n", v);
        } else {
            record(word(static_cast<std::uint32_t>(v)));
        }
        return *this;
    }
    HandFile& ints(const std::vector<std::int32_t>& v) {
        if (ascii()) {
            for (const auto i : v) {
                bytes_ += fmt::format("{:10d}\n", i);
            }
        } else {
            std::string b;
            for (const auto i : v) {
                b += word(static_cast<std::uint32_t>(i));
            }
            record(b);
        }
        return *this;
    }
    HandFile& floats(const std::vector<float>& v) {
        if (ascii()) {
            for (std::size_t i = 0; i < v.size(); ++i) {
                bytes_ += fmt::format("{:12.5e}", v[i]);
                if (!six_ || i % 6 == 5 || i + 1 == v.size()) {
                    bytes_ += '\n';
                }
            }
        } else {
            std::string b;
            for (const auto f : v) {
                b += word(std::bit_cast<std::uint32_t>(f));
            }
            record(b);
        }
        return *this;
    }
    [[nodiscard]] const std::string& bytes() const { return bytes_; }
    [[nodiscard]] bool ascii() const { return encoding_ == Encoding::ascii; }

  private:
    std::string word(std::uint32_t v) const {
        if (order_ == ByteOrder::big) {
            v = __builtin_bswap32(v);
        }
        std::string b(4, '\0');
        std::memcpy(b.data(), &v, 4);
        return b;
    }
    void record(const std::string& payload) {
        const bool fortran = encoding_ == Encoding::fortran_binary;
        if (fortran) {
            bytes_ += word(static_cast<std::uint32_t>(payload.size()));
        }
        bytes_ += payload;
        if (fortran) {
            bytes_ += word(static_cast<std::uint32_t>(payload.size()));
        }
    }

    Encoding encoding_;
    ByteOrder order_;
    bool six_;
    std::string bytes_;
};

struct EncodingCase {
    Encoding encoding;
    ByteOrder order;
};

const std::vector<EncodingCase>& encodings() {
    static const std::vector<EncodingCase> all{{Encoding::ascii, ByteOrder::little},
                                               {Encoding::c_binary, ByteOrder::little},
                                               {Encoding::c_binary, ByteOrder::big},
                                               {Encoding::fortran_binary, ByteOrder::little},
                                               {Encoding::fortran_binary, ByteOrder::big}};
    return all;
}

std::string encoding_label(const EncodingCase& e) {
    return fmt::format("{} {}",
                       e.encoding == Encoding::ascii      ? "ascii"
                       : e.encoding == Encoding::c_binary ? "C binary"
                                                          : "Fortran binary",
                       e.order == ByteOrder::big ? "big" : "little");
}

const float kNaN = std::numeric_limits<float>::quiet_NaN();

// ---------------------------------------------------------------------------------------------
// Measured geometry and measured variables

MeasuredParticles sample_particles() {
    // Particle 2 has a negative x that runs into its id in ASCII (§6.3); ids are kept as
    // written: out of order, repeated, and one of 8 digits that fills %8d (its x is negative).
    MeasuredParticles m;
    m.ids = {1, 2, 7, 7, 12345678, 3};
    m.xyz = {1e-3f,    2e-3f,   0.0f,   -1.5e-3f, 2e-3f,   1e-3f,   0.0f,     0.0f,   5e-3f,
             1.0f / 3, -2.5e7f, 1e-30f, -7.25f,   1234.5f, -0.125f, 9.99999f, -1e30f, 3e-5f};
    return m;
}

class MeasuredRoundTrip : public ::testing::TestWithParam<Variant> {};

TEST_P(MeasuredRoundTrip, GeometryAndVariables) {
    const auto v = GetParam();
    const WriteOptions o{v.dialect, v.encoding, v.order, IdMode::given, IdMode::given};
    const bool exact = v.encoding != Encoding::ascii;
    const auto m = sample_particles();

    const auto geo = scratch("particles.mgeo");
    write_measured_geometry(geo, m, o, "particles at t=0.001");
    const auto g = read_measured_geometry(file_source(geo, v.encoding));
    EXPECT_EQ(g.description, "particles at t=0.001");
    EXPECT_EQ(g.particles.ids, m.ids);
    expect_values(g.particles.xyz, m.xyz, exact, "xyz");
    EXPECT_EQ(g.end_offset, fs::file_size(geo));
    if (v.encoding == Encoding::ascii) {
        EXPECT_FALSE(g.byte_order.has_value());
        EXPECT_EQ(g.end_line, 3 + m.count() + 1);
    } else {
        EXPECT_EQ(g.byte_order, v.order);
    }

    std::vector<float> scalar(m.count());
    std::vector<float> vector(3 * m.count());
    for (std::size_t i = 0; i < m.count(); ++i) {
        scalar[i] = -0.5f + static_cast<float>(i) / 7.0f;
        for (std::size_t c = 0; c < 3; ++c) {
            vector[3 * i + c] = m.xyz[3 * i + c] * 10.0f - static_cast<float>(c);
        }
    }
    const auto s_path = scratch("diameter.mvar");
    const auto v_path = scratch("velocity.mvar");
    write_measured_variable(s_path, scalar, 1, o, "diameter");
    write_measured_variable(v_path, vector, 3, o, "velocity");
    // As a caller would: the byte order learned from the measured geometry, and also none.
    for (const auto order : {g.byte_order, std::optional<ByteOrder>()}) {
        expect_values(read_measured_variable(file_source(s_path, v.encoding, order), m.count(), 1),
                      scalar, exact, "scalar");
        expect_values(read_measured_variable(file_source(v_path, v.encoding, order), m.count(), 3),
                      vector, exact, "vector");
    }
}

INSTANTIATE_TEST_SUITE_P(AllVariants, MeasuredRoundTrip, ::testing::ValuesIn(all_variants()),
                         variant_name);

TEST(MeasuredGeometry, ManualExampleWithTouchingFields) {
    // §6.3 verbatim, then the same particles in free format and with Fortran-style numbers.
    const std::string fixed =
        "particles at t=0.001\n"
        "particle coordinates\n"
        "       3\n"
        "       1 1.00000e-03 2.00000e-03 0.00000e+00\n"
        "       2-1.50000e-03 2.00000e-03 1.00000e-03\n"
        "       7 0.00000e+00 0.00000e+00 5.00000e-03\n";
    const std::string free_format =
        "free\r\nparticle coordinates\r\n3\r\n1 0.001 0.002 0\r\n2 -1.5e-3 2e-3 +1e-3\r\n"
        "7 0 0 5e-3\r\n";
    const std::string fortran =
        "fortran\n particle coordinates \n       3\n"
        "       1 0.10000E-02 0.20000E-02 0.00000E+00\n"
        "       2-0.15000E-02 0.20000E-02 0.10000E-02\n"
        "       7 0.00000E+00 0.00000E+00 0.50000E-02\n";
    for (const auto& text : {fixed, free_format, fortran}) {
        const auto g = read_measured_geometry(memory_source(text, Encoding::ascii));
        EXPECT_EQ(g.particles.ids, (std::vector<std::int32_t>{1, 2, 7}));
        expect_values(g.particles.xyz,
                      {1e-3f, 2e-3f, 0.0f, -1.5e-3f, 2e-3f, 1e-3f, 0.0f, 0.0f, 5e-3f}, false,
                      text.substr(0, 8));
    }
    // An id of 9 digits overflows %8d and runs into a negative x: cut from the right.
    const auto wide = read_measured_geometry(memory_source(
        "w\nparticle coordinates\n       1\n123456789-7.25000e+00 2.00000e-03-1.00000e+00\n",
        Encoding::ascii));
    EXPECT_EQ(wide.particles.ids, (std::vector<std::int32_t>{123456789}));
    expect_values(wide.particles.xyz, {-7.25f, 2e-3f, -1.0f}, false, "wide id");
    const std::string diameter = "diameter at t=0.001\n 1.00000e-03 1.20000e-03 9.00000e-04\n";
    expect_values(read_measured_variable(memory_source(diameter, Encoding::ascii), 3, 1),
                  {1e-3f, 1.2e-3f, 9e-4f}, false, "diameter");
}

TEST(MeasuredVariable, FortranNumberSpellings) {
    // D exponents and Ew.d's dropped E (3.300003+000, 0.12345+100 style), touching or not.
    const std::string text =
        "fortran\n 0.15000D+013.300003+000-0.25000-001\n"
        " 0.10000E+01  2.5d-1  -4.0\n";
    expect_values(read_measured_variable(memory_source(text, Encoding::ascii), 6, 1),
                  {1.5f, 3.300003f, -0.025f, 1.0f, 0.25f, -4.0f}, false, "fortran");
}

TEST(MeasuredGeometry, BinaryWithoutBannerAndEmptySteps) {
    for (const auto& e : encodings()) {
        if (e.encoding == Encoding::ascii) {
            continue;
        }
        HandFile f(e.encoding, e.order);
        f.text("no banner").text("particle coordinates").integer(2).ints({9, 4});
        f.floats({1, 2, 3, 4, 5, 6});
        const auto g = read_measured_geometry(memory_source(f.bytes(), e.encoding));
        EXPECT_EQ(g.particles.ids, (std::vector<std::int32_t>{9, 4})) << encoding_label(e);
        EXPECT_EQ(g.byte_order, e.order) << encoding_label(e);
        HandFile empty(e.encoding, e.order);
        empty.text("C Binary").text("none").text("particle coordinates").integer(0);
        empty.ints({}).floats({});  // empty records in Fortran, nothing in C
        EXPECT_EQ(
            read_measured_geometry(memory_source(empty.bytes(), e.encoding)).particles.count(), 0u);
        EXPECT_TRUE(
            read_measured_variable(
                memory_source(HandFile(e.encoding, e.order).text("nothing").floats({}).bytes(),
                              e.encoding),
                0, 3)
                .empty());
    }
    EXPECT_EQ(read_measured_geometry(
                  memory_source("none\nparticle coordinates\n       0\n", Encoding::ascii))
                  .particles.count(),
              0u);
}

TEST(MeasuredGeometry, SingleFileTransientSteps) {
    // Two steps with different particle counts in one file, as BEGIN/END TIME STEP blocks.
    MeasuredParticles a{{5, 6}, {1, 2, 3, 4, 5, 6}};
    MeasuredParticles b{{6, 9, 11}, {-1, -2, -3, -4, -5, -6, -7, -8, -9}};
    for (const auto& e : encodings()) {
        const WriteOptions o{Dialect::gold, e.encoding, e.order, IdMode::given, IdMode::given};
        const auto pa = scratch("a.mgeo");
        const auto pb = scratch("b.mgeo");
        write_measured_geometry(pa, a, o, "step a");
        write_measured_geometry(pb, b, o, "step b");
        std::string file;
        if (e.encoding == Encoding::ascii) {
            file = "BEGIN TIME STEP\n" + slurp(pa) + "END TIME STEP\nBEGIN TIME STEP\n" +
                   slurp(pb) + "END TIME STEP\n";
        } else {
            // One banner at the top, then the steps without theirs.
            HandFile begin(e.encoding, e.order);
            begin.text("BEGIN TIME STEP");
            HandFile end(e.encoding, e.order);
            end.text("END TIME STEP");
            const auto sa = slurp(pa);
            const auto sb = slurp(pb);
            const std::size_t banner = e.encoding == Encoding::fortran_binary ? 88 : 80;
            file = sa.substr(0, banner) + begin.bytes() + sa.substr(banner) + end.bytes() +
                   begin.bytes() + sb.substr(banner) + end.bytes();
        }
        const auto bytes = FileBytes::from_memory(file, "transient.mgeo");
        const auto g1 = read_measured_geometry({bytes, 0, 1, e.encoding, std::nullopt});
        EXPECT_EQ(g1.particles.ids, a.ids) << encoding_label(e);
        EXPECT_EQ(g1.description, "step a");
        const auto g2 =
            read_measured_geometry({bytes, g1.end_offset, g1.end_line, e.encoding, g1.byte_order});
        EXPECT_EQ(g2.description, "step b") << encoding_label(e);
        EXPECT_EQ(g2.particles.ids, b.ids) << encoding_label(e);
        expect_values(g2.particles.xyz, b.xyz, true, encoding_label(e));
        EXPECT_EQ(g2.end_offset, file.size());
        if (e.encoding == Encoding::ascii) {
            EXPECT_EQ(g2.end_line, 16u);
        }
    }
}

TEST(MeasuredVariable, BinaryBannerAndTimeStepMarkerAreSkipped) {
    for (const auto& e : encodings()) {
        if (e.encoding == Encoding::ascii) {
            continue;
        }
        HandFile f(e.encoding, e.order);
        f.text(e.encoding == Encoding::c_binary ? "C Binary" : "Fortran Binary")
            .text("BEGIN TIME STEP")
            .text("speed")
            .floats({1.5f, -2.0f, 3.25f})
            .text("END TIME STEP");
        expect_values(read_measured_variable(memory_source(f.bytes(), e.encoding), 3, 1),
                      {1.5f, -2.0f, 3.25f}, true, encoding_label(e));
    }
}

// ---------------------------------------------------------------------------------------------
// Per-node variables

/// Two parts (numbers 1 and 5) over 4 and 3 nodes, with element blocks tria3 + quad4 and
/// tria3 + quad4 + tria3; EnSight 6 source nodes 0..3 and 4..6.
std::vector<Part> model() {
    Part a;
    a.number = 1;
    a.name = "a";
    a.x = {0, 1, 1, 0};
    a.y = {0, 0, 1, 1};
    a.z = {0, 0, 0, 0};
    a.source_nodes = {0, 1, 2, 3};
    a.blocks.push_back({ElementType::tria3, {0, 1, 2, 0, 2, 3}, {}, {}, {}});
    a.blocks.push_back({ElementType::quad4, {0, 1, 2, 3}, {}, {}, {}});
    Part b;
    b.number = 5;
    b.name = "b";
    b.x = {0, 1, 0};
    b.y = {0, 0, 1};
    b.z = {1, 1, 1};
    b.source_nodes = {4, 5, 6};
    b.blocks.push_back({ElementType::tria3, {0, 1, 2}, {}, {}, {}});
    b.blocks.push_back({ElementType::quad4, {0, 1, 2, 0, 0, 1, 2, 1}, {}, {}, {}});
    b.blocks.push_back({ElementType::tria3, {0, 1, 2, 2, 1, 0}, {}, {}, {}});
    return {a, b};
}

/// A value that needs rounding in %12.5e and is negative for some nodes.
float node_value(std::size_t part, std::size_t node, std::size_t comp) {
    return (static_cast<float>(part * 100 + node * 10 + comp) - 40.0f) / 3.0f;
}

class NodeRoundTrip : public ::testing::TestWithParam<Variant> {};

TEST_P(NodeRoundTrip, ScalarAndVector) {
    const auto v = GetParam();
    const WriteOptions o{v.dialect, v.encoding, v.order, IdMode::off, IdMode::off};
    const auto parts = model();
    for (const int nc : {1, 3}) {
        std::vector<std::vector<float>> values(parts.size());
        for (std::size_t p = 0; p < parts.size(); ++p) {
            for (std::size_t n = 0; n < parts[p].node_count(); ++n) {
                for (std::size_t c = 0; c < static_cast<std::size_t>(nc); ++c) {
                    values[p].push_back(node_value(p, n, c));
                }
            }
        }
        const auto path = scratch(fmt::format("node{}.var", nc));
        write_node_variable(path, parts, values, nc, o, "node values");
        for (const auto order : {std::optional<ByteOrder>(v.order), std::optional<ByteOrder>()}) {
            if (order && v.encoding == Encoding::ascii) {
                continue;
            }
            const auto got =
                read_node_variable(file_source(path, v.encoding, order), v.dialect, parts, nc);
            ASSERT_EQ(got.size(), parts.size());
            for (std::size_t p = 0; p < parts.size(); ++p) {
                expect_values(got[p], values[p], v.encoding != Encoding::ascii,
                              fmt::format("part {} nc {}", p, nc));
            }
        }
    }
}

INSTANTIATE_TEST_SUITE_P(AllVariants, NodeRoundTrip, ::testing::ValuesIn(all_variants()),
                         variant_name);

TEST(NodeVariable, EnSight6FollowsSourceNodes) {
    // A global list of 9 nodes written as one part; the model uses nodes 8, 0, 3 and 5, 6
    // (1, 2, 4, 7 belong to no part), and then only 0 and 2 (the list is longer than needed).
    Part global;
    global.number = 1;
    global.x.assign(9, 0.0f);
    global.y = global.x;
    global.z = global.x;
    std::vector<float> scalar(9);
    std::vector<float> vector(27);
    for (std::size_t i = 0; i < 9; ++i) {
        scalar[i] = static_cast<float>(i) + 0.5f;
        for (std::size_t c = 0; c < 3; ++c) {
            vector[3 * i + c] = static_cast<float>(10 * i + c);
        }
    }
    Part a;
    a.number = 2;
    a.x.assign(3, 0.0f);
    a.y = a.x;
    a.z = a.x;
    a.source_nodes = {8, 0, 3};
    Part b = a;
    b.number = 3;
    b.x.resize(2);
    b.y.resize(2);
    b.z.resize(2);
    b.source_nodes = {5, 6};
    Part c = b;
    c.number = 4;
    c.source_nodes = {0, 2};
    for (const auto& e : encodings()) {
        const WriteOptions o{Dialect::ensight6, e.encoding, e.order, IdMode::off, IdMode::off};
        for (const int nc : {1, 3}) {
            const auto path = scratch("global.var");
            write_node_variable(path, std::vector<Part>{global}, {nc == 1 ? scalar : vector}, nc, o,
                                "global");
            const auto& list = nc == 1 ? scalar : vector;
            auto pick = [&](const std::vector<std::int32_t>& src) {
                std::vector<float> out;
                for (const auto s : src) {
                    for (int k = 0; k < nc; ++k) {
                        out.push_back(
                            list[static_cast<std::size_t>(s) * static_cast<std::size_t>(nc) +
                                 static_cast<std::size_t>(k)]);
                    }
                }
                return out;
            };
            const auto got = read_node_variable(file_source(path, e.encoding), Dialect::ensight6,
                                                std::vector<Part>{a, b}, nc);
            expect_values(got[0], pick(a.source_nodes), true, encoding_label(e));
            expect_values(got[1], pick(b.source_nodes), true, encoding_label(e));
            const auto short_list = read_node_variable(file_source(path, e.encoding),
                                                       Dialect::ensight6, std::vector<Part>{c}, nc);
            expect_values(short_list[0], pick(c.source_nodes), true, encoding_label(e));
        }
    }
}

/// Parts 1 (4 nodes), 2 (3 nodes), 3 and 4 (2 nodes each), without elements.
std::vector<Part> four_parts() {
    std::vector<Part> parts;
    for (const auto& [number, nodes] : {std::pair{1, 4}, {2, 3}, {3, 2}, {4, 2}}) {
        Part p;
        p.number = number;
        p.x.assign(static_cast<std::size_t>(nodes), 0.0f);
        p.y = p.x;
        p.z = p.x;
        parts.push_back(p);
    }
    return parts;
}

TEST(NodeVariable, GoldUndefPartialAndPartsLeftOut) {
    // Part 1 has an undef value, part 2 is partial (nodes 3 and 1), part 4 appears with no
    // section, part 3 is left out of the file.
    const auto parts = four_parts();
    for (const auto& e : encodings()) {
        for (const int nc : {1, 3}) {
            HandFile f(e.encoding, e.order);
            f.text("undef and partial").text("part").integer(1).text("coordinates undef");
            f.floats({1e37f});
            for (int c = 0; c < nc; ++c) {
                const auto k = static_cast<float>(c * 100);
                f.floats({k + 1, 1e37f, k + 3, k - 4});
            }
            f.text("part").integer(2).text("coordinates partial").integer(2).ints({3, 1});
            for (int c = 0; c < nc; ++c) {
                const auto k = static_cast<float>(c * 100);
                f.floats({k + 30, k + 10});
            }
            f.text("part").integer(4);
            const auto got =
                read_node_variable(memory_source(f.bytes(), e.encoding), Dialect::gold, parts, nc);
            ASSERT_EQ(got.size(), 4u);
            std::vector<float> p1;
            std::vector<float> p2(3 * static_cast<std::size_t>(nc), kNaN);
            for (int n = 0; n < 4; ++n) {
                for (int c = 0; c < nc; ++c) {
                    const auto k = static_cast<float>(c * 100);
                    const float v[] = {k + 1, kNaN, k + 3, k - 4};
                    p1.push_back(v[n]);
                }
            }
            for (int c = 0; c < nc; ++c) {
                const auto k = static_cast<float>(c * 100);
                p2[static_cast<std::size_t>(c)] = k + 10;
                p2[2 * static_cast<std::size_t>(nc) + static_cast<std::size_t>(c)] = k + 30;
            }
            const std::string where = fmt::format("{} nc {}", encoding_label(e), nc);
            expect_values(got[0], p1, true, where);
            expect_values(got[1], p2, true, where);
            expect_values(got[2], std::vector<float>(2 * static_cast<std::size_t>(nc), kNaN), true,
                          where);
            expect_values(got[3], std::vector<float>(2 * static_cast<std::size_t>(nc), kNaN), true,
                          where);
        }
    }
}

TEST(NodeVariable, SymmetricTensorGoldBlockedEnSight6Interleaved) {
    // Components 11 22 33 12 13 23: Gold holds one block per component, EnSight 6 holds six
    // values per node; both give the same interleaved result.
    const auto parts = four_parts();
    const std::vector<Part> one{parts[1]};  // 3 nodes
    std::vector<float> want;
    for (int n = 0; n < 3; ++n) {
        for (int c = 0; c < 6; ++c) {
            want.push_back(static_cast<float>(10 * n + c));
        }
    }
    for (const auto& e : encodings()) {
        HandFile gold(e.encoding, e.order);
        gold.text("tensor").text("part").integer(2).text("coordinates");
        for (int c = 0; c < 6; ++c) {
            gold.floats(
                {static_cast<float>(c), static_cast<float>(10 + c), static_cast<float>(20 + c)});
        }
        expect_values(
            read_node_variable(memory_source(gold.bytes(), e.encoding), Dialect::gold, one, 6)[0],
            want, true, encoding_label(e));
        HandFile es6(e.encoding, e.order, /*six_per_line=*/true);
        es6.text("tensor").floats(want);
        auto part = one[0];
        part.source_nodes = {0, 1, 2};
        expect_values(read_node_variable(memory_source(es6.bytes(), e.encoding), Dialect::ensight6,
                                         std::vector<Part>{part}, 6)[0],
                      want, true, encoding_label(e));
    }
}

TEST(NodeVariable, GoldStructuredBlockOfUnknownPartIsSkipped) {
    // Part 9 is a structured part the geometry reader did not decode: its block is skipped.
    const auto parts = four_parts();
    for (const auto& e : encodings()) {
        HandFile f(e.encoding, e.order);
        f.text("with a block").text("part").integer(9).text("block");
        f.floats({1, 2, 3, 4, 5, 6, 7, 8});
        f.text("part").integer(3).text("coordinates").floats({-1, -2});
        const auto got =
            read_node_variable(memory_source(f.bytes(), e.encoding), Dialect::gold, parts, 1);
        expect_values(got[2], {-1, -2}, true, encoding_label(e));
        EXPECT_TRUE(std::isnan(got[0][0]));
    }
}

TEST(ElementVariable, StructuredBlockOfUnknownPartIsSkipped) {
    const auto parts = model();
    for (const auto dialect : {Dialect::ensight6, Dialect::gold}) {
        for (const auto& e : encodings()) {
            HandFile f(e.encoding, e.order, dialect == Dialect::ensight6);
            f.text("with a block");
            if (dialect == Dialect::gold) {
                f.text("part").integer(3);
            } else {
                f.text("part 3");
            }
            f.text("block").floats({1, 2, 3, 4, 5, 6, 7});
            if (dialect == Dialect::gold) {
                f.text("part").integer(1);
            } else {
                f.text("part 1");
            }
            f.text("tria3").floats({-1, -2});
            const auto got =
                read_element_variable(memory_source(f.bytes(), e.encoding), dialect, parts, 1);
            expect_values(got[0], {-1, -2, kNaN}, true, encoding_label(e));
            EXPECT_TRUE(
                std::all_of(got[1].begin(), got[1].end(), [](float x) { return std::isnan(x); }));
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Per-element variables

float element_value(std::size_t part, std::size_t element, std::size_t comp) {
    return static_cast<float>(part * 1000 + element * 10 + comp) * 0.25f - 100.0f;
}

/// Writes the sections of the `model()` parts, leaving out part 1's quad4 when asked.
std::string element_file(Dialect dialect, const EncodingCase& e, int nc, bool omit_quad) {
    const auto parts = model();
    const bool gold = dialect == Dialect::gold;
    HandFile f(e.encoding, e.order, /*six_per_line=*/!gold);
    f.text("per element");
    for (std::size_t p = 0; p < parts.size(); ++p) {
        if (gold) {
            f.text("part").integer(parts[p].number);
        } else {
            f.text(fmt::format("part {}", parts[p].number));
        }
        std::size_t first = 0;
        for (const auto& b : parts[p].blocks) {
            const std::size_t n = b.element_count();
            if (!(omit_quad && p == 0 && b.type == ElementType::quad4)) {
                f.text(keyword(b.type));
                std::vector<float> values;
                if (gold) {
                    // One block (one Fortran record) per component.
                    for (std::size_t c = 0; c < static_cast<std::size_t>(nc); ++c) {
                        std::vector<float> block;
                        for (std::size_t i = 0; i < n; ++i) {
                            block.push_back(element_value(p, first + i, c));
                        }
                        f.floats(block);
                    }
                } else {
                    for (std::size_t i = 0; i < n; ++i) {
                        for (std::size_t c = 0; c < static_cast<std::size_t>(nc); ++c) {
                            values.push_back(element_value(p, first + i, c));
                        }
                    }
                    f.floats(values);
                }
            }
            first += n;
        }
    }
    return f.bytes();
}

TEST(ElementVariable, TwoPartsTwoTypesEveryDialectAndEncoding) {
    const auto parts = model();
    for (const auto dialect : {Dialect::ensight6, Dialect::gold}) {
        for (const auto& e : encodings()) {
            for (const int nc : {1, 3}) {
                for (const bool omit : {false, true}) {
                    const auto bytes = element_file(dialect, e, nc, omit);
                    const auto got =
                        read_element_variable(memory_source(bytes, e.encoding), dialect, parts, nc);
                    ASSERT_EQ(got.size(), 2u);
                    const std::vector<std::size_t> elements{3, 5};
                    for (std::size_t p = 0; p < 2; ++p) {
                        std::vector<float> want;
                        for (std::size_t i = 0; i < elements[p]; ++i) {
                            for (std::size_t c = 0; c < static_cast<std::size_t>(nc); ++c) {
                                // Part 1's quad4 is element 2 (after two triangles).
                                want.push_back(omit && p == 0 && i == 2 ? kNaN
                                                                        : element_value(p, i, c));
                            }
                        }
                        expect_values(got[p], want, true,
                                      fmt::format("{} {} nc {} omit {} part {}",
                                                  dialect == Dialect::gold ? "gold" : "ens6",
                                                  encoding_label(e), nc, omit, p));
                    }
                }
            }
        }
    }
}

TEST(ElementVariable, GoldUndefAndPartialSections) {
    const auto parts = model();
    for (const auto& e : encodings()) {
        HandFile f(e.encoding, e.order);
        f.text("undef partial").text("part").integer(5);
        f.text("tria3").floats({1});
        f.text("quad4 partial").integer(1).ints({2}).floats({7});
        f.text("tria3 undef").floats({-99}).floats({-99, 8});
        f.text("part").integer(1).text("quad4").floats({4});
        const auto got =
            read_element_variable(memory_source(f.bytes(), e.encoding), Dialect::gold, parts, 1);
        expect_values(got[1], {1, kNaN, 7, kNaN, 8}, true, encoding_label(e));
        expect_values(got[0], {kNaN, kNaN, 4}, true, encoding_label(e));
    }
}

// ---------------------------------------------------------------------------------------------
// Bad input

TEST(BadInput, MeasuredCountLargerThanTheFile) {
    const auto ascii_msg = format_error([] {
        read_measured_geometry(memory_source(
            "d\nparticle coordinates\n 1000000\n       1 1.00000e-03 2.00000e-03 0.00000e+00\n",
            Encoding::ascii, std::nullopt, "big.mgeo"));
    });
    EXPECT_NE(ascii_msg.find("big.mgeo, line 3"), std::string::npos) << ascii_msg;
    EXPECT_NE(ascii_msg.find("particle count is 1000000"), std::string::npos) << ascii_msg;

    HandFile f(Encoding::c_binary, ByteOrder::little);
    f.text("C Binary").text("d").text("particle coordinates").integer(1000000).ints({1});
    f.floats({0, 0, 0});
    const auto bin_msg = format_error([&] {
        read_measured_geometry(
            memory_source(f.bytes(), Encoding::c_binary, std::nullopt, "big.mgeo"));
    });
    EXPECT_NE(bin_msg.find("big.mgeo, byte 240"), std::string::npos) << bin_msg;
    EXPECT_NE(bin_msg.find("particle count is 1000000"), std::string::npos) << bin_msg;

    // A measured variable asked for more particles than the file holds.
    const auto var_msg = format_error([] {
        read_measured_variable(memory_source("d\n 1.00000e+00 2.00000e+00\n", Encoding::ascii,
                                             std::nullopt, "few.mvar"),
                               3, 1);
    });
    EXPECT_NE(var_msg.find("few.mvar, line 2"), std::string::npos) << var_msg;
    EXPECT_NE(var_msg.find("expected 3 values"), std::string::npos) << var_msg;
    EXPECT_NE(var_msg.find("found 2"), std::string::npos) << var_msg;
    HandFile v(Encoding::c_binary, ByteOrder::little);
    v.text("d").floats({1, 2, 3, 4, 5});
    const auto vbin = format_error([&] {
        read_measured_variable(
            memory_source(v.bytes(), Encoding::c_binary, std::nullopt, "few.mvar"), 2, 3);
    });
    EXPECT_NE(vbin.find("few.mvar, byte 80"), std::string::npos) << vbin;
    EXPECT_NE(vbin.find("expected 6 values"), std::string::npos) << vbin;
    EXPECT_NE(vbin.find("5 values found"), std::string::npos) << vbin;
}

TEST(BadInput, FewerValuesThanNodesOrElements) {
    const auto parts = model();
    // EnSight 6: 7 nodes, 5 values.
    const auto es6 = format_error([&] {
        read_node_variable(memory_source("d\n 1.0e+00 2.0e+00 3.0e+00\n 4.0e+00 5.0e+00\n",
                                         Encoding::ascii, std::nullopt, "short.var"),
                           Dialect::ensight6, parts, 1);
    });
    EXPECT_NE(es6.find("short.var, line 3"), std::string::npos) << es6;
    EXPECT_NE(es6.find("expected 7 values"), std::string::npos) << es6;
    EXPECT_NE(es6.find("found 5"), std::string::npos) << es6;
    // Gold: part 1 has 4 nodes but 3 values come before the next part.
    HandFile g(Encoding::ascii, ByteOrder::little);
    g.text("d").text("part").integer(1).text("coordinates").floats({1, 2, 3});
    g.text("part").integer(5).text("coordinates").floats({1, 2, 3});
    const auto gold = format_error([&] {
        read_node_variable(memory_source(g.bytes(), Encoding::ascii, std::nullopt, "short.var"),
                           Dialect::gold, parts, 1);
    });
    EXPECT_NE(gold.find("short.var, line 8"), std::string::npos) << gold;
    EXPECT_NE(gold.find("expected 4 values of part 1's 4 nodes, found 3 and then 'part'"),
              std::string::npos)
        << gold;
    // Gold binary: the file ends inside part 5's values.
    HandFile b(Encoding::c_binary, ByteOrder::big);
    b.text("d").text("part").integer(5).text("coordinates").floats({1, 2});
    const auto bin = format_error([&] {
        read_node_variable(memory_source(b.bytes(), Encoding::c_binary, std::nullopt, "s.var"),
                           Dialect::gold, parts, 1);
    });
    EXPECT_NE(bin.find("s.var, byte 244"), std::string::npos) << bin;
    EXPECT_NE(bin.find("expected 3 values of part 5's 3 nodes (12 bytes), but only 8 bytes are "
                       "left: 2 values found"),
              std::string::npos)
        << bin;
    // Per element, EnSight 6: part 1's tria3 has 2 elements, 1 value given.
    const auto el = format_error([&] {
        read_element_variable(memory_source("d\npart 1\ntria3\n 1.00000e+00\nquad4\n",
                                            Encoding::ascii, std::nullopt, "e.var"),
                              Dialect::ensight6, parts, 1);
    });
    EXPECT_NE(el.find("e.var, line 5"), std::string::npos) << el;
    EXPECT_NE(el.find("expected 2 values of part 1's 2 tria3 elements, found 1"), std::string::npos)
        << el;
}

TEST(BadInput, UnknownPartsTypesAndValues) {
    const auto parts = model();
    struct Case {
        Dialect dialect;
        bool element;
        std::string text;
        std::string expect;
    };
    const std::vector<Case> cases{
        {Dialect::gold, false, "d\npart\n         9\ncoordinates\n 1.0\n",
         "bad.var, line 4: part 9 is not in the geometry (parts: 1, 5)"},
        {Dialect::ensight6, true, "d\npart 9\ntria3\n 1.0\n",
         "bad.var, line 3: part 9 is not in the geometry"},
        {Dialect::ensight6, true, "d\npart 1\nhexa8\n 1.0\n",
         "bad.var, line 3: part 1 has no hexa8 elements in the geometry"},
        {Dialect::gold, true, "d\npart\n         5\nquad4\n1.0\n2.0\nquad4\n1.0\n2.0\n",
         "bad.var, line 7: part 5 has 1 quad4 block in the geometry, and the file has more quad4 "
         "sections"},
        {Dialect::gold, true, "d\npart\n         1\ntria7\n 1.0\n",
         "bad.var, line 4: expected an element type for part 1, found 'tria7'"},
        {Dialect::gold, false, "d\npart\n         1\ncoordinates\n1.0\n2.0\nabc\n4.0\n",
         "bad.var, line 7: expected 4 values of part 1's 4 nodes, found 2 and then 'abc'"},
        {Dialect::gold, false, "d\npart\n         1\ncoordinates partial\n        -1\n",
         "bad.var, line 5: the partial count of part 1's 4 nodes is -1, outside"},
        {Dialect::gold, false, "d\npart\n         1\ncoordinates partial\n         5\n",
         "the partial count of part 1's 4 nodes is 5, more than the 4 there are"},
        {Dialect::gold, false,
         "d\npart\n         1\ncoordinates partial\n         1\n         7\n 1.0\n",
         "bad.var, line 6: partial index 7 of part 1's 4 nodes is outside 1 .. 4"},
        {Dialect::gold, false, "d\npart\n         1\ncoordinates sometimes\n",
         "unknown qualifier 'sometimes'"},
        {Dialect::gold, false, "d\nnot a part\n", "bad.var, line 2: expected 'part'"},
        {Dialect::gold, false, "d\npart\n         1\nblock\n",
         "part 1 is unstructured in the geometry"},
        {Dialect::ensight6, true, "d\npart x\n", "expected 'part <number>', found 'part x'"},
        {Dialect::ensight6, true, "d\npart 1\ntria3 undef\n", "EnSight 6 has no undef"},
    };
    for (const auto& c : cases) {
        const auto msg = format_error([&] {
            const auto s = memory_source(c.text, Encoding::ascii, std::nullopt, "bad.var");
            if (c.element) {
                read_element_variable(s, c.dialect, parts, 1);
            } else {
                read_node_variable(s, c.dialect, parts, 1);
            }
        });
        EXPECT_NE(msg.find(c.expect), std::string::npos) << msg << "\n  wanted: " << c.expect;
    }
    // Binary: a negative partial count, and a part number not in the geometry.
    HandFile b(Encoding::c_binary, ByteOrder::little);
    b.text("d").text("part").integer(1).text("coordinates partial").integer(-1);
    auto msg = format_error([&] {
        read_node_variable(memory_source(b.bytes(), Encoding::c_binary, std::nullopt, "neg.var"),
                           Dialect::gold, parts, 1);
    });
    EXPECT_NE(msg.find("neg.var, byte 244: the partial count of part 1's 4 nodes is negative"),
              std::string::npos)
        << msg;
    HandFile u(Encoding::c_binary, ByteOrder::big);
    u.text("d").text("part").integer(3).text("coordinates").floats({1, 2});
    msg = format_error([&] {
        read_node_variable(memory_source(u.bytes(), Encoding::c_binary, std::nullopt, "u.var"),
                           Dialect::gold, parts, 1);
    });
    EXPECT_NE(msg.find("u.var, byte 244: part 3 is not in the geometry"), std::string::npos) << msg;
    EXPECT_THROW(read_node_variable(memory_source("d\n", Encoding::ascii), Dialect::gold, parts, 2),
                 ValueError);
}

/// Every cut of `bytes` either reads (a cut at a section boundary can leave a valid file) or
/// throws a FormatError naming the file and where; the cuts in `must_fail` must throw.
template <typename Read>
void check_cuts(const std::string& bytes, Encoding encoding,
                const std::vector<std::size_t>& must_fail, Read read, const std::string& label) {
    const std::string where = encoding == Encoding::ascii ? ", line " : ", byte ";
    for (std::size_t cut = 0; cut < bytes.size(); ++cut) {
        const auto source = memory_source(bytes.substr(0, cut), encoding, std::nullopt, "cut.file");
        const bool required = std::find(must_fail.begin(), must_fail.end(), cut) != must_fail.end();
        try {
            read(source);
            EXPECT_FALSE(required) << label << ": the cut at " << cut << " was read";
        } catch (const FormatError& e) {
            const std::string msg = e.what();
            EXPECT_EQ(msg.rfind("cut.file" + where, 0), 0u) << label << ": " << msg;
            EXPECT_TRUE(msg.find("expected") != std::string::npos ||
                        msg.find("outside") != std::string::npos ||
                        msg.find("bytes follow") != std::string::npos)
                << label << ": " << msg;
        } catch (const std::exception& e) {
            ADD_FAILURE() << label << " cut " << cut << ": not a FormatError: " << e.what();
        }
    }
}

TEST(BadInput, TruncatedFilesAtEveryCut) {
    const auto m = sample_particles();
    const auto parts = model();
    for (const auto& e : encodings()) {
        const WriteOptions o{Dialect::gold, e.encoding, e.order, IdMode::given, IdMode::given};
        const auto label = encoding_label(e);
        const auto geo = scratch("m.mgeo");
        write_measured_geometry(geo, m, o, "particles");
        const auto gbytes = slurp(geo);
        // Binary: every proper prefix fails. ASCII: cuts inside the header and the first lines.
        std::vector<std::size_t> geo_cuts;
        if (e.encoding == Encoding::ascii) {
            geo_cuts = {0, 5, 12, 25, 33, 40, 60, 80, 100};
        } else {
            for (std::size_t i = 0; i < gbytes.size(); ++i) {
                geo_cuts.push_back(i);
            }
        }
        check_cuts(
            gbytes, e.encoding, geo_cuts, [](const StepSource& s) { read_measured_geometry(s); },
            label + " measured geometry");

        std::vector<float> vec(3 * m.count(), 0.5f);
        const auto var = scratch("m.mvar");
        write_measured_variable(var, vec, 3, o, "velocity");
        const auto vbytes = slurp(var);
        std::vector<std::size_t> var_cuts;
        for (std::size_t i = 0; i + (e.encoding == Encoding::ascii ? 14 : 0) < vbytes.size(); ++i) {
            var_cuts.push_back(i);
        }
        check_cuts(
            vbytes, e.encoding, var_cuts,
            [&](const StepSource& s) { read_measured_variable(s, m.count(), 3); },
            label + " measured variable");

        for (const auto dialect : {Dialect::ensight6, Dialect::gold}) {
            const auto ebytes = element_file(dialect, e, 3, false);
            // Cuts inside the first part's values always fail.
            const std::size_t start = e.encoding == Encoding::ascii ? 30 : 260;
            check_cuts(
                ebytes, e.encoding, {0, start, start + 7, start + 20},
                [&](const StepSource& s) { read_element_variable(s, dialect, parts, 3); },
                label + " element variable");
            std::vector<std::vector<float>> values(parts.size());
            for (std::size_t p = 0; p < parts.size(); ++p) {
                values[p].assign(3 * parts[p].node_count(), -1.25f);
            }
            const auto nvar = scratch("n.var");
            write_node_variable(nvar, parts, values, 3,
                                {dialect, e.encoding, e.order, IdMode::off, IdMode::off}, "n");
            check_cuts(
                slurp(nvar), e.encoding, {0, start, start + 9},
                [&](const StepSource& s) { read_node_variable(s, dialect, parts, 3); },
                label + " node variable");
        }
    }
}

TEST(BadInput, RandomCorruptionNeverCrashes) {
    // Flip bytes of valid files; whatever comes out must be a value or a granary::Error.
    const auto parts = model();
    std::mt19937 rng(1234);
    std::size_t errors = 0;
    for (const auto& e : encodings()) {
        std::vector<std::string> files{element_file(Dialect::gold, e, 3, false),
                                       element_file(Dialect::ensight6, e, 1, true)};
        const auto geo = scratch("c.mgeo");
        write_measured_geometry(geo, sample_particles(),
                                {Dialect::gold, e.encoding, e.order, IdMode::given, IdMode::given},
                                "c");
        files.push_back(slurp(geo));
        for (const auto& original : files) {
            for (int round = 0; round < 150; ++round) {
                auto bytes = original;
                const int flips = 1 + static_cast<int>(rng() % 4);
                for (int k = 0; k < flips; ++k) {
                    bytes[rng() % bytes.size()] = static_cast<char>(rng() % 256);
                }
                const auto s = memory_source(bytes, e.encoding);
                for (int what = 0; what < 6; ++what) {
                    try {
                        switch (what) {
                            case 0:
                                (void)read_measured_geometry(s);
                                break;
                            case 1:
                                (void)read_measured_variable(s, 6, 3);
                                break;
                            case 2:
                                (void)read_node_variable(s, Dialect::gold, parts, 3);
                                break;
                            case 3:
                                (void)read_node_variable(s, Dialect::ensight6, parts, 1);
                                break;
                            case 4:
                                (void)read_element_variable(s, Dialect::gold, parts, 3);
                                break;
                            default:
                                (void)read_element_variable(s, Dialect::ensight6, parts, 1);
                        }
                    } catch (const Error&) {
                        ++errors;
                    }
                }
            }
        }
    }
    EXPECT_GT(errors, 0u);
}

// ---------------------------------------------------------------------------------------------
// The real samples (shared/ensight-samples/README.md)

fs::path samples_dir() {
    return fs::path(GRANARY_SAMPLES_DIR);
}

#define REQUIRE_SAMPLES()                                                                 \
    do {                                                                                  \
        if (!fs::is_directory(samples_dir())) {                                           \
            GRANARY_SKIP_UNLESS_REQUIRED("the samples folder " + samples_dir().string() + \
                                         " is absent");                                   \
        }                                                                                 \
    } while (false)

/// Where each step of a file starts: offset 0 for a file without BEGIN TIME STEP, else the
/// first step at 0 (so that a leading banner is skipped too) and the others at their marker.
std::vector<std::pair<std::size_t, std::size_t>> step_starts(const FileBytes& file) {
    std::vector<std::pair<std::size_t, std::size_t>> out{{0, 1}};
    const auto text = file.view();
    std::size_t at = text.find("BEGIN TIME STEP");
    if (at == std::string_view::npos) {
        return out;
    }
    while ((at = text.find("BEGIN TIME STEP", at + 1)) != std::string_view::npos) {
        const auto line = static_cast<std::size_t>(
            std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
        out.emplace_back(at, line + 1);
    }
    return out;
}

/// One step of a sample: geometry and a source for its variable files.
struct SampleStep {
    Geometry geometry;
    Encoding encoding = Encoding::ascii;
    Dialect dialect = Dialect::gold;
    std::size_t step = 0;

    StepSource source(const std::string& relative, bool hint = true) const {
        const auto file = FileBytes::open(samples_dir() / relative);
        const auto starts = step_starts(*file);
        const auto [offset, line] = starts.size() == 1 ? starts[0] : starts.at(step);
        return {file, offset, line, encoding, hint ? geometry.byte_order : std::nullopt};
    }
    std::vector<std::vector<float>> node(const std::string& relative, int nc,
                                         bool hint = true) const {
        return read_node_variable(source(relative, hint), dialect, geometry.parts, nc);
    }
    std::vector<std::vector<float>> element(const std::string& relative, int nc,
                                            bool hint = true) const {
        return read_element_variable(source(relative, hint), dialect, geometry.parts, nc);
    }
};

SampleStep open_sample(const std::string& geo, Dialect dialect, std::size_t step = 0) {
    const auto file = FileBytes::open(samples_dir() / geo);
    const auto sniffed = sniff_encoding(*file);
    const auto starts = step_starts(*file);
    const auto [offset, line] = starts.size() == 1 ? starts[0] : starts.at(step);
    SampleStep s;
    s.geometry = read_geometry({file, offset, line, sniffed.encoding, sniffed.byte_order}, dialect);
    s.encoding = sniffed.encoding;
    s.dialect = dialect;
    s.step = step;
    return s;
}

std::size_t total_size(const std::vector<std::vector<float>>& v) {
    std::size_t n = 0;
    for (const auto& p : v) {
        n += p.size();
    }
    return n;
}

std::size_t nan_count(const std::vector<float>& v) {
    return static_cast<std::size_t>(
        std::count_if(v.begin(), v.end(), [](float x) { return std::isnan(x); }));
}

/// An EnSight 6 ASCII value list parsed on its own: every 12 columns after the first line.
std::vector<float> fixed_column_values(const fs::path& path) {
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);
    std::vector<float> out;
    while (std::getline(in, line)) {
        for (std::size_t i = 0; i + 12 <= line.size(); i += 12) {
            out.push_back(std::strtof(line.substr(i, 12).c_str(), nullptr));
        }
    }
    return out;
}

TEST(Samples, TinyEnsight6PerNodeFollowsTheGlobalList) {
    REQUIRE_SAMPLES();
    const auto s = open_sample("covise-tiny-ens6/TINY.GEO", Dialect::ensight6);
    ASSERT_EQ(s.geometry.parts.size(), 2u);
    for (const auto& [name, nc] : std::vector<std::pair<std::string, int>>{{"P", 1},
                                                                           {"TE", 1},
                                                                           {"ED", 1},
                                                                           {"VIS", 1},
                                                                           {"T", 1},
                                                                           {"DENS", 1},
                                                                           {"LAMV", 1},
                                                                           {"CP", 1},
                                                                           {"COND", 1},
                                                                           {"SVEL", 3}}) {
        const auto rel = "covise-tiny-ens6/TINY00001." + name;
        const auto list = fixed_column_values(samples_dir() / rel);
        ASSERT_EQ(list.size(), 11118u * static_cast<std::size_t>(nc)) << name;
        const auto got = s.node(rel, nc);
        for (std::size_t p = 0; p < 2; ++p) {
            const auto& part = s.geometry.parts[p];
            ASSERT_EQ(got[p].size(), part.node_count() * static_cast<std::size_t>(nc));
            for (std::size_t j = 0; j < part.node_count(); ++j) {
                for (std::size_t c = 0; c < static_cast<std::size_t>(nc); ++c) {
                    ASSERT_EQ(got[p][j * nc + c],
                              list[static_cast<std::size_t>(part.source_nodes[j]) * nc + c])
                        << name << " part " << p << " node " << j;
                }
            }
        }
    }
}

struct BlowVariant {
    std::string geo;
    Dialect dialect;
    std::string prefix;
    bool per_step_files;
};

struct BlowStep {
    SampleStep sample;
    /// pd_thickness, pd_displacement, cd_thickness, cd_displacement.
    std::vector<std::vector<float>> values;
};

const std::vector<std::tuple<std::string, bool, int>>& blow_variables() {
    static const std::vector<std::tuple<std::string, bool, int>> vars{
        {"pd_thickness", true, 1},
        {"pd_displacement", true, 3},
        {"cd_thickness", false, 1},
        {"cd_displacement", false, 3}};
    return vars;
}

BlowStep read_blow(const BlowVariant& v, std::size_t step) {
    const std::string suffix = v.per_step_files ? fmt::format("{:03d}", step) : "";
    BlowStep out{
        open_sample("vtkdata-blow/" + v.geo + suffix, v.dialect, v.per_step_files ? 0 : step), {}};
    const auto& s = out.sample;
    EXPECT_EQ(s.geometry.parts.size(), 1u) << v.geo;
    for (const auto& [name, per_node, nc] : blow_variables()) {
        const auto rel = fmt::format("vtkdata-blow/{}{}{}", v.prefix, name, suffix);
        const auto got = per_node ? s.node(rel, nc) : s.element(rel, nc);
        EXPECT_EQ(got.size(), 1u) << rel;
        EXPECT_EQ(nan_count(got[0]), 0u) << rel;
        EXPECT_EQ(got[0].size(), static_cast<std::size_t>(nc) *
                                     (per_node ? s.geometry.parts[0].node_count() : 1057u))
            << rel;
        if (s.encoding != Encoding::ascii) {
            // Without the geometry's byte order the reader finds it from the data.
            EXPECT_EQ((per_node ? s.node(rel, nc, false) : s.element(rel, nc, false)), got) << rel;
        }
        out.values.push_back(got[0]);
    }
    return out;
}

TEST(Samples, BlowSevenVariantsAgree) {
    // Gold parts hold all 687 nodes; EnSight 6 parts the 686 the elements use, at
    // source_nodes in the same global order. blow5 (static) equals step 0. All are compared
    // with blow2_bin.
    REQUIRE_SAMPLES();
    const std::vector<BlowVariant> variants{
        {"blow1_ascii.geo", Dialect::gold, "blow1_ascii_", false},
        {"blow1_bin.geo", Dialect::gold, "blow1_bin_", false},
        {"blow2_ascii.geo", Dialect::gold, "blow2_ascii_", true},
        {"blow3_bin.geo", Dialect::ensight6, "blow3_bin_", false},
        {"blow4_bin.geo", Dialect::ensight6, "blow4_bin_", true},
        {"blow5_ascii.geo", Dialect::ensight6, "blow5_ascii_", false},
    };
    for (std::size_t step = 0; step < 2; ++step) {
        const auto reference =
            read_blow({"blow2_bin.geo", Dialect::gold, "blow2_bin_", true}, step);
        ASSERT_EQ(reference.sample.geometry.parts.at(0).node_count(), 687u);
        for (const auto& v : variants) {
            if (v.prefix == "blow5_ascii_" && step > 0) {
                continue;
            }
            const auto mine = read_blow(v, step);
            const auto& part = mine.sample.geometry.parts.at(0);
            for (std::size_t k = 0; k < blow_variables().size(); ++k) {
                const auto& [name, per_node, nc] = blow_variables()[k];
                auto want = reference.values[k];
                if (per_node && v.dialect == Dialect::ensight6) {
                    ASSERT_EQ(part.source_nodes.size(), 686u);
                    std::vector<float> mapped;
                    for (const auto src : part.source_nodes) {
                        for (int c = 0; c < nc; ++c) {
                            mapped.push_back(
                                want[static_cast<std::size_t>(src) * static_cast<std::size_t>(nc) +
                                     static_cast<std::size_t>(c)]);
                        }
                    }
                    want = mapped;
                }
                expect_values(mine.values[k], want, mine.sample.encoding != Encoding::ascii,
                              fmt::format("{}{} step {}", v.prefix, name, step));
            }
        }
    }
}

TEST(Samples, LShapeElevenStepsAfterABinaryBanner) {
    REQUIRE_SAMPLES();
    auto s = open_sample("vtkdata-misc/LShape_geometry.geo", Dialect::gold);
    ASSERT_EQ(s.geometry.parts.size(), 5u);
    const auto file = FileBytes::open(samples_dir() / "vtkdata-misc/LShape_displacement.var");
    const auto starts = step_starts(*file);
    ASSERT_EQ(starts.size(), 11u);
    std::vector<float> first;
    for (std::size_t step = 0; step < 11; ++step) {
        s.step = step;
        const auto got = s.node("vtkdata-misc/LShape_displacement.var", 3);
        ASSERT_EQ(got[0].size(), 48u);
        EXPECT_EQ(nan_count(got[0]), 0u);
        for (std::size_t p = 1; p < 5; ++p) {
            // The node-set parts are left out of the file.
            EXPECT_EQ(nan_count(got[p]), got[p].size()) << "part " << p + 1;
        }
        // Independently: after BEGIN TIME STEP, description, part, its number, coordinates,
        // 16 x values, then y, then z (little-endian floats).
        const std::size_t values = (step == 0 ? 80 : 0) + starts[step].first + 4 * 80 + 4;
        for (std::size_t j = 0; j < 16; ++j) {
            for (std::size_t c = 0; c < 3; ++c) {
                float f = 0;
                std::memcpy(&f, file->data() + values + 4 * (c * 16 + j), 4);
                ASSERT_EQ(got[0][3 * j + c], f) << "step " << step;
            }
        }
        if (step == 0) {
            first = got[0];
        } else if (step == 10) {
            EXPECT_NE(got[0], first);
        }
    }
}

TEST(Samples, GuardRailCrashFifteenParts) {
    REQUIRE_SAMPLES();
    const auto s = open_sample("pyensight-guard-rail/crash.geo", Dialect::gold);
    ASSERT_EQ(s.geometry.parts.size(), 15u);
    for (const auto step : {"0000", "0020"}) {
        for (const auto& [name, nc] :
             std::vector<std::pair<std::string, int>>{{"plastic", 1}, {"displacement", 3}}) {
            const auto rel = fmt::format("pyensight-guard-rail/crash.{}{}", name, step);
            const auto got = s.node(rel, nc);
            EXPECT_EQ(total_size(got), 8178u * static_cast<std::size_t>(nc)) << rel;
            // Independently: the Gold per-node layout walked with the test's own offsets.
            const auto file = FileBytes::open(samples_dir() / rel);
            std::size_t at = 80;
            for (std::size_t p = 0; p < 15; ++p) {
                std::int32_t number = 0;
                std::memcpy(&number, file->data() + at + 80, 4);
                ASSERT_EQ(number, s.geometry.parts[p].number);
                at += 80 + 4 + 80;
                const std::size_t nn = s.geometry.parts[p].node_count();
                for (std::size_t c = 0; c < static_cast<std::size_t>(nc); ++c) {
                    for (std::size_t j = 0; j < nn; ++j) {
                        float f = 0;
                        std::memcpy(&f, file->data() + at + 4 * j, 4);
                        ASSERT_EQ(got[p][j * nc + c], f) << rel << " part " << p;
                    }
                    at += 4 * nn;
                }
            }
            EXPECT_EQ(at, file->size());
        }
    }
}

TEST(Samples, ManualExampleSkipsStructuredBlocks) {
    // Part 3 is a structured block in both dialects: its sections are skipped, and EnSight 6
    // and Gold give the same values for parts 1 and 2.
    REQUIRE_SAMPLES();
    const auto es6 =
        open_sample("vtkdata-elements-manual/manual-example/en6.geo", Dialect::ensight6);
    const auto gold =
        open_sample("vtkdata-elements-manual/manual-example/engold.geo", Dialect::gold);
    ASSERT_EQ(es6.geometry.parts.size(), 2u);
    ASSERT_EQ(gold.geometry.parts.size(), 2u);
    const auto esca = gold.element("vtkdata-elements-manual/manual-example/engold.Esca", 1);
    expect_values(esca[0], {2, 3, 4}, true, "engold.Esca part 1");
    expect_values(esca[1], {1}, true, "engold.Esca part 2");
    const auto evec = gold.element("vtkdata-elements-manual/manual-example/engold.Evec", 3);
    expect_values(evec[0], {2.1f, 2.2f, 2.3f, 3.1f, 3.2f, 3.3f, 4.1f, 4.2f, 4.3f}, true,
                  "engold.Evec part 1");
    const auto nsca = gold.node("vtkdata-elements-manual/manual-example/engold.Nsca", 1);
    expect_values(nsca[0], {1, 3, 4, 5, 6, 7, 8, 9, 10, 11}, true, "engold.Nsca part 1");
    expect_values(nsca[1], {1, 2}, true, "engold.Nsca part 2");
    for (const auto& [name, per_node, nc] :
         std::vector<std::tuple<std::string, bool, int>>{{"Nsca", true, 1},
                                                         {"Nvec", true, 3},
                                                         {"Nten", true, 6},
                                                         {"Ncmp_r", true, 1},
                                                         {"Ncmp_i", true, 1},
                                                         {"Esca", false, 1},
                                                         {"Evec", false, 3},
                                                         {"Eten", false, 6},
                                                         {"Ecmp_r", false, 1},
                                                         {"Ecmp_i", false, 1}}) {
        const auto a = per_node
                           ? es6.node("vtkdata-elements-manual/manual-example/en6." + name, nc)
                           : es6.element("vtkdata-elements-manual/manual-example/en6." + name, nc);
        const auto b =
            per_node ? gold.node("vtkdata-elements-manual/manual-example/engold." + name, nc)
                     : gold.element("vtkdata-elements-manual/manual-example/engold." + name, nc);
        ASSERT_EQ(a.size(), 2u);
        for (std::size_t p = 0; p < 2; ++p) {
            EXPECT_EQ(nan_count(a[p]), 0u) << name;
            expect_values(a[p], b[p], true, fmt::format("{} part {}", name, p + 1));
        }
    }
}

TEST(Samples, EveryElementTypeEnsight6MatchesGold) {
    // elements6.* has three-digit exponents with no blank between fields (and one value
    // written Fortran-style without its E: 3.300003+000); elements.* is the same in Gold.
    REQUIRE_SAMPLES();
    const auto es6 = open_sample("vtkdata-elements-manual/elements6.geo", Dialect::ensight6);
    const auto gold = open_sample("vtkdata-elements-manual/elements.geo", Dialect::gold);
    ASSERT_EQ(es6.geometry.parts.size(), 1u);
    ASSERT_EQ(gold.geometry.parts.size(), 2u);
    // The Gold file lists part 1's nodes in another order: match them by position.
    const auto& pa = es6.geometry.parts[0];
    const auto& pb = gold.geometry.parts[0];
    ASSERT_EQ(pa.node_count(), pb.node_count());
    std::vector<std::size_t> match(pa.node_count());
    for (std::size_t j = 0; j < pa.node_count(); ++j) {
        std::size_t found = 0;
        for (std::size_t k = 0; k < pb.node_count(); ++k) {
            if (pa.x[j] == pb.x[k] && pa.y[j] == pb.y[k] && pa.z[j] == pb.z[k]) {
                match[j] = k;
                ++found;
            }
        }
        ASSERT_EQ(found, 1u) << "node " << j;
    }
    for (const auto& [name, per_node, nc] :
         std::vector<std::tuple<std::string, bool, int>>{{"Nsca", true, 1},
                                                         {"Nvec", true, 3},
                                                         {"Nten", true, 6},
                                                         {"NCsca_r", true, 1},
                                                         {"NCvec_i", true, 3},
                                                         {"Esca", false, 1},
                                                         {"Evec", false, 3},
                                                         {"Eten", false, 6},
                                                         {"ECsca_i", false, 1},
                                                         {"ECvec_r", false, 3}}) {
        const auto a = per_node ? es6.node("vtkdata-elements-manual/elements6." + name, nc)
                                : es6.element("vtkdata-elements-manual/elements6." + name, nc);
        const auto b = per_node ? gold.node("vtkdata-elements-manual/elements." + name, nc)
                                : gold.element("vtkdata-elements-manual/elements." + name, nc);
        EXPECT_EQ(a[0].size(), static_cast<std::size_t>(nc) * (per_node ? 108u : 15u)) << name;
        EXPECT_EQ(nan_count(a[0]), 0u) << name;
        auto want = b[0];
        if (per_node) {
            want.clear();
            for (const auto k : match) {
                for (int c = 0; c < nc; ++c) {
                    want.push_back(b[0][k * static_cast<std::size_t>(nc) + c]);
                }
            }
        }
        if (name == "Nvec") {
            // A slip in elements.Nvec: node 10's y is 1.22000e+001 (elements6.Nvec: 10.2).
            ASSERT_EQ(want[match[9] * 3 + 1], 12.2f);
            want[match[9] * 3 + 1] = 10.2f;
        }
        // Not exact: elements.Eten has 3.300003+000 where elements6.Eten has 3.30000e+000.
        expect_values(a[0], want, false, name);
    }
}

TEST(Samples, OtherGoldBinaryWriters) {
    REQUIRE_SAMPLES();
    // OpenFOAM cavity: per element, 6 steps in directories.
    const auto cavity = open_sample("ensight-reader-casefiles/cavity/geometry", Dialect::gold);
    for (const auto* dir :
         {"00000000", "00000020", "00000040", "00000060", "00000080", "00000100"}) {
        const auto u =
            cavity.element(fmt::format("ensight-reader-casefiles/cavity/data/{}/U", dir), 3, false);
        const auto p =
            cavity.element(fmt::format("ensight-reader-casefiles/cavity/data/{}/p", dir), 1);
        EXPECT_EQ(total_size(u), 3u * 480u);
        EXPECT_EQ(total_size(p), 480u);
        for (std::size_t i = 0; i < u.size(); ++i) {
            EXPECT_EQ(nan_count(u[i]) + nan_count(p[i]), 0u) << dir;
        }
    }
    // FVM library: nfaced and nsided per element, ASCII and binary alike; each variable
    // leaves one of the two parts out.
    const auto ascii = open_sample("vtkdata-misc/test.geo", Dialect::gold);
    const auto binary = open_sample("vtkdata-misc/test_bin.geo", Dialect::gold);
    for (const auto& [name, nc] : std::vector<std::pair<std::string, int>>{
             {"pressure", 1}, {"velocity", 3}, {"extr_pressure", 1}, {"extr_velocity", 3}}) {
        const auto a = ascii.element(fmt::format("vtkdata-misc/test.{}.0001", name), nc);
        const auto b = binary.element(fmt::format("vtkdata-misc/test_bin.{}.0001", name), nc);
        ASSERT_EQ(a.size(), 2u);
        EXPECT_EQ(total_size(a), static_cast<std::size_t>(nc) * (140u + 151u));
        EXPECT_EQ(nan_count(a[0]) == 0, nan_count(a[1]) == a[1].size()) << name;
        for (std::size_t p = 0; p < 2; ++p) {
            expect_values(a[p], b[p], false, name);
        }
    }
    const auto sphere =
        open_sample("ensight-reader-casefiles/sphere/sphere.0.00000.geo", Dialect::gold);
    const auto rt = sphere.node("ensight-reader-casefiles/sphere/sphere.0.00000_n.RTData", 1);
    EXPECT_EQ(rt[0].size(), 50u);
    EXPECT_EQ(nan_count(rt[0]), 0u);
    const auto shapes = open_sample(
        "ensight-reader-casefiles/geometry_shapes/case/"
        "geometry_shapes.geo",
        Dialect::gold);
    const auto id = shapes.element(
        "ensight-reader-casefiles/geometry_shapes/case/geometry_shapes.object_id", 1, false);
    EXPECT_EQ(nan_count(id[0]), 0u);
}

TEST(Samples, StructuredOnlyModelsAreSkipped) {
    // Every part is a structured block: nothing to fill, and the block sections (ASCII and
    // binary, EnSight 6 after an empty global list) are skipped without error.
    REQUIRE_SAMPLES();
    const std::vector<std::tuple<std::string, Dialect, std::string>> cases{
        {"office6_bin.geo", Dialect::ensight6, "office6_bin_pd_"},
        {"office_bin.geo", Dialect::gold, "office_bin_pd_"},
        {"office_ascii.geo", Dialect::gold, "office_ascii_pd_"},
        {"RectGrid_bin.geo", Dialect::gold, "RectGrid_bin_pd_"},
        {"RectGrid_ascii.geo", Dialect::gold, "RectGrid_ascii_pd_"}};
    for (const auto& [geo, dialect, prefix] : cases) {
        const auto s = open_sample("vtkdata-misc/" + geo, dialect);
        EXPECT_TRUE(s.geometry.parts.empty()) << geo;
        EXPECT_TRUE(s.node("vtkdata-misc/" + prefix + "scalars", 1).empty());
        EXPECT_TRUE(s.node("vtkdata-misc/" + prefix + "vectors", 3).empty());
    }
    const auto naca = open_sample("vtkdata-misc/naca.gold.bin.geo", Dialect::gold);
    EXPECT_TRUE(naca.node("vtkdata-misc/naca.gold.bin.DENS_3", 1).empty());
}

// ---------------------------------------------------------------------------------------------
// Speed (printed, not asserted)

/// Runs `read` three times; returns the first and the best time in seconds. The first run
/// pays for touching fresh memory (page faults), which is slow in some sandboxes.
template <typename Read>
std::pair<double, double> time_three(Read read) {
    double first = 0;
    double best = 1e30;
    for (int i = 0; i < 3; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        read();
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (i == 0) {
            first = s;
        }
        best = std::min(best, s);
    }
    return {first, best};
}

void report_speed(const std::string& label, double mb, std::pair<double, double> t) {
    ::testing::Test::RecordProperty(label + "_MB_per_s", fmt::format("{:.0f}", mb / t.second));
    fmt::print(stderr, "[ speed    ] {}: {:.1f} MB, first {:.0f} MB/s, best of 3 {:.0f} MB/s\n",
               label, mb, mb / t.first, mb / t.second);
}

TEST(Speed, MillionParticlesMeasured) {
    constexpr std::size_t n = 1'000'000;
    MeasuredParticles m;
    m.ids.resize(n);
    m.xyz.resize(3 * n);
    std::vector<float> velocity(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
        m.ids[i] = static_cast<std::int32_t>(i + 1);
        for (std::size_t c = 0; c < 3; ++c) {
            m.xyz[3 * i + c] = static_cast<float>(i % 1000) * 1e-3f + static_cast<float>(c);
            velocity[3 * i + c] = -m.xyz[3 * i + c];
        }
    }
    for (const auto order : {ByteOrder::little, ByteOrder::big}) {
        const WriteOptions o{Dialect::gold, Encoding::c_binary, order, IdMode::given,
                             IdMode::given};
        const auto geo = scratch("million.mgeo");
        const auto var = scratch("million.mvar");
        write_measured_geometry(geo, m, o, "million");
        write_measured_variable(var, velocity, 3, o, "velocity");
        const auto gfile = FileBytes::open(geo);
        const auto vfile = FileBytes::open(var);
        const auto t = time_three([&] {
            const auto g = read_measured_geometry({gfile, 0, 1, Encoding::c_binary, std::nullopt});
            const auto v =
                read_measured_variable({vfile, 0, 1, Encoding::c_binary, g.byte_order}, n, 3);
            ASSERT_EQ(g.particles.count(), n);
            EXPECT_EQ(g.particles.ids.back(), static_cast<std::int32_t>(n));
            EXPECT_EQ(v[3 * n - 1], velocity[3 * n - 1]);
        });
        const double mb = static_cast<double>(gfile->size() + vfile->size()) / 1e6;
        report_speed(fmt::format("cbinary_{}", order == ByteOrder::little ? "little" : "big"), mb,
                     t);
        if (order == ByteOrder::little) {
            // The floor: fresh output vectors of the same sizes, filled by memcpy.
            report_speed("memcpy_baseline", mb, time_three([&] {
                             std::vector<std::int32_t> ids(n);
                             std::vector<float> xyz(3 * n);
                             std::vector<float> vel(3 * n);
                             std::memcpy(ids.data(), gfile->data() + 244, 4 * n);
                             std::memcpy(xyz.data(), gfile->data() + 244 + 4 * n, 12 * n);
                             std::memcpy(vel.data(), vfile->data() + 80, 12 * n);
                             EXPECT_EQ(ids[n - 1], static_cast<std::int32_t>(n));
                         }));
        }
    }
    // ASCII, a fifth of the particles.
    const std::size_t na = n / 5;
    MeasuredParticles a{{m.ids.begin(), m.ids.begin() + na},
                        {m.xyz.begin(), m.xyz.begin() + static_cast<std::ptrdiff_t>(3 * na)}};
    const WriteOptions o{Dialect::gold, Encoding::ascii, ByteOrder::little, IdMode::given,
                         IdMode::given};
    const auto geo = scratch("ascii.mgeo");
    const auto var = scratch("ascii.mvar");
    write_measured_geometry(geo, a, o, "ascii");
    write_measured_variable(var, a.xyz, 3, o, "velocity");
    const auto gfile = FileBytes::open(geo);
    const auto vfile = FileBytes::open(var);
    report_speed("ascii_geometry", static_cast<double>(gfile->size()) / 1e6, time_three([&] {
                     ASSERT_EQ(read_measured_geometry({gfile, 0, 1, Encoding::ascii, std::nullopt})
                                   .particles.count(),
                               na);
                 }));
    report_speed(
        "ascii_vector", static_cast<double>(vfile->size()) / 1e6, time_three([&] {
            ASSERT_EQ(
                read_measured_variable({vfile, 0, 1, Encoding::ascii, std::nullopt}, na, 3).size(),
                3 * na);
        }));
}

}  // namespace
}  // namespace granary::ensight
