// Checks the case-file parser on the real samples (facts from ensight-samples/README.md), on
// round trips through our writer, and on hand-written texts for each lexical quirk and error.
#include "formats/ensight/case_file.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <fstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "formats/ensight/case_file_writer.h"
#include "tests/support/skip_policy.h"

namespace fs = std::filesystem;

namespace granary::ensight {
namespace {

const fs::path kSamples = GRANARY_SAMPLES_DIR;

#define REQUIRE_SAMPLES()                                                                     \
    do {                                                                                      \
        if (!fs::is_directory(kSamples)) {                                                    \
            GRANARY_SKIP_UNLESS_REQUIRED("EnSight samples are absent (" + kSamples.string() + \
                                         ")");                                                \
        }                                                                                     \
    } while (false)

const fs::path kTextPath = "/nonexistent-dir/edge.case";

CaseDefinition parse(const std::string& text) {
    return parse_case_text(text, kTextPath);
}

CaseDefinition sample(const std::string& relative) {
    return parse_case_file(kSamples / relative);
}

fs::path scratch_dir(const std::string& name) {
    const auto dir = fs::temp_directory_path() / "granary-case-file-test" / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

void write_text(const fs::path& p, const std::string& text) {
    std::ofstream out(p, std::ios::binary);
    out << text;
}

bool has_note(const CaseDefinition& c, const std::string& part) {
    return std::any_of(c.notes.begin(), c.notes.end(),
                       [&](const std::string& n) { return n.find(part) != std::string::npos; });
}

const VariableEntry& variable(const CaseDefinition& c, const std::string& name) {
    for (const auto& v : c.variables) {
        if (v.name == name) {
            return v;
        }
    }
    throw std::runtime_error("no variable " + name);
}

/// Every file reference of a case: model, measured, each variable's file(s).
std::vector<const CaseFileRef*> file_refs(const CaseDefinition& c) {
    std::vector<const CaseFileRef*> refs{&c.model};
    if (c.measured) {
        refs.push_back(&*c.measured);
    }
    for (const auto& v : c.variables) {
        if (v.location == VariableLocation::case_constant) {
            continue;
        }
        refs.push_back(&v.file);
        if (v.imaginary_file) {
            refs.push_back(&*v.imaginary_file);
        }
    }
    return refs;
}

std::size_t step_count(const CaseDefinition& c, const CaseFileRef& ref) {
    return ref.time_set ? c.time_set(*ref.time_set)->times.size() : 1;
}

/// Parses `text` expecting a FormatError that names the file and, if given, the line.
std::string expect_error(const std::string& text, std::optional<int> line,
                         const std::string& part) {
    try {
        parse(text);
    } catch (const FormatError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("edge.case"), std::string::npos) << what;
        if (line) {
            EXPECT_NE(what.find(fmt::format("edge.case, line {}:", *line)), std::string::npos)
                << what;
        } else {
            EXPECT_EQ(what.find(", line "), std::string::npos) << what;
        }
        EXPECT_NE(what.find(part), std::string::npos) << what;
        return what;
    }
    ADD_FAILURE() << "no FormatError for:\n" << text;
    return {};
}

// ---------------------------------------------------------------------------------------------
// The real samples.

TEST(CaseFileSamples, EveryCaseFileParsesAndNamesExistingFiles) {
    REQUIRE_SAMPLES();
    std::vector<fs::path> cases;
    for (const auto& e : fs::recursive_directory_iterator(kSamples)) {
        std::string ext = e.path().extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(),
                       [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
        if (e.is_regular_file() && (ext == ".case" || ext == ".encas")) {
            cases.push_back(e.path());
        }
    }
    EXPECT_GE(cases.size(), 29u);
    std::size_t checked_files = 0;
    for (const auto& p : cases) {
        SCOPED_TRACE(p.string());
        CaseDefinition c;
        ASSERT_NO_THROW(c = parse_case_file(p));
        if (p.string().find("dummy_case_file") != std::string::npos) {
            continue;  // its data files are absent by design
        }
        for (const CaseFileRef* ref : file_refs(c)) {
            for (std::size_t i = 0; i < step_count(c, *ref); ++i) {
                const auto f = resolve_file(c, *ref, i);
                EXPECT_TRUE(fs::is_regular_file(f))
                    << f.string() << " (line " << ref->line << ", step " << i << ")";
                ++checked_files;
            }
        }
    }
    EXPECT_GT(checked_files, 100u);
}

TEST(CaseFileSamples, ServerOfServerIsRefusedByName) {
    REQUIRE_SAMPLES();
    try {
        sample("vtkdata-elements-manual/elements.sos");
        FAIL() << "elements.sos was accepted";
    } catch (const FormatError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("elements.sos, line 2:"), std::string::npos) << what;
        EXPECT_NE(what.find("server-of-server"), std::string::npos) << what;
    }
}

TEST(CaseFileSamples, Blow1SingleFileTransientWithFileSet) {
    REQUIRE_SAMPLES();
    const auto c = sample("vtkdata-blow/blow1_ascii.case");
    EXPECT_EQ(c.dialect, Dialect::gold);
    EXPECT_EQ(c.model.pattern, "blow1_ascii.geo");
    EXPECT_EQ(c.model.time_set, 1);
    EXPECT_EQ(c.model.file_set, 1);
    ASSERT_EQ(c.time_sets.size(), 1u);
    EXPECT_EQ(c.time_sets[0].times, (std::vector<double>{0.0, 0.1}));
    EXPECT_TRUE(c.time_sets[0].file_numbers.empty());
    ASSERT_EQ(c.file_sets.size(), 1u);
    EXPECT_EQ(c.file_sets[0].number, 1);
    ASSERT_EQ(c.file_sets[0].entries.size(), 1u);
    EXPECT_EQ(c.file_sets[0].entries[0].steps, 2);
    EXPECT_FALSE(c.file_sets[0].entries[0].filename_index);
    ASSERT_EQ(c.variables.size(), 4u);
    EXPECT_EQ(c.variables[0].name, "displacement");
    EXPECT_EQ(c.variables[0].shape, VariableShape::vector);
    EXPECT_EQ(c.variables[0].location, VariableLocation::node);
    EXPECT_EQ(c.variables[0].file.pattern, "blow1_ascii_pd_displacement");
    EXPECT_EQ(c.variables[3].shape, VariableShape::scalar);
    EXPECT_EQ(c.variables[3].location, VariableLocation::element);
    // One file holds both steps.
    EXPECT_EQ(resolve_file(c, c.model, 1), kSamples / "vtkdata-blow/blow1_ascii.geo");
}

TEST(CaseFileSamples, Blow2WildcardGivesZeroPaddedFiles) {
    REQUIRE_SAMPLES();
    const auto c = sample("vtkdata-blow/blow2_ascii.case");
    EXPECT_EQ(c.model.pattern, "blow2_ascii.geo***");
    EXPECT_EQ(c.time_sets.at(0).file_numbers, (std::vector<int>{0, 1}));
    const auto dir = kSamples / "vtkdata-blow";
    EXPECT_EQ(resolve_file(c, c.model, 0), dir / "blow2_ascii.geo000");
    EXPECT_EQ(resolve_file(c, c.model, 1), dir / "blow2_ascii.geo001");
    EXPECT_TRUE(fs::exists(resolve_file(c, c.model, 0)));
    EXPECT_TRUE(fs::exists(resolve_file(c, c.model, 1)));
    EXPECT_EQ(resolve_file(c, variable(c, "thickness").file, 1),
              dir / "blow2_ascii_pd_thickness001");
    EXPECT_THROW(resolve_file(c, c.model, 2), ValueError);
}

TEST(CaseFileSamples, BlowEnSight6AndStatic) {
    REQUIRE_SAMPLES();
    EXPECT_EQ(sample("vtkdata-blow/blow3_bin.case").dialect, Dialect::ensight6);
    const auto c = sample("vtkdata-blow/blow5_ascii.case");
    EXPECT_EQ(c.dialect, Dialect::ensight6);
    EXPECT_TRUE(c.time_sets.empty());
    EXPECT_FALSE(c.model.time_set);
    EXPECT_EQ(c.variables.size(), 4u);
}

TEST(CaseFileSamples, LShapeTwoTimeSetsAndTwoFileSets) {
    REQUIRE_SAMPLES();
    const auto c = sample("vtkdata-misc/LShape.case");
    ASSERT_EQ(c.time_sets.size(), 2u);
    ASSERT_NE(c.time_set(2), nullptr);
    EXPECT_EQ(c.time_set(2)->times, (std::vector<double>{0.0}));
    ASSERT_NE(c.time_set(1), nullptr);
    ASSERT_EQ(c.time_set(1)->times.size(), 11u);
    EXPECT_DOUBLE_EQ(c.time_set(1)->times[10], 1.0);
    EXPECT_DOUBLE_EQ(c.time_set(1)->times[3], 0.3);
    ASSERT_EQ(c.file_sets.size(), 2u);
    EXPECT_EQ(c.file_set(2)->entries.at(0).steps, 1);
    EXPECT_EQ(c.file_set(1)->entries.at(0).steps, 11);
    EXPECT_EQ(c.model.time_set, 2);
    EXPECT_EQ(c.model.file_set, 2);
    const auto& d = variable(c, "displacement");
    EXPECT_EQ(d.file.time_set, 1);
    EXPECT_EQ(d.file.file_set, 1);
    EXPECT_EQ(d.shape, VariableShape::vector);
    EXPECT_EQ(resolve_file(c, d.file, 10), kSamples / "vtkdata-misc/LShape_displacement.var");
}

TEST(CaseFileSamples, NacaNonContiguousFilenameNumbers) {
    REQUIRE_SAMPLES();
    const auto c = sample("vtkdata-misc/naca.bin.case");
    const auto& ts = c.time_sets.at(0);
    EXPECT_EQ(ts.file_numbers, (std::vector<int>{1, 3}));
    EXPECT_EQ(ts.times, (std::vector<double>{1.0, 3.0}));
    const auto& dens = variable(c, "DENS");
    EXPECT_EQ(resolve_file(c, dens.file, 0), kSamples / "vtkdata-misc/naca.gold.bin.DENS_1");
    EXPECT_EQ(resolve_file(c, dens.file, 1), kSamples / "vtkdata-misc/naca.gold.bin.DENS_3");
}

TEST(CaseFileSamples, CavityWildcardInDirectoryAndQuotedVariant) {
    REQUIRE_SAMPLES();
    const auto plain = sample("ensight-reader-casefiles/cavity/cavity.case");
    const auto quoted =
        sample("ensight-reader-casefiles/cavity/cavity_with_quotes_in_filenames.case");
    const auto& ts = plain.time_sets.at(0);
    EXPECT_EQ(ts.file_numbers, (std::vector<int>{0, 20, 40, 60, 80, 100}));
    EXPECT_EQ(ts.times, (std::vector<double>{0.0, 0.1, 0.2, 0.3, 0.4, 0.5}));
    EXPECT_EQ(quoted.time_sets.at(0).file_numbers, ts.file_numbers);
    EXPECT_EQ(quoted.model.pattern, "geometry");
    const auto& u = variable(plain, "U");
    EXPECT_EQ(u.location, VariableLocation::element);
    EXPECT_EQ(u.file.pattern, "data/********/U");
    EXPECT_EQ(resolve_file(plain, u.file, 1),
              kSamples / "ensight-reader-casefiles/cavity/data/00000020/U");
    for (const auto& name : {"U", "p"}) {
        for (std::size_t i = 0; i < 6; ++i) {
            const auto a = resolve_file(plain, variable(plain, name).file, i);
            EXPECT_TRUE(fs::is_regular_file(a)) << a.string();
            EXPECT_EQ(a, resolve_file(quoted, variable(quoted, name).file, i));
        }
    }
}

TEST(CaseFileSamples, ManualExampleGoldCommentsAndComplex) {
    REQUIRE_SAMPLES();
    const auto c = sample("vtkdata-elements-manual/manual-example/engold.case");
    EXPECT_EQ(c.dialect, Dialect::gold);  // `type:  ensight gold     #testing comments again`
    const auto& cden = variable(c, "Cden");
    EXPECT_EQ(cden.location, VariableLocation::case_constant);
    EXPECT_EQ(cden.constant_values, (std::vector<double>{0.8}));
    const auto& ncmp = variable(c, "Ncmp");
    EXPECT_EQ(ncmp.shape, VariableShape::complex_scalar);
    EXPECT_EQ(ncmp.location, VariableLocation::node);
    EXPECT_EQ(ncmp.file.pattern, "engold.Ncmp_r");
    ASSERT_TRUE(ncmp.imaginary_file);
    EXPECT_EQ(ncmp.imaginary_file->pattern, "engold.Ncmp_i");
    EXPECT_DOUBLE_EQ(ncmp.frequency, 4.0);
    EXPECT_EQ(variable(c, "Nten").shape, VariableShape::tensor_symm);
    EXPECT_EQ(c.variables.size(), 9u);
}

TEST(CaseFileSamples, ManualExampleEnSight6Constant) {
    REQUIRE_SAMPLES();
    const auto c = sample("vtkdata-elements-manual/manual-example/en6.case");
    EXPECT_EQ(c.dialect, Dialect::ensight6);
    const auto& cden = variable(c, "Cden");  // `constant per case: Cden .8`
    EXPECT_EQ(cden.constant_values, (std::vector<double>{0.8}));
    EXPECT_FALSE(cden.file.time_set);
    EXPECT_DOUBLE_EQ(variable(c, "Ecmp").frequency, 2.0);
}

TEST(CaseFileSamples, ElementsSixComplexVectorQuirk) {
    REQUIRE_SAMPLES();
    const auto c = sample("vtkdata-elements-manual/elements6.case");
    const auto& v = variable(c, "pointCVectors");
    EXPECT_EQ(v.shape, VariableShape::complex_vector);
    EXPECT_EQ(v.file.pattern, "elements6.NCvec_r");
    EXPECT_EQ(v.imaginary_file->pattern, "elements6.NCvec_r");  // the slip in the original
    EXPECT_DOUBLE_EQ(v.frequency, 2.0);
}

TEST(CaseFileSamples, TinyBlankOnlyLinesAndUpperCaseNames) {
    REQUIRE_SAMPLES();
    const auto c = sample("covise-tiny-ens6/TINY.CASE");
    EXPECT_EQ(c.dialect, Dialect::ensight6);
    EXPECT_EQ(c.model.pattern, "TINY.GEO");
    ASSERT_EQ(c.variables.size(), 10u);
    EXPECT_EQ(c.variables[0].name, "SVEL");
    EXPECT_EQ(c.variables[0].shape, VariableShape::vector);
    EXPECT_EQ(c.variables[0].file.pattern, "TINY00001.SVEL");
    EXPECT_EQ(c.variables[9].name, "COND");
    EXPECT_FALSE(c.variables[9].file.time_set);
}

TEST(CaseFileSamples, GuardRailTwentyOneSteps) {
    REQUIRE_SAMPLES();
    const auto c = sample("pyensight-guard-rail/crash.case");
    EXPECT_FALSE(c.model.time_set);
    const auto& ts = c.time_sets.at(0);
    ASSERT_EQ(ts.times.size(), 21u);
    EXPECT_EQ(ts.times.front(), 0.0);
    EXPECT_DOUBLE_EQ(ts.times.back(), 2.34999999e-01);
    EXPECT_DOUBLE_EQ(ts.times[1], 1.17499996e-02);
    const auto& d = variable(c, "displacement");
    const auto dir = kSamples / "pyensight-guard-rail";
    EXPECT_EQ(resolve_file(c, d.file, 0), dir / "crash.displacement0000");
    EXPECT_EQ(resolve_file(c, d.file, 20), dir / "crash.displacement0020");
    for (std::size_t i = 0; i < 21; ++i) {
        EXPECT_TRUE(fs::is_regular_file(resolve_file(c, d.file, i))) << i;
    }
    EXPECT_THROW(resolve_file(c, d.file, 21), ValueError);
}

TEST(CaseFileSamples, TestCaseStartNumberOne) {
    REQUIRE_SAMPLES();
    const auto c = sample("vtkdata-misc/TEST.case");
    EXPECT_EQ(c.time_sets.at(0).file_numbers, (std::vector<int>{1}));
    EXPECT_EQ(resolve_file(c, variable(c, "Pressure").file, 0),
              kSamples / "vtkdata-misc/test.pressure.0001");
}

TEST(CaseFileSamples, DummyCaseFileFeatures) {
    REQUIRE_SAMPLES();
    const auto c = sample("ensight-reader-casefiles/dummy_case_file/dummy_case_file.case");
    EXPECT_EQ(c.model.pattern, "*****.geo");
    EXPECT_EQ(c.model.time_set, 1);
    EXPECT_TRUE(c.model.changing_geometry_per_part);
    EXPECT_FALSE(c.model.change_coords_only);

    const auto& steady = variable(c, "my_steady_constant");
    EXPECT_EQ(steady.location, VariableLocation::case_constant);
    EXPECT_FALSE(steady.file.time_set);
    EXPECT_EQ(steady.constant_values, (std::vector<double>{1.234}));
    const auto& transient = variable(c, "my_transient_constant");
    EXPECT_EQ(transient.file.time_set, 1);
    EXPECT_EQ(transient.constant_values, (std::vector<double>{2.0, 2.1, 2.2}));
    const auto& in_file = variable(c, "my_transient_constant_in_file");
    EXPECT_EQ(in_file.location, VariableLocation::case_constant);
    EXPECT_EQ(in_file.file.pattern, "my_transient_constant_in_file.txt");
    EXPECT_EQ(in_file.constant_values, (std::vector<double>{3.0, 3.1, 3.2}));

    // A file name that starts with digits is a name, not a time set.
    const auto& steady_node = variable(c, "my_steady_scalar_per_node");
    EXPECT_FALSE(steady_node.file.time_set);
    EXPECT_EQ(steady_node.file.pattern, "00000.my_steady_scalar_per_node");
    EXPECT_EQ(variable(c, "my_transient_tensorasym_per_element").shape, VariableShape::tensor_asym);
    EXPECT_EQ(component_count(variable(c, "my_steady_tensorasym_per_node").shape), 9);

    ASSERT_EQ(c.time_sets.size(), 4u);
    EXPECT_EQ(c.time_set(1)->file_numbers, (std::vector<int>{100, 200, 300}));
    EXPECT_EQ(c.time_set(2)->file_numbers, (std::vector<int>{100, 200, 300}));
    EXPECT_EQ(c.time_set(3)->file_numbers, (std::vector<int>{100, 200, 300}));  // from a file
    EXPECT_EQ(c.time_set(3)->times, (std::vector<double>{100.0, 100.1, 100.2}));
    EXPECT_EQ(c.time_set(4)->description, "non_arithmetic_progression_timeset");
    EXPECT_EQ(c.time_set(4)->file_numbers, (std::vector<int>{100, 220, 300}));
    EXPECT_EQ(resolve_file(c, c.model, 1),
              kSamples / "ensight-reader-casefiles/dummy_case_file/00200.geo");
}

TEST(CaseFileSamples, DummyCaseFileWithoutTimeSetNumbers) {
    REQUIRE_SAMPLES();
    const auto c = sample(
        "ensight-reader-casefiles/dummy_case_file/dummy_case_file_with_unmarked_timesets.case");
    EXPECT_EQ(c.model.time_set, 1);  // assumed, since the name has a wildcard
    EXPECT_TRUE(has_note(c, "time set 1 assumed"));
    EXPECT_EQ(variable(c, "my_transient_scalar_per_element").file.time_set, 1);
    EXPECT_FALSE(variable(c, "my_steady_scalar_per_node").file.time_set);
    EXPECT_EQ(resolve_file(c, variable(c, "my_transient_vector_per_element").file, 2).filename(),
              "00300.my_transient_vector_per_element");
}

// ---------------------------------------------------------------------------------------------
// Round trips through our writer.

TEST(CaseFileRoundTrip, WriterOutputReadsBack) {
    const auto dir = scratch_dir("round-trip");
    CaseFile w;
    w.dialect = Dialect::ensight6;
    w.model_file = "walls.geo";
    w.model_transient = false;
    w.measured_file = "particles.*****.mgeo";
    w.variables = {{"scalar per measured node", "diameter", "particles.*****.diam", true},
                   {"vector per measured node", "velocity", "particles.*****.vel", true},
                   {"scalar per node", "wall_id", "walls.id", false}};
    w.times = {0.0, 1e-3, 0.0025, 1.0 / 3.0, 0.5, 0.75, 1.0, 1.0};
    w.start_number = 5;
    w.increment = 5;
    write_case_file(dir / "run.case", w);

    const auto c = parse_case_file(dir / "run.case");
    EXPECT_EQ(c.dialect, Dialect::ensight6);
    EXPECT_EQ(c.model.pattern, "walls.geo");
    EXPECT_FALSE(c.model.time_set);
    ASSERT_TRUE(c.measured);
    EXPECT_EQ(c.measured->pattern, w.measured_file);
    EXPECT_EQ(c.measured->time_set, 1);
    ASSERT_EQ(c.time_sets.size(), 1u);
    EXPECT_EQ(c.time_sets[0].times, w.times);  // bit-exact: the writer writes shortest forms
    ASSERT_EQ(c.variables.size(), 3u);
    EXPECT_EQ(c.variables[0].location, VariableLocation::measured_node);
    EXPECT_EQ(c.variables[0].shape, VariableShape::scalar);
    EXPECT_EQ(c.variables[1].shape, VariableShape::vector);
    EXPECT_EQ(c.variables[2].location, VariableLocation::node);
    EXPECT_FALSE(c.variables[2].file.time_set);
    for (std::size_t i = 0; i < w.variables.size(); ++i) {
        EXPECT_EQ(c.variables[i].name, w.variables[i].name);
        EXPECT_EQ(c.variables[i].file.pattern, w.variables[i].file);
    }
    for (std::size_t i = 0; i < w.times.size(); ++i) {
        const int number = w.start_number + w.increment * static_cast<int>(i);
        EXPECT_EQ(resolve_file(c, *c.measured, i), dir / step_file_name(w.measured_file, number));
        EXPECT_EQ(resolve_file(c, c.variables[1].file, i),
                  dir / step_file_name("particles.*****.vel", number));
    }
}

TEST(CaseFileRoundTrip, GoldWithTransientModel) {
    const auto dir = scratch_dir("round-trip-gold");
    CaseFile w;
    w.dialect = Dialect::gold;
    w.model_file = "mesh.geo***";
    w.model_transient = true;
    w.times = {0.0, 0.5};
    w.start_number = 0;
    w.increment = 1;
    write_case_file(dir / "g.case", w);
    const auto c = parse_case_file(dir / "g.case");
    EXPECT_EQ(c.dialect, Dialect::gold);
    EXPECT_FALSE(c.measured);
    EXPECT_TRUE(c.variables.empty());
    EXPECT_EQ(resolve_file(c, c.model, 1), dir / "mesh.geo001");
}

// ---------------------------------------------------------------------------------------------
// Lexical edge cases.

const std::string kTransient = R"(FORMAT
type: ensight gold
GEOMETRY
model: 1 geo.****
VARIABLE
scalar per node: 1 p p.****
TIME
time set: 1
number of steps: 3
filename start number: 0
filename increment: 1
time values: 0 0.5 1
)";

std::string with_crlf(const std::string& text) {
    std::string out;
    for (const char ch : text) {
        if (ch == '\n') {
            out += '\r';
        }
        out += ch;
    }
    return out;
}

TEST(CaseFileText, CrLfTrailingBlanksTabsAndBlankLines) {
    const auto plain = parse(kTransient);
    const auto crlf = parse(with_crlf(kTransient));
    EXPECT_EQ(crlf.model.pattern, "geo.****");
    EXPECT_EQ(crlf.time_sets.at(0).times, plain.time_sets.at(0).times);
    EXPECT_EQ(crlf.variables.at(0).file.pattern, "p.****");

    const auto c = parse(
        "FORMAT   \n"
        "  type:\tensight \t gold\t \n"
        " \t \n"
        "GEOMETRY\t\n"
        "model:\t1\t\tgeo.****   \n"
        "\n"
        "VARIABLE  \n"
        "scalar   per\tnode: 1\t p \t p.****  \t\n"
        "TIME\n"
        "time set:\t 1\n"
        "number of steps: \t 3   \n"
        "filename start number:\t0\n"
        "filename increment:\t1\n"
        "time values:\t0  0.5\t\t1   \n");
    EXPECT_EQ(c.dialect, Dialect::gold);
    EXPECT_EQ(c.model.pattern, "geo.****");
    EXPECT_EQ(c.variables.at(0).name, "p");
    EXPECT_EQ(c.variables.at(0).file.pattern, "p.****");
    EXPECT_EQ(c.time_sets.at(0).times, (std::vector<double>{0.0, 0.5, 1.0}));
}

TEST(CaseFileText, CommentsAnywhereButInsideQuotes) {
    const auto c = parse(R"(# leading comment
FORMAT # section comment
   # indented comment
type: ensight gold #after a value
GEOMETRY
model: 1 "a#b.****" # the '#' inside quotes is part of the name
TIME
time set: 1 # one
number of steps: 2 #two
filename numbers: 3 4 # three and four
time values: 0.1 0.2#no blank before it
)");
    EXPECT_EQ(c.model.pattern, "a#b.****");
    EXPECT_EQ(c.time_sets.at(0).description, "");
    EXPECT_EQ(c.time_sets.at(0).file_numbers, (std::vector<int>{3, 4}));
    EXPECT_EQ(c.time_sets.at(0).times, (std::vector<double>{0.1, 0.2}));
    EXPECT_EQ(resolve_file(c, c.model, 1), kTextPath.parent_path() / "a#b.0004");
}

TEST(CaseFileText, QuotedNamesWithBlanks) {
    const auto c = parse(R"(FORMAT
type: ensight gold
GEOMETRY
model: "my mesh.geo"
measured: 1 "particle data/p ***.mgeo"
VARIABLE
scalar per measured node: 1 "grain size" "particle data/d ***.var"
TIME
time set: 1
number of steps: 1
filename start number: 7
filename increment: 1
time values: 0
)");
    EXPECT_EQ(c.model.pattern, "my mesh.geo");
    EXPECT_EQ(c.variables.at(0).name, "grain size");
    EXPECT_EQ(resolve_file(c, *c.measured, 0),
              kTextPath.parent_path() / "particle data/p 007.mgeo");
    EXPECT_EQ(resolve_file(c, c.model, 0), kTextPath.parent_path() / "my mesh.geo");
}

TEST(CaseFileText, NameStartingWithDigitsIsNotATimeSet) {
    const std::string time =
        "TIME\ntime set: 1\nnumber of steps: 2\nfilename start number: 4\n"
        "filename increment: 1\ntime values: 0 1\n";
    const auto with_ts = parse("FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: 1 2geo***\n" + time);
    EXPECT_EQ(with_ts.model.time_set, 1);
    EXPECT_EQ(with_ts.model.pattern, "2geo***");
    EXPECT_FALSE(has_note(with_ts, "assumed"));

    const auto without = parse("FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: 2geo***\n" + time);
    EXPECT_EQ(without.model.pattern, "2geo***");
    EXPECT_EQ(without.model.time_set, 1);
    EXPECT_TRUE(has_note(without, "time set 1 assumed"));
    EXPECT_EQ(resolve_file(without, without.model, 1), kTextPath.parent_path() / "2geo005");

    const auto static_digits = parse("FORMAT\ntype: ensight\nGEOMETRY\nmodel: 2.geo\n");
    EXPECT_EQ(static_digits.model.pattern, "2.geo");
    EXPECT_FALSE(static_digits.model.time_set);

    const auto three = parse("FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: 1 1 22\n" + time +
                             "FILE\nfile set: 1\nnumber of steps: 2\n");
    EXPECT_EQ(three.model.time_set, 1);
    EXPECT_EQ(three.model.file_set, 1);
    EXPECT_EQ(three.model.pattern, "22");
}

TEST(CaseFileText, NegativeIncrement) {
    const auto c = parse(R"(FORMAT
type: ensight gold
GEOMETRY
model: 1 adj.***
TIME
time set: 1
number of steps: 4
filename start number: 10
filename increment: -2
time values: 0 1 2 3
)");
    EXPECT_EQ(c.time_sets.at(0).file_numbers, (std::vector<int>{10, 8, 6, 4}));
    EXPECT_EQ(resolve_file(c, c.model, 3), kTextPath.parent_path() / "adj.004");
}

TEST(CaseFileText, ListsWrapAndStartOnTheNextLine) {
    const auto c = parse(R"(FORMAT
type: ensight gold
GEOMETRY
model: 1 g*
TIME
time set: 1
number of steps: 6
filename numbers:
  1 2
3

   4 5
  6
time values: 0.0
  1e-1  2.0E-01
 3.5e+0
# a comment inside the list
4 +5.0E+00
)");
    EXPECT_EQ(c.time_sets.at(0).file_numbers, (std::vector<int>{1, 2, 3, 4, 5, 6}));
    EXPECT_EQ(c.time_sets.at(0).times, (std::vector<double>{0.0, 0.1, 0.2, 3.5, 4.0, 5.0}));
    EXPECT_EQ(resolve_file(c, c.model, 5), kTextPath.parent_path() / "g6");
}

TEST(CaseFileText, ModelOptions) {
    const std::string head = "FORMAT\ntype: ensight gold\nGEOMETRY\n";
    const std::string time =
        "TIME\ntime set: 1\nnumber of steps: 2\nfilename start number: 0\n"
        "filename increment: 1\ntime values: 0 1\n";
    const auto zero = parse(head + "model: 1 geo*** change_coords_only 0\n" + time);
    EXPECT_EQ(zero.model.pattern, "geo***");
    EXPECT_TRUE(zero.model.change_coords_only);
    EXPECT_EQ(zero.model.connectivity_step, 0);

    const auto bare = parse(head + "model: 1 geo*** change_coords_only\n" + time);
    EXPECT_TRUE(bare.model.change_coords_only);
    EXPECT_FALSE(bare.model.connectivity_step);
    EXPECT_EQ(bare.model.time_set, 1);

    const auto both =
        parse(head + "model: 1 geo*** change_coords_only 1 changing_geometry_per_part\n" + time);
    EXPECT_EQ(both.model.connectivity_step, 1);
    EXPECT_TRUE(both.model.changing_geometry_per_part);
}

TEST(CaseFileText, LongLinesAndAnySectionOrder) {
    const std::string long_name(400, 'x');
    const auto c = parse(
        "TIME\ntime set: 1\nnumber of steps: 1\nfilename start number: 0\n"
        "filename increment: 1\ntime values: 0\nVARIABLE\nscalar per node: 1 v " +
        long_name + "*\nGEOMETRY\nmodel: m.geo\nFORMAT\ntype: ensight\n");
    EXPECT_EQ(c.dialect, Dialect::ensight6);
    EXPECT_EQ(c.variables.at(0).file.pattern, long_name + "*");
    EXPECT_EQ(resolve_file(c, c.variables.at(0).file, 0).filename(), long_name + "0");
}

TEST(CaseFileText, VariableKindsAndConstants) {
    const auto c = parse(R"(FORMAT
type: ensight gold
GEOMETRY
model: m.geo
measured: 2 p.***
match: m.match
boundary: m.bnd
VARIABLE
constant per case: 2 density 1000
  1001 1002.5
constant per case: gravity -9.81
constant per case: 2 porosity
  0.4
  0.41 0.42
tensor per node: t t.file
tensor asym per element: 2 ta ta.***
complex vector per element: 2 cv cv_re.*** cv_im.*** 2.5e3
complex scalar per node: 2 1 cs cs_re cs_im 60
vector per measured node: 2 velocity p.vel***
constant per part: 2 ignored ignored.txt
TIME
time set: 2 the particle steps
number of steps: 3
maximum time steps: 3
filename start number: 1
filename increment: 1
time values: 0 1 2
FILE
file set: 1
number of steps: 3
MATERIAL
material set number: 1 anything here
some line without a colon
SCRIPTS
metadata: x.xml
)");
    EXPECT_EQ(c.time_set(2)->description, "the particle steps");
    EXPECT_EQ(variable(c, "density").constant_values, (std::vector<double>{1000, 1001, 1002.5}));
    EXPECT_EQ(variable(c, "gravity").constant_values, (std::vector<double>{-9.81}));
    EXPECT_EQ(variable(c, "porosity").constant_values, (std::vector<double>{0.4, 0.41, 0.42}));
    EXPECT_EQ(variable(c, "porosity").file.time_set, 2);
    EXPECT_EQ(variable(c, "t").shape, VariableShape::tensor_symm);
    EXPECT_EQ(component_count(variable(c, "ta").shape), 9);
    const auto& cv = variable(c, "cv");
    EXPECT_EQ(cv.shape, VariableShape::complex_vector);
    EXPECT_EQ(cv.location, VariableLocation::element);
    EXPECT_DOUBLE_EQ(cv.frequency, 2500.0);
    EXPECT_EQ(resolve_file(c, *cv.imaginary_file, 2), kTextPath.parent_path() / "cv_im.003");
    const auto& cs = variable(c, "cs");
    EXPECT_EQ(cs.file.file_set, 1);
    EXPECT_EQ(cs.imaginary_file->file_set, 1);
    EXPECT_EQ(variable(c, "velocity").location, VariableLocation::measured_node);
    EXPECT_EQ(c.measured->time_set, 2);
    EXPECT_EQ(c.variables.size(), 8u);
    EXPECT_TRUE(has_note(c, "match"));
    EXPECT_TRUE(has_note(c, "boundary"));
    EXPECT_TRUE(has_note(c, "symmetric"));
    EXPECT_TRUE(has_note(c, "maximum time steps"));
    EXPECT_TRUE(has_note(c, "MATERIAL"));
    EXPECT_TRUE(has_note(c, "SCRIPTS"));
    EXPECT_TRUE(has_note(c, "constant per part"));
}

TEST(CaseFileText, ComponentCounts) {
    EXPECT_EQ(component_count(VariableShape::scalar), 1);
    EXPECT_EQ(component_count(VariableShape::vector), 3);
    EXPECT_EQ(component_count(VariableShape::tensor_symm), 6);
    EXPECT_EQ(component_count(VariableShape::tensor_asym), 9);
    EXPECT_EQ(component_count(VariableShape::complex_scalar), 1);
    EXPECT_EQ(component_count(VariableShape::complex_vector), 3);
}

TEST(CaseFileText, FileSetSpreadOverSeveralFiles) {
    const auto c = parse(R"(FORMAT
type: ensight gold
GEOMETRY
model: 1 1 big.geo_*
TIME
time set: 1
number of steps: 5
time values: 0 1 2 3 4
FILE
file set: 1
filename index: 1
number of steps: 3
filename index: 2
number of steps: 2
)");
    const auto& entries = c.file_set(1)->entries;
    ASSERT_EQ(entries.size(), 2u);
    EXPECT_EQ(entries[1].filename_index, 2);
    EXPECT_EQ(entries[1].steps, 2);
    const auto dir = kTextPath.parent_path();
    EXPECT_EQ(resolve_file(c, c.model, 0), dir / "big.geo_1");
    EXPECT_EQ(resolve_file(c, c.model, 2), dir / "big.geo_1");
    EXPECT_EQ(resolve_file(c, c.model, 3), dir / "big.geo_2");
    EXPECT_EQ(resolve_file(c, c.model, 4), dir / "big.geo_2");
    EXPECT_THROW(resolve_file(c, c.model, 5), ValueError);
}

TEST(CaseFileText, StaticFileIsTheSameForAnyStep) {
    const auto c = parse("FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: sub/m.geo\n");
    EXPECT_EQ(resolve_file(c, c.model, 0), kTextPath.parent_path() / "sub/m.geo");
    EXPECT_EQ(resolve_file(c, c.model, 7), kTextPath.parent_path() / "sub/m.geo");
}

TEST(CaseFileText, ListsFromFilesBesideTheCase) {
    const auto dir = scratch_dir("lists");
    write_text(dir / "numbers.txt", "# file numbers\r\n5 10\r\n\r\n15\r\n");
    write_text(dir / "times.txt", "0.0\n0.25 0.5\n");
    write_text(dir / "constant.txt", "7.5\n8.5\n9.5\n");
    write_text(dir / "c.case", R"(FORMAT
type: ensight gold
GEOMETRY
model: 1 m.geo**
VARIABLE
constant per case file: 1 k constant.txt
TIME
time set: 1
number of steps: 3
filename numbers file: numbers.txt
time values file: times.txt
)");
    const auto c = parse_case_file(dir / "c.case");
    EXPECT_EQ(c.time_sets.at(0).file_numbers, (std::vector<int>{5, 10, 15}));
    EXPECT_EQ(c.time_sets.at(0).times, (std::vector<double>{0.0, 0.25, 0.5}));
    EXPECT_EQ(variable(c, "k").constant_values, (std::vector<double>{7.5, 8.5, 9.5}));
    EXPECT_EQ(resolve_file(c, c.model, 2), dir / "m.geo15");

    write_text(dir / "times.txt", "0.0\n0.25 oops\n");
    try {
        parse_case_file(dir / "c.case");
        FAIL() << "a bad value in the time values file was accepted";
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("times.txt, line 2:"), std::string::npos) << e.what();
    }
    fs::remove(dir / "times.txt");
    try {
        parse_case_file(dir / "c.case");
        FAIL() << "a missing time values file was accepted";
    } catch (const FormatError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("c.case, line 11:"), std::string::npos) << what;
        EXPECT_NE(what.find("times.txt"), std::string::npos) << what;
    }
}

