// `granary pathlines` run as a user would (generate, convert, pathlines: the real binary), its
// outputs read back (the CSV parsed here, the VTP by VTK's own vtkXMLPolyDataReader) and every
// sample held to the generator's analytic truth: which particles are present at which sampled
// steps, each sample's step number and time, and the particle's position, radius and velocity
// there. Sub-ranges with a stride (--steps a:b --every k) too, whose step labels depend on the
// range's first step.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <vtkCallbackCommand.h>
#include <vtkCellArray.h>
#include <vtkCommand.h>
#include <vtkDataArray.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataReader.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "tests/support/child_process.h"
#include "tests/support/mismatches.h"
#include "tests/support/scratch.h"
#include "tests/support/vtp_read.h"
#include "tools/generate/dem_case.h"

namespace granary {
namespace {

namespace fs = std::filesystem;
using testing::Mismatches;

// The run every test reads: a conveyor, whose particles are born and leave during the run and
// all move at belt speed or faster, so that a sample given the wrong step lies centimetres off.
constexpr const char* kCase = "conveyor";
constexpr int kParticles = 3000;
constexpr int kSteps = 10;

testing::CommandRun granary(const std::string& args) {
    return testing::run_command(std::string(GRANARY_CLI) + " " + args + " 2>&1");
}

std::string joined(const std::vector<std::string>& words) {
    std::string out;
    for (const auto& w : words) {
        if (!out.empty()) {
            out += ' ';
        }
        out += w;
    }
    return out;
}

// The store of the generated run, made once per process by the CLI.
const fs::path& store() {
    static const fs::path path = [] {
        const auto run = testing::scratch_path("run");
        auto store = testing::scratch_path("run.granary");
        fs::remove_all(run);
        fs::remove_all(store);
        const auto g = granary(
            joined({"generate", kCase, run.string(), "--particles", std::to_string(kParticles),
                    "--steps", std::to_string(kSteps), "--quiet"}));
        EXPECT_EQ(g.rc, 0) << g.output;
        const auto c = granary(joined({"convert", (run / (std::string(kCase) + ".case")).string(),
                                       store.string(), "--quiet"}));
        EXPECT_EQ(c.rc, 0) << c.output;
        return store;
    }();
    return path;
}

// One sample of a line: what the outputs hold and the truth is computed for.
struct Sample {
    std::uint64_t id = 0;
    std::size_t step = 0;
    double time = 0.0;
    std::array<double, 3> xyz{};
    double radius = 0.0;
    std::array<double, 3> velocity{};
};

using Line = std::vector<Sample>;

// The generator's particles at steps first, first + every, … ≤ last, keyed by (id, step). The
// run's step k is at time k·dt (dt: the case's default, which `granary generate` uses).
std::map<std::pair<std::uint64_t, std::size_t>, Sample> truth(std::size_t first, std::size_t last,
                                                              std::size_t every) {
    const auto c = generate::make_case(kCase, {kParticles, 1});
    std::map<std::pair<std::uint64_t, std::size_t>, Sample> out;
    for (std::size_t step = first; step <= last; step += every) {
        const double t = static_cast<double>(step) * c->default_dt();
        const auto s = c->particles(t);
        for (std::size_t i = 0; i < s.size(); ++i) {
            Sample m;
            m.id = static_cast<std::uint64_t>(s.id[i]);
            m.step = step;
            m.time = t;
            m.xyz = {s.position[i].x, s.position[i].y, s.position[i].z};
            m.radius = s.radius[i];
            m.velocity = {s.velocity[i].x, s.velocity[i].y, s.velocity[i].z};
            out[{m.id, step}] = m;
        }
    }
    return out;
}

// Outputs hold floats: a value read back may differ from the double truth by its rounding.
bool near(double got, double want) {
    return std::abs(got - want) <= 1e-6 * std::max(1.0, std::abs(want));
}

std::string describe(const Sample& s) {
    std::ostringstream o;
    o.precision(9);
    o << "id " << s.id << " step " << s.step << " time " << s.time << " at (" << s.xyz[0] << ", "
      << s.xyz[1] << ", " << s.xyz[2] << ") radius " << s.radius << " velocity (" << s.velocity[0]
      << ", " << s.velocity[1] << ", " << s.velocity[2] << ")";
    return o.str();
}

bool same_sample(const Sample& got, const Sample& want) {
    bool same = got.id == want.id && got.step == want.step && near(got.time, want.time) &&
                near(got.radius, want.radius);
    for (int a = 0; a < 3; ++a) {
        same = same && near(got.xyz[a], want.xyz[a]) && near(got.velocity[a], want.velocity[a]);
    }
    return same;
}

// What `granary pathlines` is asked for.
struct Request {
    std::size_t first = 0;
    std::size_t last = kSteps - 1;
    std::size_t every = 1;
    std::vector<std::uint64_t> ids;  ///< empty: --all
};

// Every line's samples against the truth at steps first, first + every, … ≤ last: each one is
// the true particle at its step; a line is one particle's consecutive sampled steps while it is
// present; and every true (particle, sampled step) of the chosen particles is on exactly one line.
void expect_truth(const std::vector<Line>& lines, const Request& q, const std::string& where) {
    const auto& ids = q.ids;
    auto want = truth(q.first, q.last, q.every);
    if (!ids.empty()) {
        std::erase_if(want, [&](const auto& kv) {
            return std::find(ids.begin(), ids.end(), kv.first.first) == ids.end();
        });
    }
    Mismatches bad(where);
    std::size_t samples = 0;
    for (const auto& line : lines) {
        for (std::size_t k = 0; k < line.size(); ++k) {
            const Sample& got = line[k];
            ++samples;
            if (k > 0) {
                bad.check(got.id == line[0].id && got.step == line[k - 1].step + q.every,
                          "line breaks between " + describe(line[k - 1]) + " and " + describe(got));
            }
            const auto it = want.find({got.id, got.step});
            if (it == want.end()) {
                bad.check(false, "no such particle at that step in the truth: " + describe(got));
                continue;
            }
            bad.check(same_sample(got, it->second),
                      "got " + describe(got) + ", truth " + describe(it->second));
            want.erase(it);  // a second sample of the same particle and step is then reported
        }
    }
    EXPECT_TRUE(want.empty()) << where << ": " << want.size() << " true samples missing, e.g. "
                              << (want.empty() ? "" : describe(want.begin()->second));
    EXPECT_GE(samples, q.ids.empty() ? 1000u : 5u) << where << ": too few samples to judge";
}

std::vector<std::string> split(const std::string& text, char sep) {
    std::vector<std::string> out;
    std::stringstream in(text);
    for (std::string word; std::getline(in, word, sep);) {
        out.push_back(word);
    }
    return out;
}

// The CSV's rows as lines: a line is a run of rows of one particle (the sink writes each line's
// rows together).
std::vector<Line> read_csv(const fs::path& path) {
    std::ifstream in(path);
    std::string header;
    std::getline(in, header);
    EXPECT_EQ(header, "id,step,time,x,y,z,radius,velocity_0,velocity_1,velocity_2") << path;
    std::vector<Line> lines;
    for (std::string row; std::getline(in, row);) {
        const auto f = split(row, ',');
        if (f.size() != 10) {
            ADD_FAILURE() << path << ": row '" << row << "' has " << f.size() << " fields";
            continue;
        }
        Sample s;
        s.id = std::stoull(f[0]);
        s.step = std::stoull(f[1]);
        s.time = std::stod(f[2]);
        s.xyz = {std::stod(f[3]), std::stod(f[4]), std::stod(f[5])};
        s.radius = std::stod(f[6]);
        s.velocity = {std::stod(f[7]), std::stod(f[8]), std::stod(f[9])};
        const bool continues =
            !lines.empty() && lines.back().back().id == s.id && lines.back().back().step < s.step;
        if (!continues) {
            lines.emplace_back();
        }
        lines.back().push_back(s);
    }
    return lines;
}

vtkDataArray* point_array(vtkPolyData* data, const char* name, int components) {
    vtkDataArray* a = data->GetPointData()->GetArray(name);
    EXPECT_NE(a, nullptr) << "no point array '" << name << "'";
    if (a != nullptr) {
        EXPECT_EQ(a->GetNumberOfComponents(), components) << name;
        EXPECT_EQ(a->GetNumberOfTuples(), data->GetNumberOfPoints()) << name;
    }
    return a;
}

// The VTP's polylines, read by VTK: one line per cell, its points in order.
std::vector<Line> read_vtp(const fs::path& path) {
    const auto polydata = testing::read_vtp_with_vtk(path);
    vtkPolyData* data = polydata.Get();
    vtkDataArray* ids = point_array(data, "id", 1);
    vtkDataArray* steps = point_array(data, "step", 1);
    vtkDataArray* times = point_array(data, "time", 1);
    vtkDataArray* radius = point_array(data, "radius", 1);
    vtkDataArray* velocity = point_array(data, "velocity", 3);
    std::vector<Line> lines;
    if (ids == nullptr || steps == nullptr || times == nullptr || radius == nullptr ||
        velocity == nullptr) {
        return lines;
    }
    EXPECT_EQ(data->GetNumberOfCells(), data->GetNumberOfLines()) << "only polylines expected";
    vtkCellArray* cells = data->GetLines();
    vtkNew<vtkIdList> points;
    for (vtkIdType c = 0; c < cells->GetNumberOfCells(); ++c) {
        cells->GetCellAtId(c, points);
        Line line;
        for (vtkIdType k = 0; k < points->GetNumberOfIds(); ++k) {
            const vtkIdType p = points->GetId(k);
            Sample s;
            // IDs and steps are integers far below 2^53: exact as doubles.
            s.id = static_cast<std::uint64_t>(ids->GetComponent(p, 0));
            s.step = static_cast<std::size_t>(steps->GetComponent(p, 0));
            s.time = times->GetComponent(p, 0);
            data->GetPoint(p, s.xyz.data());
            s.radius = radius->GetComponent(p, 0);
            for (int a = 0; a < 3; ++a) {
                s.velocity[static_cast<std::size_t>(a)] = velocity->GetComponent(p, a);
            }
            line.push_back(s);
        }
        lines.push_back(std::move(line));
    }
    return lines;
}

std::string pathlines_args(const Request& q, const fs::path& out) {
    std::string args = "pathlines " + store().string();
    if (q.ids.empty()) {
        args += " --all";
    } else {
        args += " --ids ";
        for (std::size_t i = 0; i < q.ids.size(); ++i) {
            if (i > 0) {
                args += ',';
            }
            args += std::to_string(q.ids[i]);
        }
    }
    args += " --steps " + std::to_string(q.first) + ":" + std::to_string(q.last);
    args += " --every " + std::to_string(q.every);
    return args + " --attributes radius,velocity --quiet -o " + out.string();
}

void expect_both_outputs_true(const Request& q, const std::string& name) {
    for (const char* extension : {".csv", ".vtp"}) {
        const auto out = testing::scratch_path(name + extension);
        const auto r = granary(pathlines_args(q, out));
        ASSERT_EQ(r.rc, 0) << pathlines_args(q, out) << "\n" << r.output;
        const auto lines = std::string(extension) == ".csv" ? read_csv(out) : read_vtp(out);
        expect_truth(lines, q, out.filename().string());
    }
}

// The IDs of three particles: one present over the whole range, one born in it, one that leaves
// in it (the conveyor has all three).
std::vector<std::uint64_t> three_kinds(std::size_t first, std::size_t last) {
    const auto c = generate::make_case(kCase, {kParticles, 1});
    const auto ids_at = [&](std::size_t step) {
        return c->particles(static_cast<double>(step) * c->default_dt()).id;
    };
    const auto a = ids_at(first);
    const auto b = ids_at(last);
    const auto in = [](const std::vector<std::int32_t>& v, std::int32_t id) {
        return std::find(v.begin(), v.end(), id) != v.end();
    };
    const auto stays = std::find_if(a.begin(), a.end(), [&](auto id) { return in(b, id); });
    const auto born = std::find_if(b.begin(), b.end(), [&](auto id) { return !in(a, id); });
    const auto leaves = std::find_if(a.begin(), a.end(), [&](auto id) { return !in(b, id); });
    if (stays == a.end() || born == b.end() || leaves == a.end()) {
        return {};
    }
    return {static_cast<std::uint64_t>(*stays), static_cast<std::uint64_t>(*born),
            static_cast<std::uint64_t>(*leaves)};
}

TEST(PathlinesCli, EveryParticleOverEveryStepIsTheGeneratorsTruth) {
    expect_both_outputs_true({}, "all");
}

TEST(PathlinesCli, ASubRangeWithAStrideIsLabelledWithTheStoresStepsAndTimes) {
    // Steps 3, 5, 7, 9: labels and times relative to step 0, never to the range's first step.
    expect_both_outputs_true({.first = 3, .last = 9, .every = 2, .ids = {}}, "stride");
}

TEST(PathlinesCli, ASubRangeOfEveryStepIsLabelledWithTheStoresSteps) {
    expect_both_outputs_true({.first = 2, .last = 6, .every = 1, .ids = {}}, "range");
}

TEST(PathlinesCli, ChosenParticlesThatStayAreBornOrLeaveFollowTheirTruth) {
    const auto ids = three_kinds(1, 9);
    ASSERT_EQ(ids.size(), 3u) << "the conveyor should have particles that stay, come and go";
    // Steps 1, 5, 9 only.
    expect_both_outputs_true({.first = 1, .last = 9, .every = 4, .ids = ids}, "ids");
}

// A box that holds no particle: both files are still written, and valid.
TEST(PathlinesCli, ABoxWithNoParticlesGivesValidEmptyFiles) {
    for (const char* extension : {".csv", ".vtp"}) {
        const auto out = testing::scratch_path(std::string("nothing") + extension);
        const std::string args =
            "pathlines " + store().string() +
            " --select box:10,10,10,11,11,11@3 --attributes radius,velocity -o " + out.string();
        const auto r = granary(args);
        ASSERT_EQ(r.rc, 0) << args << "\n" << r.output;
        EXPECT_NE(r.output.find("0 lines of 0 particles, 0 points"), std::string::npos) << r.output;
        if (std::string(extension) == ".csv") {
            EXPECT_TRUE(read_csv(out).empty());
            continue;
        }
        const auto data = testing::read_vtp_with_vtk(out);
        EXPECT_EQ(data->GetNumberOfPoints(), 0);
        EXPECT_EQ(data->GetNumberOfLines(), 0);
        EXPECT_TRUE(read_vtp(out).empty());
    }
}

// The disk fills up half-way through: the shell lets the command write at most 64 KiB to a file
// (SIGXFSZ ignored, so the write fails instead of killing it). The command fails naming the file
// and the reason, and leaves neither the file nor its temporary.
TEST(PathlinesCli, AWriteThatFailsHalfWayLeavesNothing) {
    const auto dir = testing::scratch_path("full-disk");
    fs::create_directories(dir);
    for (const char* extension : {".csv", ".vtp"}) {
        const auto out = dir / (std::string("all") + extension);
        const auto r = testing::run_command(
            "trap '' XFSZ; ulimit -f 64; " + std::string(GRANARY_CLI) + " pathlines " +
            store().string() + " --all --quiet -o " + out.string() + " 2>&1");
        EXPECT_EQ(r.rc, 1) << r.output;
        EXPECT_NE(r.output.find("File too large"), std::string::npos) << r.output;
        EXPECT_NE(r.output.find(dir.string()), std::string::npos) << r.output;
    }
    EXPECT_TRUE(fs::is_empty(dir)) << "a file or temporary was left behind";
}

}  // namespace
}  // namespace granary
