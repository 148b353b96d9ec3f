// Our EnSight reader against VTK's own (vtkGenericEnSightReader, as in ParaView), on every real
// sample in ../shared/ensight-samples and on every `granary generate` variant: same cells with
// the same corner coordinates, same node and element values at the same corners, same
// particles and particle values. Where VTK 9.1 is known to be wrong or unable
// (ensight-format.md §9), the test says so and leaves that part to the file's own truth,
// which the reader tests check.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <vtkCell.h>
#include <vtkCellData.h>
#include <vtkCompositeDataSet.h>
#include <vtkDataArray.h>
#include <vtkDataArrayCollection.h>
#include <vtkGenericEnSightReader.h>
#include <vtkInformation.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkUnstructuredGrid.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "formats/ensight/ensight_run.h"
#include "tests/support/mismatches.h"
#include "tests/support/skip_policy.h"
#include "tools/generate/dem_case.h"
#include "tools/generate/run_writer.h"

namespace fs = std::filesystem;

namespace granary::ensight {
namespace {

const fs::path kSamples = GRANARY_SAMPLES_DIR;
using testing::Mismatches;

bool close(double a, double b) {
    return std::abs(a - b) <= 1e-5 * (1.0 + std::abs(b));
}

// VTK stores a symmetric tensor as xx yy zz xy yz xz; EnSight (and Granary) as
// 11 22 33 12 13 23 (ensight-format.md §7.2), so VTK's components 4 and 5 are our 5 and 4.
std::size_t ours_component(int components, int vtk_component) {
    constexpr std::size_t kSymmetric[6] = {0, 1, 2, 3, 5, 4};
    return components == 6 ? kSymmetric[vtk_component] : static_cast<std::size_t>(vtk_component);
}

// Element types whose corner order VTK 9.1 changes: bar3 (VTK puts the middle node last) and
// the wedges (VTK 9.1's penta6 order was wrong until 2026, format notes §9). For these the
// corners are compared as a set.
bool vtk_reorders(ElementType t) {
    return t == ElementType::bar3 || t == ElementType::penta6 || t == ElementType::penta15;
}

// VTK's array for one of our node or element variables on one part, and which of its components
// holds our component 0.
struct VtkArray {
    const VariableData* ours = nullptr;
    vtkDataArray* array = nullptr;
    int first_component = 0;
};

// Where VTK keeps our variable `name`: under the same name, except that VTK reads a complex
// scalar X as one two-component array X (real, imaginary) where we read two scalars X_r and X_i
// (complex vectors VTK reads as X_r and X_i, as we do).
std::pair<std::string, int> vtk_name(const CaseDefinition& d, const std::string& name) {
    for (const auto& e : d.variables) {
        if (e.shape == VariableShape::complex_scalar && name == e.name + "_r") {
            return {e.name, 0};
        }
        if (e.shape == VariableShape::complex_scalar && name == e.name + "_i") {
            return {e.name, 1};
        }
    }
    return {name, 0};
}

bool all_undefined(const std::vector<float>& values) {
    return std::all_of(values.begin(), values.end(), [](float v) { return std::isnan(v); });
}

// VTK's arrays for our variables at `location` on part `p`. A variable must have its array, of
// the same number of components, unless it is undefined on the whole part (every value NaN:
// VTK then makes no array for that part, and there is nothing to compare).
std::vector<VtkArray> vtk_arrays(const EnsightRun& run, const StepData& ours, std::size_t p,
                                 VariableLocation location, vtkDataSetAttributes* theirs,
                                 Mismatches& bad) {
    std::vector<VtkArray> out;
    for (const auto& v : ours.variables) {
        if (v.location != location || p >= v.part_values.size() || v.part_values[p].empty()) {
            continue;
        }
        const auto [name, first] = vtk_name(run.definition(), v.name);
        vtkDataArray* a = theirs->GetArray(name.c_str());
        if (a == nullptr) {
            bad.check(all_undefined(v.part_values[p]),
                      fmt::format("VTK has no array '{}' for our variable {} on part {}", name,
                                  v.name, p));
            continue;
        }
        const int components = first + v.components;
        bad.check(name == v.name ? a->GetNumberOfComponents() == v.components
                                 : a->GetNumberOfComponents() == 2,
                  fmt::format("VTK's array '{}' has {} components for our {} with {}", name,
                              a->GetNumberOfComponents(), v.name, v.components));
        if (a->GetNumberOfComponents() >= components) {
            out.push_back({&v, a, first});
        }
    }
    return out;
}

struct Expectation {
    /// VTK 9.1 misreads Fortran measured geometry (coordinates shifted by one record marker).
    bool vtk_particle_positions = true;
};

// Compares one step; returns the number of values compared, so a test can insist on work done.
std::size_t compare_step(const EnsightRun& run, vtkGenericEnSightReader* reader, std::size_t step,
                         const Expectation& e, const std::string& where) {
    const auto ours = run.load(step);
    // VTK keeps times as floats and takes the first step at or after the time asked for, so it
    // is asked for its own value nearest to ours.
    double vtk_time = run.times()[step];
    double best = 1e300;
    auto* sets = reader->GetTimeSets();
    for (int i = 0; sets != nullptr && i < sets->GetNumberOfItems(); ++i) {
        for (vtkIdType k = 0; k < sets->GetItem(i)->GetNumberOfTuples(); ++k) {
            const double t = sets->GetItem(i)->GetComponent(k, 0);
            if (std::abs(t - run.times()[step]) < best) {
                best = std::abs(t - run.times()[step]);
                vtk_time = t;
            }
        }
    }
    reader->UpdateTimeStep(vtk_time);
    vtkMultiBlockDataSet* out = reader->GetOutput();
    std::size_t compared = 0;
    Mismatches bad(where);

    // VTK's unstructured blocks, in file order, are our parts; structured blocks we do not read.
    std::vector<vtkUnstructuredGrid*> grids;
    vtkPolyData* particles = nullptr;
    for (unsigned i = 0; i < out->GetNumberOfBlocks(); ++i) {
        if (auto* g = vtkUnstructuredGrid::SafeDownCast(out->GetBlock(i))) {
            grids.push_back(g);
        } else if (auto* p = vtkPolyData::SafeDownCast(out->GetBlock(i))) {
            particles = p;
        }
    }
    const auto& parts = ours.geometry ? ours.geometry->parts : std::vector<Part>{};
    EXPECT_EQ(grids.size(), parts.size()) << where;
    for (std::size_t p = 0; p < std::min(grids.size(), parts.size()); ++p) {
        const auto& part = parts[p];
        vtkUnstructuredGrid* g = grids[p];
        const auto node_arrays =
            vtk_arrays(run, ours, p, VariableLocation::node, g->GetPointData(), bad);
        const auto element_arrays =
            vtk_arrays(run, ours, p, VariableLocation::element, g->GetCellData(), bad);
        std::size_t cells = 0;
        for (const auto& b : part.blocks) {
            cells += b.element_count();
        }
        EXPECT_EQ(static_cast<std::size_t>(g->GetNumberOfCells()), cells)
            << where << " part " << part.name;
        // Corner by corner for the fixed-size types: VTK cell k is our k-th element.
        vtkIdType cell = 0;
        for (const auto& b : part.blocks) {
            const int npe = nodes_per_element(b.type);
            for (std::size_t el = 0; el < b.element_count(); ++el, ++cell) {
                if (npe == 0 || cell >= g->GetNumberOfCells()) {
                    continue;
                }
                vtkCell* c = g->GetCell(cell);
                if (c->GetNumberOfPoints() != npe) {
                    continue;  // VTK maps some quadratic types differently; counts checked above
                }
                if (vtk_reorders(b.type)) {
                    std::vector<std::array<double, 3>> theirs, mine;
                    for (int k = 0; k < npe; ++k) {
                        double x[3];
                        g->GetPoint(c->GetPointId(k), x);
                        theirs.push_back({x[0], x[1], x[2]});
                        const auto local = static_cast<std::size_t>(b.connectivity[el * npe + k]);
                        mine.push_back({part.x[local], part.y[local], part.z[local]});
                    }
                    std::sort(theirs.begin(), theirs.end());
                    std::sort(mine.begin(), mine.end());
                    bool same = true;
                    for (int k = 0; k < npe; ++k) {
                        for (int d = 0; d < 3; ++d) {
                            same = same && close(theirs[k][d], mine[k][d]);
                        }
                    }
                    bad.check(same, fmt::format("part {} {} element {}: corner sets differ",
                                                part.name, keyword(b.type), el));
                    ++compared;
                    continue;
                }
                for (int k = 0; k < npe; ++k) {
                    const auto local = static_cast<std::size_t>(b.connectivity[el * npe + k]);
                    const vtkIdType vid = c->GetPointId(k);
                    double x[3];
                    g->GetPoint(vid, x);
                    bad.check(close(x[0], part.x[local]) && close(x[1], part.y[local]) &&
                                  close(x[2], part.z[local]),
                              fmt::format("part {} {} element {} corner {}: VTK ({}, {}, {}), "
                                          "ours ({}, {}, {})",
                                          part.name, keyword(b.type), el, k, x[0], x[1], x[2],
                                          part.x[local], part.y[local], part.z[local]));
                    ++compared;
                    for (const auto& [vp, a, first] : node_arrays) {
                        const auto& v = *vp;
                        for (int comp = 0; comp < v.components; ++comp) {
                            const float mine =
                                v.part_values[p][local * static_cast<std::size_t>(v.components) +
                                                 ours_component(v.components, comp)];
                            if (std::isnan(mine)) {
                                continue;  // undefined here; VTK has no way to say so
                            }
                            const double theirs = a->GetComponent(vid, first + comp);
                            bad.check(close(theirs, mine),
                                      fmt::format("{} component {} at part {} node {}: VTK {}, "
                                                  "ours {}",
                                                  v.name, comp, part.name, local, theirs, mine));
                            ++compared;
                        }
                    }
                }
                for (const auto& [vp, a, first] : element_arrays) {
                    const auto& v = *vp;
                    for (int comp = 0; comp < v.components; ++comp) {
                        const auto index = static_cast<std::size_t>(cell) *
                                               static_cast<std::size_t>(v.components) +
                                           ours_component(v.components, comp);
                        const float mine = v.part_values[p][index];
                        if (!std::isnan(mine)) {
                            const double theirs = a->GetComponent(cell, first + comp);
                            bad.check(close(theirs, mine),
                                      fmt::format("{} component {} at element {}: VTK {}, ours {}",
                                                  v.name, comp, cell, theirs, mine));
                            ++compared;
                        }
                    }
                }
            }
        }
    }

    if (ours.particles) {
        EXPECT_NE(particles, nullptr) << where;
        if (particles != nullptr) {
            const auto& m = *ours.particles;
            EXPECT_EQ(static_cast<std::size_t>(particles->GetNumberOfPoints()), m.count()) << where;
            const auto n = std::min<std::size_t>(m.count(), particles->GetNumberOfPoints());
            for (std::size_t i = 0; i < n && e.vtk_particle_positions; ++i) {
                double x[3];
                particles->GetPoint(static_cast<vtkIdType>(i), x);
                for (int c = 0; c < 3; ++c) {
                    bad.check(close(x[c], m.xyz[3 * i + c]), fmt::format("particle {}", i));
                }
                ++compared;
            }
            for (const auto& v : ours.variables) {
                if (v.location != VariableLocation::measured_node) {
                    continue;
                }
                vtkDataArray* a = particles->GetPointData()->GetArray(v.name.c_str());
                EXPECT_NE(a, nullptr) << where << " " << v.name;
                if (a == nullptr) {
                    continue;
                }
                for (std::size_t i = 0; i < n; ++i) {
                    for (int c = 0; c < v.components; ++c) {
                        EXPECT_TRUE(
                            close(a->GetComponent(static_cast<vtkIdType>(i), c),
                                  v.particle_values[i * static_cast<std::size_t>(v.components) +
                                                    static_cast<std::size_t>(c)]))
                            << where << " " << v.name << " particle " << i;
                        ++compared;
                    }
                }
            }
        }
    }
    return compared;
}

std::size_t compare_run(const fs::path& case_file, const Expectation& e, std::size_t max_steps,
                        const fs::path& vtk_case_file = {}) {
    const auto run = EnsightRun::open(case_file);
    vtkNew<vtkGenericEnSightReader> reader;
    reader->SetCaseFileName((vtk_case_file.empty() ? case_file : vtk_case_file).c_str());
    reader->ReadAllVariablesOn();
    reader->ParticleCoordinatesByIndexOn();
    reader->UpdateInformation();
    std::size_t compared = 0;
    const std::size_t steps = std::min(run.step_count(), max_steps);
    for (std::size_t s = 0; s < steps; ++s) {
        compared += compare_step(run, reader, s, e,
                                 case_file.filename().string() + " step " + std::to_string(s));
    }
    return compared;
}

// VTK 9.1 cannot open two of the samples: a `#` comment after `type: ensight gold` (engold:
// "Error determining EnSightVersion") and double-quoted file names (fixed in VTK in 2023). For
// those, VTK reads a copy of the case file with that one thing removed, beside links to the
// same data files, and our reader reads the original.
fs::path vtk_readable_copy(const fs::path& case_file) {
    const auto dir = fs::temp_directory_path() / ("granary-vtkcopy-" + case_file.stem().string());
    fs::remove_all(dir);
    fs::create_directories(dir);
    for (const auto& entry : fs::directory_iterator(case_file.parent_path())) {
        fs::create_symlink(entry.path(), dir / entry.path().filename());
    }
    std::ifstream in(case_file);
    std::string text;
    for (std::string line; std::getline(in, line);) {
        if (const auto hash = line.find('#'); hash != std::string::npos && hash > 0) {
            line.resize(hash);
        }
        line.erase(std::remove(line.begin(), line.end(), '"'), line.end());
        text += line + "\n";
    }
    const auto copy = dir / ("vtk-" + case_file.filename().string());
    std::ofstream(copy) << text;
    return copy;
}

struct Sample {
    const char* path;
    std::size_t steps;
    bool vtk_needs_clean_case = false;
};

class Samples : public ::testing::TestWithParam<Sample> {};

TEST_P(Samples, DecodeLikeVtk) {
    if (!fs::exists(kSamples)) {
        GRANARY_SKIP_UNLESS_REQUIRED("the samples folder " + kSamples.string() + " is absent");
    }
    const auto path = kSamples / GetParam().path;
    const auto vtk_case = GetParam().vtk_needs_clean_case ? vtk_readable_copy(path) : fs::path{};
    const auto compared = compare_run(path, {}, GetParam().steps, vtk_case);
    EXPECT_GT(compared, 0u);
}

// Every sample with unstructured parts. Left out, with the reason: dummy_case_file/* (case-file
// tests only, their data files are not there); naca, office*, RectGrid* (structured `block`
// parts only, which Granary reports as unsupported: see geometry_reader_test).
INSTANTIATE_TEST_SUITE_P(
    RealFiles, Samples,
    ::testing::Values(
        Sample{"vtkdata-blow/blow1_ascii.case", 2}, Sample{"vtkdata-blow/blow1_bin.case", 2},
        Sample{"vtkdata-blow/blow2_ascii.case", 2}, Sample{"vtkdata-blow/blow2_bin.case", 2},
        Sample{"vtkdata-blow/blow3_bin.case", 2}, Sample{"vtkdata-blow/blow4_bin.case", 2},
        Sample{"vtkdata-blow/blow5_ascii.case", 1},
        Sample{"vtkdata-elements-manual/elements6.case", 1},
        Sample{"vtkdata-elements-manual/elements.case", 1},
        Sample{"vtkdata-elements-manual/manual-example/en6.case", 1},
        Sample{"vtkdata-elements-manual/manual-example/engold.case", 1, true},
        Sample{"vtkdata-misc/TEST.case", 1}, Sample{"vtkdata-misc/TEST_bin.case", 1},
        Sample{"vtkdata-misc/LShape.case", 3}, Sample{"covise-tiny-ens6/TINY.CASE", 1},
        Sample{"pyensight-guard-rail/crash.case", 3},
        Sample{"ensight-reader-casefiles/cavity/cavity.case", 2},
        Sample{"ensight-reader-casefiles/cavity/cavity_with_quotes_in_filenames.case", 2, true},
        Sample{"ensight-reader-casefiles/cell_types/cell_types.case", 1},
        Sample{"ensight-reader-casefiles/geometry_shapes/case/geometry_shapes.case", 1},
        Sample{"ensight-reader-casefiles/sphere/sphere.case", 1}),
    [](const auto& p) {
        std::string name = fs::path(p.param.path).stem().string();
        for (auto& c : name) {
            c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
        }
        return name;
    });

struct Generated {
    const char* name;
    Dialect dialect;
    Encoding encoding;
    ByteOrder order;
};

class GeneratedRuns : public ::testing::TestWithParam<Generated> {};

TEST_P(GeneratedRuns, DecodeLikeVtk) {
    const auto& g = GetParam();
    const auto c =
        generate::make_case(g.name, {g.name == std::string("spouted-bed") ? 1500 : 2500, 2});
    const auto dir = fs::temp_directory_path() /
                     fmt::format("granary-vtkcmp-{}-{}-{}-{}", g.name, static_cast<int>(g.dialect),
                                 static_cast<int>(g.encoding), static_cast<int>(g.order));
    fs::remove_all(dir);
    fs::create_directories(dir);
    generate::RunOptions o;
    o.steps = 2;
    o.shuffle = true;
    o.progress = false;
    o.write = {g.dialect, g.encoding, g.order, IdMode::given, IdMode::given};
    const auto summary = generate::write_run(*c, dir, o);
    Expectation e;
    e.vtk_particle_positions =
        !(g.dialect == Dialect::gold && g.encoding == Encoding::fortran_binary);
    EXPECT_GT(compare_run(dir / summary.case_file, e, 2), 0u);
    fs::remove_all(dir);
}

std::vector<Generated> generated_variants() {
    std::vector<Generated> out;
    for (const char* name : {"ribbon-blender", "conveyor", "spouted-bed"}) {
        for (const auto d : {Dialect::ensight6, Dialect::gold}) {
            out.push_back({name, d, Encoding::ascii, ByteOrder::little});
            for (const auto e : {Encoding::c_binary, Encoding::fortran_binary}) {
                // VTK 9.1 has no Fortran EnSight 6 reader (format notes §5); the reader tests
                // check that variant against the writer's truth instead.
                if (d == Dialect::ensight6 && e == Encoding::fortran_binary) {
                    continue;
                }
                for (const auto o : {ByteOrder::little, ByteOrder::big}) {
                    out.push_back({name, d, e, o});
                }
            }
        }
    }
    return out;
}

INSTANTIATE_TEST_SUITE_P(EveryVariant, GeneratedRuns, ::testing::ValuesIn(generated_variants()),
                         [](const auto& p) {
                             std::string s = p.param.name;
                             s += p.param.dialect == Dialect::gold ? "_gold" : "_ensight6";
                             s += p.param.encoding == Encoding::ascii      ? "_ascii"
                                  : p.param.encoding == Encoding::c_binary ? "_cbinary"
                                                                           : "_fbinary";
                             s += p.param.order == ByteOrder::big ? "_big" : "_little";
                             for (auto& ch : s) {
                                 ch = ch == '-' ? '_' : ch;
                             }
                             return s;
                         });

}  // namespace
}  // namespace granary::ensight