TEST(CaseFileText, UnreadableCaseFileIsAnIoError) {
    EXPECT_THROW(parse_case_file("/nonexistent-dir/none.case"), IoError);
    EXPECT_THROW(parse_case_file(fs::temp_directory_path()), IoError);
}

// ---------------------------------------------------------------------------------------------
// Errors: each names the file and the offending line.

const std::string kHead = "FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: 1 m.***\n";  // lines 1-4

std::string time_block(const std::string& steps, const std::string& times) {
    // Lines 5-10.
    return "TIME\ntime set: 1\nnumber of steps: " + steps +
           "\nfilename start number: 0\nfilename increment: 1\ntime values: " + times + "\n";
}

TEST(CaseFileErrors, UnknownSectionAndKeywords) {
    expect_error(kHead + "GEOMETRIE\n", 5, "GEOMETRIE");
    expect_error(kHead + time_block("1", "0") + "modle: x\n", 11, "unknown keyword 'modle:'");
    expect_error("FORMAT\ntype: ensight gold\nGEOMETRY\nmodle: m.geo\n", 4, "modle");
    expect_error(
        "FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: m.geo\nVARIABLE\n"
        "scalar per nodes: a a.x\n",
        6, "scalar per nodes");
    expect_error("model: m.geo\n", 1, "before any section");
    expect_error("# header\nFORMAT\ntype: ensight7\n", 3, "unknown type");
    expect_error("FORMAT\ntype: master_server gold\n", 2, "server-of-server");
    expect_error("FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: 1 m.geo bogus_option\n", 4,
                 "file set number");
}

