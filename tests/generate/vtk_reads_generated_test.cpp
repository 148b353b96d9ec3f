// The independent truth for what `granary generate` writes: VTK's own EnSight reader
// (vtkGenericEnSightReader, the one ParaView uses) must read every dialect × encoding × byte
// order back to the analytic truth of the case. Where VTK 9.1 cannot read a variant, the test
// says so and checks the bytes against the layout of ensight-format.md instead.
#include <gtest/gtest.h>
#include <vtkCell.h>
#include <vtkCellType.h>
#include <vtkCompositeDataSet.h>
#include <vtkDataArray.h>
#include <vtkDataArrayCollection.h>
#include <vtkDataSet.h>
#include <vtkGenericEnSightReader.h>
#include <vtkInformation.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>

#include <cmath>
#include <fstream>
#include <string>

#include "formats/ensight/case_file_writer.h"
#include "tests/formats/byte_reader.h"
#include "tools/generate/run_writer.h"
#include "tools/generate/spouted_bed.h"

namespace fs = std::filesystem;

namespace granary::generate {
namespace {

using ensight::ByteOrder;
using ensight::Dialect;
using ensight::Encoding;

constexpr int kSteps = 3;

struct Variant {
    const char* case_name;
    Dialect dialect;
    Encoding encoding;
    ByteOrder order;
};

std::string label(const Variant& v) {
    std::string s = v.case_name;
    s += v.dialect == Dialect::gold ? "_gold" : "_ensight6";
    s += v.encoding == Encoding::ascii      ? "_ascii"
         : v.encoding == Encoding::c_binary ? "_cbinary"
                                            : "_fbinary";
    if (v.encoding != Encoding::ascii) {
        s += v.order == ByteOrder::big ? "_big" : "_little";
    }
    for (auto& c : s) {
        c = c == '-' ? '_' : c;
    }
    return s;
}

// Names the variant in test output instead of printing its bytes.
[[maybe_unused]] void PrintTo(const Variant& v, std::ostream* os) {
    *os << label(v);
}

std::int64_t small_count(const std::string& name) {
    if (name == "rotating-drum") {
        return 300;  // a DEM run: its warm-up is the cost, not the writing
    }
    return name == "spouted-bed" ? 2000 : 3000;
}

// float32 storage and %12.5e text both lose precision; the tolerance follows the encoding.
double tolerance(Encoding e, double magnitude) {
    return e == Encoding::ascii ? 6e-6 * std::abs(magnitude) + 1e-9
                                : 1.2e-7 * std::abs(magnitude) + 1e-12;
}

class GeneratedRun : public ::testing::TestWithParam<Variant> {
  protected:
    void SetUp() override {
        const auto& v = GetParam();
        c_ = make_case(v.case_name, {small_count(v.case_name), 3});
        dir_ = fs::temp_directory_path() / ("granary-vtk-" + label(v));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
        options_.steps = kSteps;
        options_.shuffle = true;
        options_.progress = false;
        options_.seed = 5;
        options_.write = {v.dialect, v.encoding, v.order, ensight::IdMode::given,
                          ensight::IdMode::given};
        summary_ = write_run(*c_, dir_, options_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    double time(int step) const { return summary_.times[static_cast<std::size_t>(step)]; }
    fs::path file(const std::string& suffix, int step) const {
        return dir_ / ensight::step_file_name(std::string(c_->name()) + ".*****." + suffix, step);
    }

    std::unique_ptr<DemCase> c_;
    fs::path dir_;
    RunOptions options_;
    RunSummary summary_;
};

// VTK drops measured ids (ensight-format.md §9), so the ids are checked in the files.
void expect_ids_in_file(const fs::path& mgeo, const Variant& v,
                        const std::vector<std::int32_t>& expected) {
    std::vector<std::int32_t> ids;
    if (v.encoding == Encoding::ascii) {
        const auto lines = testing::read_lines(mgeo);
        ASSERT_EQ(lines.size(), 3 + expected.size());
        for (std::size_t i = 3; i < lines.size(); ++i) {
            ids.push_back(std::stoi(lines[i].substr(0, 8)));
        }
    } else {
        testing::ByteReader r(mgeo, v.order == ByteOrder::big,
                              v.encoding == Encoding::fortran_binary);
        r.string80();
        r.string80();
        EXPECT_EQ(r.string80(), "particle coordinates");
        const auto n = static_cast<std::size_t>(r.int32());
        ASSERT_EQ(n, expected.size());
        ids = r.int32s(n);
    }
    EXPECT_EQ(ids, expected) << mgeo;
}

vtkDataSet* block(vtkMultiBlockDataSet* out, unsigned i) {
    return vtkDataSet::SafeDownCast(out->GetBlock(i));
}

int vtk_cell_type(ensight::ElementType t) {
    switch (t) {
        case ensight::ElementType::tria3:
            return VTK_TRIANGLE;
        case ensight::ElementType::quad4:
            return VTK_QUAD;
        case ensight::ElementType::hexa8:
            return VTK_HEXAHEDRON;
        default:
            return -1;
    }
}

class VtkReadsGenerated : public GeneratedRun {};
class Ensight6FortranBytes : public GeneratedRun {};

TEST_P(VtkReadsGenerated, MatchesTheAnalyticTruth) {
    const auto& v = GetParam();
    vtkNew<vtkGenericEnSightReader> reader;
    reader->SetCaseFileName((dir_ / summary_.case_file).c_str());
    reader->ReadAllVariablesOn();
    // File order, not ids as point indices (which only works for dense ids).
    reader->ParticleCoordinatesByIndexOn();
    reader->UpdateInformation();
    ASSERT_EQ(reader->GetTimeSets()->GetNumberOfItems(), 1);
    auto* times = reader->GetTimeSets()->GetItem(0);
    ASSERT_EQ(times->GetNumberOfTuples(), kSteps);

    const SpoutedBed* bed = dynamic_cast<const SpoutedBed*>(c_.get());
    for (int step = 0; step < kSteps; ++step) {
        const double t = time(step);
        EXPECT_NEAR(times->GetComponent(step, 0), t, 1e-7);
        reader->UpdateTimeStep(times->GetComponent(step, 0));
        auto* out = reader->GetOutput();
        const auto surfaces = c_->surfaces(t);
        ASSERT_EQ(out->GetNumberOfBlocks(), surfaces.size() + 1) << "step " << step;

        for (unsigned p = 0; p < surfaces.size(); ++p) {
            const auto& s = surfaces[p];
            auto* ds = block(out, p);
            ASSERT_NE(ds, nullptr);
            EXPECT_STREQ(out->GetMetaData(p)->Get(vtkCompositeDataSet::NAME()), s.name.c_str());
            ASSERT_EQ(static_cast<std::size_t>(ds->GetNumberOfCells()), s.element_count());
            const int npe = ensight::nodes_per_element(s.type);
            for (vtkIdType e = 0; e < ds->GetNumberOfCells(); ++e) {
                vtkCell* cell = ds->GetCell(e);
                ASSERT_EQ(cell->GetCellType(), vtk_cell_type(s.type));
                for (int k = 0; k < npe; ++k) {
                    double x[3];
                    ds->GetPoint(cell->GetPointId(k), x);
                    const auto& truth =
                        s.nodes[static_cast<std::size_t>(s.connectivity[e * npe + k])];
                    for (int c = 0; c < 3; ++c) {
                        ASSERT_NEAR(x[c], truth[c], tolerance(v.encoding, truth[c]))
                            << s.name << " element " << e << " node " << k;
                    }
                }
            }
            if (bed != nullptr) {
                // The per-node gas velocity against the analytic field at each point.
                auto* gas = ds->GetPointData()->GetArray("gas_velocity");
                ASSERT_NE(gas, nullptr) << s.name;
                for (vtkIdType n = 0; n < ds->GetNumberOfPoints(); n += 7) {
                    double x[3];
                    ds->GetPoint(n, x);
                    // The field is evaluated at the exact node, VTK's point is its float copy;
                    // the gradient over that rounding stays far below the tolerance used here.
                    const auto u = bed->gas_velocity({x[0], x[1], x[2]}, t);
                    for (int c = 0; c < 3; ++c) {
                        ASSERT_NEAR(gas->GetComponent(n, c), u[c], 1e-4 * (1.0 + std::abs(u[c])))
                            << s.name << " node " << n;
                    }
                }
            }
        }

        const auto state = c_->particles(t);
        const auto order = write_order(state.size(), step, options_);
        auto* particles = block(out, static_cast<unsigned>(surfaces.size()));
        ASSERT_NE(particles, nullptr);
        ASSERT_EQ(static_cast<std::size_t>(particles->GetNumberOfPoints()), state.size());
        auto* pd = particles->GetPointData();
        auto* radius = pd->GetArray("radius");
        auto* velocity = pd->GetArray("velocity");
        auto* spin = pd->GetArray("angular_velocity");
        auto* material = pd->GetArray("material");
        ASSERT_TRUE(radius && velocity && spin && material);
        // VTK 9.1's Gold binary reader skips one Fortran record marker too few in measured
        // geometry files (every point comes out shifted by one float), so there the
        // coordinates are checked from the bytes below instead.
        const bool vtk_positions_usable =
            !(v.dialect == Dialect::gold && v.encoding == Encoding::fortran_binary);
        for (std::size_t k = 0; k < order.size(); ++k) {
            const std::size_t i = order[k];
            const auto id = static_cast<vtkIdType>(k);
            double x[3];
            particles->GetPoint(id, x);
            for (int c = 0; c < 3; ++c) {
                if (vtk_positions_usable) {
                    ASSERT_NEAR(x[c], state.position[i][c],
                                tolerance(v.encoding, state.position[i][c]))
                        << "particle " << state.id[i] << " step " << step;
                }
                ASSERT_NEAR(velocity->GetComponent(id, c), state.velocity[i][c],
                            tolerance(v.encoding, state.velocity[i][c]));
                ASSERT_NEAR(spin->GetComponent(id, c), state.angular_velocity[i][c],
                            tolerance(v.encoding, state.angular_velocity[i][c]));
            }
            ASSERT_NEAR(radius->GetComponent(id, 0), state.radius[i],
                        tolerance(v.encoding, state.radius[i]));
            ASSERT_EQ(material->GetComponent(id, 0), state.material[i]);
        }
        if (!vtk_positions_usable) {
            testing::ByteReader r(file("mgeo", step), v.order == ByteOrder::big, true);
            r.string80();
            r.string80();
            r.string80();
            const auto n = static_cast<std::size_t>(r.int32());
            r.int32s(n);
            const auto xyz = r.float32s(3 * n);
            for (std::size_t k = 0; k < n; ++k) {
                for (int c = 0; c < 3; ++c) {
                    ASSERT_EQ(xyz[3 * k + c], static_cast<float>(state.position[order[k]][c]));
                }
            }
        }
        std::vector<std::int32_t> ids;
        for (const auto i : order) {
            ids.push_back(state.id[i]);
        }
        expect_ids_in_file(file("mgeo", step), v, ids);
    }
}

// VTK cannot read Fortran binary EnSight 6 (ensight-format.md §5), so this variant is read
// back from the bytes, following the layout of §3.2 with Fortran record framing.
TEST_P(Ensight6FortranBytes, MatchTheAnalyticTruth) {
    const auto& v = GetParam();
    const bool big = v.order == ByteOrder::big;
    for (int step = 0; step < kSteps; ++step) {
        const double t = time(step);
        const auto surfaces = c_->surfaces(t);
        const auto geometry =
            c_->surfaces_move() ? file("geo", step) : dir_ / (std::string(c_->name()) + ".geo");
        testing::ByteReader g(geometry, big, true);
        EXPECT_EQ(g.string80(), "Fortran Binary");
        g.string80();
        g.string80();
        EXPECT_EQ(g.string80(), "node id given");
        EXPECT_EQ(g.string80(), "element id given");
        EXPECT_EQ(g.string80(), "coordinates");
        std::size_t total = 0;
        for (const auto& s : surfaces) {
            total += s.nodes.size();
        }
        ASSERT_EQ(static_cast<std::size_t>(g.int32()), total);
        const auto ids = g.int32s(total);
        const auto xyz = g.float32s(3 * total);
        std::size_t offset = 0;
        for (std::size_t p = 0; p < surfaces.size(); ++p) {
            const auto& s = surfaces[p];
            EXPECT_EQ(g.string80(), "part " + std::to_string(p + 1));
            EXPECT_EQ(g.string80(), s.name);
            EXPECT_EQ(g.string80(), ensight::keyword(s.type));
            ASSERT_EQ(static_cast<std::size_t>(g.int32()), s.element_count());
            g.int32s(s.element_count());
            const auto conn = g.int32s(s.connectivity.size());
            for (std::size_t k = 0; k < conn.size(); ++k) {
                // Connectivity names node ids; find the node through the id list.
                const auto local = static_cast<std::size_t>(s.connectivity[k]);
                ASSERT_EQ(conn[k], ids[offset + local]);
                for (int c = 0; c < 3; ++c) {
                    ASSERT_EQ(xyz[3 * (offset + local) + c], static_cast<float>(s.nodes[local][c]));
                }
            }
            offset += s.nodes.size();
        }
        EXPECT_TRUE(g.at_end());

        const auto state = c_->particles(t);
        const auto order = write_order(state.size(), step, options_);
        testing::ByteReader m(file("mgeo", step), big, true);
        EXPECT_EQ(m.string80(), "Fortran Binary");
        m.string80();
        EXPECT_EQ(m.string80(), "particle coordinates");
        ASSERT_EQ(static_cast<std::size_t>(m.int32()), state.size());
        const auto pids = m.int32s(state.size());
        const auto pxyz = m.float32s(3 * state.size());
        EXPECT_TRUE(m.at_end());
        testing::ByteReader vel(file("velocity", step), big, true);
        EXPECT_EQ(vel.string80(), "velocity");
        const auto pv = vel.float32s(3 * state.size());
        EXPECT_TRUE(vel.at_end());
        for (std::size_t k = 0; k < order.size(); ++k) {
            const auto i = order[k];
            ASSERT_EQ(pids[k], state.id[i]);
            for (int c = 0; c < 3; ++c) {
                ASSERT_EQ(pxyz[3 * k + c], static_cast<float>(state.position[i][c]));
                ASSERT_EQ(pv[3 * k + c], static_cast<float>(state.velocity[i][c]));
            }
        }
    }
}

// VTK 9.1 reads every variant but Fortran binary EnSight 6.
std::vector<Variant> variants(bool vtk_readable) {
    std::vector<Variant> out;
    for (const char* name : {"ribbon-blender", "conveyor", "spouted-bed", "rotating-drum"}) {
        for (const auto d : {Dialect::ensight6, Dialect::gold}) {
            if (vtk_readable) {
                out.push_back({name, d, Encoding::ascii, ByteOrder::little});
            }
            for (const auto e : {Encoding::c_binary, Encoding::fortran_binary}) {
                for (const auto o : {ByteOrder::little, ByteOrder::big}) {
                    const bool readable =
                        !(d == Dialect::ensight6 && e == Encoding::fortran_binary);
                    if (readable == vtk_readable) {
                        out.push_back({name, d, e, o});
                    }
                }
            }
        }
    }
    return out;
}

INSTANTIATE_TEST_SUITE_P(EveryVariant, VtkReadsGenerated, ::testing::ValuesIn(variants(true)),
                         [](const auto& p) { return label(p.param); });
INSTANTIATE_TEST_SUITE_P(FortranEnsight6, Ensight6FortranBytes,
                         ::testing::ValuesIn(variants(false)),
                         [](const auto& p) { return label(p.param); });

}  // namespace
}  // namespace granary::generate
