// Every EnSight parser reads numbers the same way (formats/ensight/number_field.h): the geometry
// reader (EnSight 6 node lines, Gold coordinates), the variable reader (measured particles,
// per-node values) and the case file parser (time values) accept the same spellings, each to the
// value a correctly rounded strtof / strtod gives for its plain 'e' spelling, and refuse the
// same garbage with an error naming the file and line. Inputs are small files written here.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cstdlib>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "core/error.h"
#include "formats/ensight/case_file.h"
#include "formats/ensight/file_bytes.h"
#include "formats/ensight/geometry_reader.h"
#include "formats/ensight/number_field.h"
#include "formats/ensight/variable_reader.h"
#include "tests/support/scratch.h"

namespace granary::ensight {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

/// A spelling and its plain 'e' spelling (the independent truth, read by strtof / strtod).
struct Spelling {
    std::string text;
    std::string plain;
};

const std::vector<Spelling> kSpellings = {
    {"1.5e-03", "1.5e-03"},          {"1.5E-03", "1.5e-03"},        {"1.5D-03", "1.5e-03"},
    {"1.5d-03", "1.5e-03"},          {"1.5-03", "1.5e-03"},         {"1.5+03", "1.5e+03"},
    {"+1.5e-03", "1.5e-03"},         {"-2.25-01", "-2.25e-01"},     {"+7.5D+02", "7.5e+02"},
    {"0.12345-100", "0.12345e-100"}, {"6.93537-03", "6.93537e-03"}, {"3", "3"},
};
const std::vector<std::string> kGarbage = {"1.5e", "1.5-", "--1", "abc"};

float truth_f(const std::string& plain) {
    return std::strtof(plain.c_str(), nullptr);
}
double truth_d(const std::string& plain) {
    return std::strtod(plain.c_str(), nullptr);
}

fs::path spit(const std::string& name, const std::string& text) {
    auto path = granary::testing::scratch_path(name);
    std::ofstream(path, std::ios::binary) << text;
    return path;
}

StepSource ascii_source(const fs::path& path) {
    return StepSource{FileBytes::open(path), 0, 1, Encoding::ascii, std::nullopt};
}

/// Right-justified in a `width`-column field, as Fortran writes it (wider text stays whole).
std::string field(const std::string& text, std::size_t width = 12) {
    return text.size() >= width ? text : std::string(width - text.size(), ' ') + text;
}

// --- the readers, each given one number in a known place ---------------------------------

std::string gold_geometry(const std::string& x) {
    return "gold\nspelling\nnode id off\nelement id off\npart\n         1\np\ncoordinates\n"
           "         1\n" +
           field(x) + "\n" + field("2.0") + "\n" + field("3.0") + "\n";
}
constexpr std::size_t kGoldXLine = 10;

std::string es6_geometry(const std::string& node_line, bool ids, int id) {
    return std::string("es6\nspelling\nnode id ") + (ids ? "given" : "off") +
           "\nelement id off\ncoordinates\n       1\n" + node_line +
           "\npart 1\np\npoint\n       1\n" + (ids ? fmt::format("{:8}\n", id) : "       1\n");
}
constexpr std::size_t kEs6NodeLine = 7;

std::string measured(const std::string& particle_line) {
    return "particles\nparticle coordinates\n       1\n" + particle_line + "\n";
}
constexpr std::size_t kParticleLine = 4;

std::string gold_node_variable(const std::string& v) {
    return "scalar\npart\n         1\ncoordinates\n" + field(v) + "\n";
}
constexpr std::size_t kVariableLine = 5;

std::string case_text(const std::string& t) {
    return "FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: 1 geo.*\nTIME\ntime set: 1\n"
           "number of steps: 2\nfilename start number: 0\nfilename increment: 1\n"
           "time values: -9.0e+09 " +
           t + "\n";
}
constexpr std::size_t kTimeLine = 10;

Part one_node_part() {
    Part p;
    p.number = 1;
    p.name = "p";
    p.x = {0};
    p.y = {0};
    p.z = {0};
    p.source_nodes = {0};
    return p;
}

float gold_x(const std::string& x) {
    const auto path = spit("gold.geo", gold_geometry(x));
    return read_geometry(ascii_source(path), Dialect::gold).parts.at(0).x.at(0);
}

Part es6_part(const std::string& node_line, bool ids, int id = 2) {
    const auto path = spit("es6.geo", es6_geometry(node_line, ids, id));
    return read_geometry(ascii_source(path), Dialect::ensight6).parts.at(0);
}

MeasuredParticles particles(const std::string& line) {
    const auto path = spit("particles.mgeo", measured(line));
    return read_measured_geometry(ascii_source(path)).particles;
}

float node_value(const std::string& v) {
    const auto path = spit("scalar.var", gold_node_variable(v));
    const std::vector<Part> parts = {one_node_part()};
    return read_node_variable(ascii_source(path), Dialect::gold, parts, 1).at(0).at(0);
}

double time_value(const std::string& t) {
    const auto path = granary::testing::scratch_path("run.case");
    return parse_case_text(case_text(t), path).time_sets.at(0).times.at(1);
}

// --- the spellings, in every parser ----------------------------------------------------------

TEST(NumberSpelling, NumberFieldItself) {
    for (const auto& s : kSpellings) {
        EXPECT_EQ(parse_float(s.text), truth_f(s.plain)) << s.text;
        EXPECT_EQ(parse_double(s.text), truth_d(s.plain)) << s.text;
        EXPECT_EQ(parse_float("  " + s.text + " \t"), truth_f(s.plain)) << s.text;
    }
    for (const auto& g : kGarbage) {
        EXPECT_FALSE(parse_float(g)) << g;
        EXPECT_FALSE(parse_double(g)) << g;
        EXPECT_FALSE(parse_int(g)) << g;
    }
    EXPECT_FALSE(parse_float("+-1.5"));
    EXPECT_FALSE(parse_float(""));
    EXPECT_FALSE(parse_float("1.5e-03x"));
    EXPECT_EQ(parse_int(" +21 "), 21);
    EXPECT_EQ(parse_int("-21"), -21);
    EXPECT_FALSE(parse_int("2.0"));
    EXPECT_FALSE(parse_int32("4294967296"));
}

TEST(NumberSpelling, GoldGeometryCoordinates) {
    for (const auto& s : kSpellings) {
        EXPECT_EQ(gold_x(s.text), truth_f(s.plain)) << s.text;
    }
}

TEST(NumberSpelling, Es6GeometryNodeLines) {
    for (const auto& s : kSpellings) {
        // Without ids: in columns and between blanks.
        const auto free = es6_part(s.text + " 2.0 3.0", false);
        EXPECT_EQ(free.x.at(0), truth_f(s.plain)) << s.text;
        const auto cols = es6_part(field(s.text) + field("2.0") + field("3.0"), false);
        EXPECT_EQ(cols.x.at(0), truth_f(s.plain)) << s.text;
        // With an id whose %8d field touches the first coordinate when that has a sign.
        const auto with_id =
            es6_part("       2" + field(s.text) + field("2.0") + field("3.0"), true);
        EXPECT_EQ(with_id.x.at(0), truth_f(s.plain)) << s.text;
        EXPECT_EQ(with_id.node_ids.at(0), 2) << s.text;
    }
}

TEST(NumberSpelling, TouchingFieldsInGeometryAndMeasuredFiles) {
    // The line that the geometry reader once refused and the measured reader read.
    const std::string line = "       2-1.10836-02 1.50000-03 6.93537-03";
    const auto p = es6_part(line, true);
    EXPECT_EQ(p.node_ids.at(0), 2);
    EXPECT_EQ(p.x.at(0), truth_f("-1.10836e-02"));
    EXPECT_EQ(p.y.at(0), truth_f("1.50000e-03"));
    EXPECT_EQ(p.z.at(0), truth_f("6.93537e-03"));
    const auto m = particles(line);
    EXPECT_EQ(m.ids.at(0), 2);
    EXPECT_EQ(m.xyz.at(0), truth_f("-1.10836e-02"));
    EXPECT_EQ(m.xyz.at(1), truth_f("1.50000e-03"));
    EXPECT_EQ(m.xyz.at(2), truth_f("6.93537e-03"));
    // Fixed fields with no blank between them.
    for (const auto& touching :
         {std::string("      21-0.82041E-10") + field("1.0") + field("2.0"),
          std::string("      21") + "0.00000e+0006.00000e+000" + field("1.0")}) {
        const bool signed_first = touching[8] == '-';
        const float x = truth_f(signed_first ? "-0.82041e-10" : "0.0");
        const auto g = es6_part(touching, true, 21);
        EXPECT_EQ(g.node_ids.at(0), 21) << touching;
        EXPECT_EQ(g.x.at(0), x) << touching;
        EXPECT_EQ(g.y.at(0), signed_first ? 1.0f : 6.0f) << touching;
        const auto mp = particles(touching);
        EXPECT_EQ(mp.ids.at(0), 21) << touching;
        EXPECT_EQ(mp.xyz.at(0), x) << touching;
        EXPECT_EQ(mp.xyz.at(1), signed_first ? 1.0f : 6.0f) << touching;
    }
}

TEST(NumberSpelling, MeasuredParticles) {
    for (const auto& s : kSpellings) {
        const auto m = particles("       7" + field(s.text) + field("2.0") + field("3.0"));
        EXPECT_EQ(m.ids.at(0), 7) << s.text;
        EXPECT_EQ(m.xyz.at(0), truth_f(s.plain)) << s.text;
        const auto f = particles("7 2.0 " + s.text + " 3.0");
        EXPECT_EQ(f.xyz.at(1), truth_f(s.plain)) << s.text;
    }
}

TEST(NumberSpelling, NodeVariable) {
    for (const auto& s : kSpellings) {
        EXPECT_EQ(node_value(s.text), truth_f(s.plain)) << s.text;
    }
}

TEST(NumberSpelling, CaseFileTimeValues) {
    for (const auto& s : kSpellings) {
        EXPECT_EQ(time_value(s.text), truth_d(s.plain)) << s.text;
    }
}

// --- the garbage, refused by every parser at its file and line -------------------------------

std::string error_of(const std::function<void()>& read) {
    try {
        read();
    } catch (const FormatError& e) {
        return e.what();
    }
    return "no error";
}

std::string at_line(const fs::path& path, std::size_t line) {
    return fmt::format("{}, line {}:", path.string(), line);
}

TEST(NumberSpelling, GarbageIsRefusedEverywhere) {
    const auto scratch = [](const char* name) { return granary::testing::scratch_path(name); };
    const std::vector<Part> parts = {one_node_part()};
    for (const auto& g : kGarbage) {
        EXPECT_THAT(error_of([&] { gold_x(g); }),
                    HasSubstr(at_line(scratch("gold.geo"), kGoldXLine)))
            << g;
        EXPECT_THAT(error_of([&] { es6_part(g + " 2.0 3.0", false); }),
                    HasSubstr(at_line(scratch("es6.geo"), kEs6NodeLine)))
            << g;
        EXPECT_THAT(
            error_of([&] { es6_part("       2" + field(g) + field("2.0") + field("3.0"), true); }),
            HasSubstr(at_line(scratch("es6.geo"), kEs6NodeLine)))
            << g;
        EXPECT_THAT(
            error_of([&] { particles("       7" + field(g) + field("2.0") + field("3.0")); }),
            HasSubstr(at_line(scratch("particles.mgeo"), kParticleLine)))
            << g;
        EXPECT_THAT(error_of([&] { node_value(g); }),
                    HasSubstr(at_line(scratch("scalar.var"), kVariableLine)))
            << g;
        EXPECT_THAT(error_of([&] { time_value(g); }),
                    HasSubstr(at_line(scratch("run.case"), kTimeLine)))
            << g;
    }
}

}  // namespace
}  // namespace granary::ensight