TEST(CaseFileErrors, MissingSections) {
    expect_error("GEOMETRY\nmodel: m.geo\n", std::nullopt, "no FORMAT");
    expect_error("FORMAT\ntype: ensight\nVARIABLE\nscalar per node: a a.x\n", std::nullopt,
                 "model:");
}

TEST(CaseFileErrors, TimeSetReferences) {
    expect_error(kHead + "VARIABLE\nscalar per node: 3 p p.***\n" + time_block("1", "0"), 6,
                 "time set 3");
    expect_error("FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: 2 m.geo\n", 4, "time set 2");
    expect_error("FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: m.***\n", 4, "no time set 1");
    expect_error(kHead + time_block("1", "0") +
                     "FILE\nfile set: 1\nnumber of steps: 1\n"
                     "GEOMETRY\nmeasured: 1 2 p.***\n",
                 15, "file set 2");
    expect_error(
        "FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: 1 m.***\nTIME\ntime set: 1\n"
        "number of steps: 1\ntime values: 0\n",
        4, "no filename numbers");
    expect_error(kHead + "VARIABLE\nscalar per node: x p p.***\n" + time_block("1", "0"), 6,
                 "time set number");
}

TEST(CaseFileErrors, StepCounts) {
    expect_error(kHead + time_block("0", "0"), 7, "out of range");
    expect_error(kHead + time_block("-3", "0"), 7, "out of range");
    expect_error(kHead + time_block("10000001", "0"), 7, "out of range");
    expect_error(kHead + time_block("three", "0"), 7, "number of steps");
    expect_error(kHead + "TIME\ntime set: 1\nfilename numbers: 1\ntime values: 0\n", 6,
                 "no 'number of steps:'");
    expect_error(kHead + time_block("1", "0") + "FILE\nfile set: 1\nnumber of steps: 0\n", 13,
                 "out of range");
}

TEST(CaseFileErrors, ListLengthsAndValues) {
    expect_error(kHead + time_block("3", "0 1\n\n# still the list\n"), 10,
                 "3 steps but 2 time values");
    expect_error(kHead + time_block("3", "0 1\n 2 x3\n"), 11, "found 'x3'");
    expect_error(kHead + time_block("3", "0 1\n 0.5\n"), 11, "must not decrease");
    expect_error(kHead +
                     "TIME\ntime set: 1\nnumber of steps: 3\nfilename numbers: 1\n 2\n"
                     "time values: 0 1 2\n",
                 8, "3 steps but 2 filename numbers");
    expect_error(kHead +
                     "TIME\ntime set: 1\nnumber of steps: 2\nfilename numbers: 1 2.5\n"
                     "time values: 0 1\n",
                 8, "expected an integer");
    expect_error(kHead + "TIME\ntime set: 1\nnumber of steps: 1\nfilename numbers: 1\n", 6,
                 "no 'time values:'");
    expect_error(kHead + "VARIABLE\nconstant per case: 1 k 1.0\n" + time_block("2", "0 1"), 6,
                 "1 values for the 2 steps");
    expect_error(kHead + "VARIABLE\nconstant per case: k one\n" + time_block("1", "0"), 6,
                 "found 'one'");
    expect_error(
        kHead + "VARIABLE\ncomplex scalar per node: 1 c re im high\n" + time_block("1", "0"), 6,
        "frequency");
}

TEST(CaseFileErrors, DuplicatesAndStructure) {
    expect_error(kHead + time_block("1", "0") + "time set: 1\nnumber of steps: 1\n", 11,
                 "time set 1 is defined twice");
    expect_error(
        kHead + time_block("1", "0") + "FILE\nfile set: 1\nnumber of steps: 1\nfile set: 1\n", 14,
        "file set 1 is defined twice");
    expect_error(kHead + time_block("1", "0") + "number of steps: 2\n", 11, "given twice");
    expect_error(kHead + "GEOMETRY\nmodel: x.geo\n", 6, "second 'model:'");
    expect_error("FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: \"m.geo\n", 4, "quote");
    expect_error(
        "FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: m.geo\nVARIABLE\n"
        "scalar per node: my var file.x\n",
        6, "time set number");
    expect_error(
        "FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: m.geo\nVARIABLE\n"
        "scalar per node: 1 1 my var file.x\n",
        6, "found 5 words");
    expect_error(kHead + "TIME\nnumber of steps: 1\ntime set: 1\n", 7, "time set 1");
    expect_error(kHead + "TIME\nfilename increment: 1\n", 6, "before any 'time set:'");
    expect_error(kHead + time_block("2", "0 1") +
                     "FILE\nfile set: 1\nnumber of steps: 1\nnumber of steps: 1\n",
                 14, "filename index");
}

TEST(CaseFileErrors, MissingNumberFileIsNamed) {
    const auto what = expect_error(kHead +
                                       "TIME\ntime set: 1\nnumber of steps: 1\n"
                                       "filename numbers file: no-such-numbers.txt\n"
                                       "time values: 0\n",
                                   8, "no-such-numbers.txt");
    EXPECT_NE(what.find("cannot read"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------

// A case file of `steps` steps, with filename numbers and time values on their own lines.
std::string case_with_steps(int steps) {
    std::string text =
        "FORMAT\ntype: ensight gold\nGEOMETRY\nmodel: m.geo\nmeasured: 1 p.******\n"
        "TIME\ntime set: 1\n";
    text += fmt::format("number of steps: {}\nfilename numbers:", steps);
    for (int i = 0; i < steps; ++i) {
        text += fmt::format(" {}", i * 10);
    }
    text += "\ntime values:\n";
    for (int i = 0; i < steps; ++i) {
        text += fmt::format("{:.8e}\n", i * 1e-4);
    }
    return text;
}

// The fastest of three parses of `text`, in seconds.
double fastest_parse(const std::string& text) {
    double best = 1e30;
    for (int r = 0; r < 3; ++r) {
        const auto start = std::chrono::steady_clock::now();
        (void)parse(text);
        best = std::min(
            best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    return best;
}

// 100,000 steps parse right, and in time that grows linearly: ten times the steps may take at
// most 40 times as long (a quadratic parse takes 100 times). A ratio, not a time, so that a busy
// CI machine or the sanitizers do not make it fail.
TEST(CaseFilePerformance, HundredThousandTimeValues) {
    constexpr int kSteps = 100'000;
    const auto text = case_with_steps(kSteps);
    const auto c = parse(text);
    ASSERT_EQ(c.time_sets.at(0).times.size(), static_cast<std::size_t>(kSteps));
    EXPECT_EQ(c.time_sets.at(0).file_numbers.back(), (kSteps - 1) * 10);
    EXPECT_EQ(resolve_file(c, *c.measured, kSteps - 1).filename(), "p.999990");
    const double large = fastest_parse(text);
    const double small = fastest_parse(case_with_steps(kSteps / 10));
    RecordProperty("parse_seconds", std::to_string(large));
    EXPECT_LT(large, 40.0 * small) << large << " s for 100,000 steps, " << small << " s for 10,000";
}

}  // namespace
}  // namespace granary::ensight
