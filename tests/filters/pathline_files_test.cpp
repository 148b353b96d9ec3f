// The pathline files against a store written here from known samples: the .vtp read back by
// VTK's own vtkXMLPolyDataReader, the .csv parsed back here, every value compared bit for bit
// with the sample it came from. The particles enter late, leave early or vanish for a few steps
// and come back (so one particle gives several lines), the rows are in another order every step,
// and the store spans two chunks. Also: a selection of no samples gives valid empty files, and
// an error in the middle of writing leaves nothing under the output's name or beside it.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkIdList.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "core/error.h"
#include "filters/pathlines/csv_sink.h"
#include "filters/pathlines/pathlines.h"
#include "filters/pathlines/vtp_sink.h"
#include "formats/store/store_reader.h"
#include "formats/store/store_writer.h"
#include "tests/support/scratch.h"
#include "tests/support/vtp_read.h"

namespace granary {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kParticles = 2500;
constexpr std::size_t kSteps = 12;  // two chunks of the default 8 steps

std::uint64_t id_of(std::size_t i) {
    return 1000 + 7 * i;
}

// Who is where: some enter late, some leave early, some vanish at steps 4 and 5 and return,
// and every 50th is never there at all.
bool present(std::size_t i, std::size_t step) {
    if (i % 50 == 49) {
        return false;
    }
    if (i % 3 == 0 && step < i % 5) {
        return false;
    }
    if (i % 4 == 1 && step > 8) {
        return false;
    }
    return !(i % 7 == 2 && (step == 4 || step == 5));
}

double time_of(std::size_t step) {
    return 0.0125 * static_cast<double>(step) + 1e-7 * static_cast<double>(step * step);
}

// The sample of particle i at a step: x y z, radius, velocity x y z. Values with nine
// significant digits, and a few that text formatting gets wrong easily.
std::array<float, 7> sample(std::size_t i, std::size_t step) {
    const auto a = static_cast<double>(i);
    const auto s = static_cast<double>(step);
    std::array<float, 7> v{static_cast<float>(std::sin(a * 0.37 + s * 0.11) * 0.123456789),
                           static_cast<float>(std::cos(a * 0.13 - s) * 1.5e-3),
                           static_cast<float>(a * 1e-4 + s * 0.25),
                           static_cast<float>(1e-3 + a * 1e-9),
                           static_cast<float>(std::sin(a + s) * 3.0),
                           static_cast<float>(-s * 1e-20),
                           0.0F};
    if (i == 3) {
        v[6] = std::numeric_limits<float>::denorm_min();
    } else if (i == 4) {
        v[6] = -0.0F;
    } else if (i == 5) {
        v[6] = std::numeric_limits<float>::max();
    } else {
        v[6] = static_cast<float>(1.0 / (1.0 + a + s));
    }
    return v;
}

store::Manifest header() {
    store::Manifest m;
    m.generator = "pathline_files_test";
    m.ids.source = "file";
    for (const auto& [name, components] :
         {std::pair{"position", 3}, std::pair{"radius", 1}, std::pair{"velocity", 3}}) {
        store::AttributeInfo a;
        a.name = name;
        a.components = components;
        m.attributes.push_back(a);
    }
    return m;
}

// One step's particles, in a different row order every step.
store::StepContent step_content(std::size_t step) {
    store::StepContent c;
    c.particles.time = time_of(step);
    c.particles.attributes.resize(2);
    for (std::size_t k = 0; k < kParticles; ++k) {
        const std::size_t i = (k * 7 + step * 131) % kParticles;  // 7 is coprime to 2500
        if (!present(i, step)) {
            continue;
        }
        const auto v = sample(i, step);
        c.particles.ids.push_back(id_of(i));
        c.particles.position.insert(c.particles.position.end(), v.begin(), v.begin() + 3);
        c.particles.attributes[0].push_back(v[3]);
        c.particles.attributes[1].insert(c.particles.attributes[1].end(), v.begin() + 4, v.end());
    }
    return c;
}

const fs::path& store_path() {
    static const fs::path path = [] {
        fs::path p = testing::scratch_path("known.granary");
        fs::remove_all(p);
        store::StoreOptions options;
        options.steps_per_chunk = 8;
        store::StoreWriter writer(p, header(), options, false);
        for (std::size_t chunk = 0; chunk * 8 < kSteps; ++chunk) {
            std::vector<store::StepContent> steps;
            for (std::size_t s = chunk * 8; s < std::min(kSteps, chunk * 8 + 8); ++s) {
                steps.push_back(step_content(s));
            }
            writer.commit(writer.build(chunk, steps, std::vector<bool>(steps.size(), false)));
        }
        writer.finish();
        return p;
    }();
    return path;
}

// One point of a line as a file holds it.
struct Point {
    std::uint64_t id = 0;
    std::size_t step = 0;
    double time = 0.0;
    std::array<float, 7> values{};
};
using Line = std::vector<Point>;

// The lines a request must give, from the samples alone: per particle in ascending ID order,
// each run of sampled steps where it is present.
std::vector<Line> expected_lines(const filters::PathlineRequest& q) {
    std::vector<std::size_t> chosen;
    for (std::size_t i = 0; i < kParticles; ++i) {
        const bool asked = q.all || std::find(q.ids.begin(), q.ids.end(), id_of(i)) != q.ids.end();
        if (asked) {
            chosen.push_back(i);
        }
    }
    const std::size_t last = q.last_step.value_or(kSteps - 1);
    std::vector<Line> lines;
    for (const std::size_t i : chosen) {
        bool open = false;
        for (std::size_t s = q.first_step; s <= last; s += q.every) {
            if (!present(i, s)) {
                open = false;
                continue;
            }
            if (!open) {
                lines.emplace_back();
                open = true;
            }
            lines.back().push_back({id_of(i), s, time_of(s), sample(i, s)});
        }
    }
    return lines;
}

std::string describe(const Point& p) {
    std::string text = "particle " + std::to_string(p.id) + " at step " + std::to_string(p.step) +
                       " (time " + std::to_string(p.time) + ", values";
    for (const float v : p.values) {
        text += " " + std::to_string(std::bit_cast<std::uint32_t>(v)) + "/" + std::to_string(v);
    }
    return text + ")";
}

// Bit for bit: -0 against 0 and the last ulp count.
void expect_same_lines(const std::vector<Line>& got, const std::vector<Line>& want,
                       const std::string& what) {
    ASSERT_EQ(got.size(), want.size()) << what << ": lines";
    std::size_t wrong = 0;
    for (std::size_t l = 0; l < want.size(); ++l) {
        ASSERT_EQ(got[l].size(), want[l].size()) << what << ": points of line " << l;
        for (std::size_t k = 0; k < want[l].size(); ++k) {
            const Point& g = got[l][k];
            const Point& w = want[l][k];
            bool same =
                g.id == w.id && g.step == w.step &&
                std::bit_cast<std::uint64_t>(g.time) == std::bit_cast<std::uint64_t>(w.time);
            for (std::size_t c = 0; c < w.values.size(); ++c) {
                same = same && std::bit_cast<std::uint32_t>(g.values[c]) ==
                                   std::bit_cast<std::uint32_t>(w.values[c]);
            }
            if (!same && wrong++ < 5) {
                ADD_FAILURE() << what << ": read " << describe(g) << ", wrote " << describe(w);
            }
        }
    }
    EXPECT_EQ(wrong, 0u) << what;
}

vtkDataArray* point_array(vtkPolyData* data, const char* name) {
    vtkDataArray* a = data->GetPointData()->GetArray(name);
    EXPECT_NE(a, nullptr) << "no point array '" << name << "'";
    return a;
}

// Every value is a float or a small integer, so VTK's doubles hold them exactly.
std::vector<Line> read_vtp(const fs::path& path) {
    const auto polydata = testing::read_vtp_with_vtk(path);
    vtkPolyData* data = polydata.Get();
    vtkDataArray* ids = point_array(data, "id");
    vtkDataArray* steps = point_array(data, "step");
    vtkDataArray* times = point_array(data, "time");
    vtkDataArray* radius = point_array(data, "radius");
    vtkDataArray* velocity = point_array(data, "velocity");
    std::vector<Line> lines;
    if (ids == nullptr || steps == nullptr || times == nullptr || radius == nullptr ||
        velocity == nullptr) {
        return lines;
    }
    EXPECT_EQ(data->GetNumberOfCells(), data->GetNumberOfLines()) << "only polylines expected";
    vtkNew<vtkIdList> cell;
    for (vtkIdType c = 0; c < data->GetLines()->GetNumberOfCells(); ++c) {
        data->GetLines()->GetCellAtId(c, cell);
        Line& line = lines.emplace_back();
        for (const vtkIdType p : *cell) {
            Point& point = line.emplace_back();
            point.id = static_cast<std::uint64_t>(ids->GetComponent(p, 0));
            point.step = static_cast<std::size_t>(steps->GetComponent(p, 0));
            point.time = times->GetComponent(p, 0);
            std::array<double, 3> xyz{};
            data->GetPoint(p, xyz.data());
            for (std::size_t a = 0; a < 3; ++a) {
                point.values[a] = static_cast<float>(xyz[a]);
                point.values[4 + a] = static_cast<float>(velocity->GetComponent(p, int(a)));
            }
            point.values[3] = static_cast<float>(radius->GetComponent(p, 0));
        }
    }
    return lines;
}

template <typename T>
T parse(std::string_view field, const std::string& row) {
    T value{};
    const auto [end, error] = std::from_chars(field.data(), field.data() + field.size(), value);
    EXPECT_TRUE(error == std::errc() && end == field.data() + field.size())
        << "'" << field << "' in row '" << row << "'";
    return value;
}

Point parse_row(const std::string& row) {
    std::vector<std::string_view> f;
    for (std::size_t start = 0;;) {
        const std::size_t comma = row.find(',', start);
        f.emplace_back(row.data() + start,
                       (comma == std::string::npos ? row.size() : comma) - start);
        if (comma == std::string::npos) {
            break;
        }
        start = comma + 1;
    }
    Point p;
    if (f.size() != 10) {
        ADD_FAILURE() << "row '" << row << "' has " << f.size() << " fields";
        return p;
    }
    p.id = parse<std::uint64_t>(f[0], row);
    p.step = parse<std::size_t>(f[1], row);
    p.time = parse<double>(f[2], row);
    for (std::size_t c = 0; c < 7; ++c) {
        p.values[c] = parse<float>(f[3 + c], row);
    }
    return p;
}

// A line is a run of rows of one particle at increasing steps.
std::vector<Line> read_csv(const fs::path& path, std::size_t every) {
    std::ifstream in(path);
    std::string header;
    std::getline(in, header);
    EXPECT_EQ(header, "id,step,time,x,y,z,radius,velocity_0,velocity_1,velocity_2");
    std::vector<Line> lines;
    for (std::string row; std::getline(in, row);) {
        const Point p = parse_row(row);
        const bool continues = !lines.empty() && lines.back().back().id == p.id &&
                               lines.back().back().step + every == p.step;
        if (!continues) {
            lines.emplace_back();
        }
        lines.back().push_back(p);
    }
    return lines;
}

filters::PathlineSummary write(const filters::PathlineRequest& q, const fs::path& out) {
    const auto store = store::Store::open(store_path());
    if (out.extension() == ".vtp") {
        filters::VtpPathlineSink sink(out);
        return filters::extract_pathlines(store, q, sink);
    }
    filters::CsvPathlineSink sink(out);
    return filters::extract_pathlines(store, q, sink);
}

void expect_both_files_exact(const filters::PathlineRequest& q, const std::string& name) {
    const auto want = expected_lines(q);
    ASSERT_GT(want.size(), 100u) << "too few lines to judge";
    for (const char* extension : {".vtp", ".csv"}) {
        const fs::path out = testing::scratch_path(name + extension);
        const auto summary = write(q, out);
        EXPECT_EQ(summary.lines, want.size()) << out;
        const auto got = std::string(extension) == ".vtp" ? read_vtp(out) : read_csv(out, q.every);
        expect_same_lines(got, want, out.filename().string());
    }
}

TEST(PathlineFiles, EveryParticleAndStepIsWrittenExactly) {
    filters::PathlineRequest q;
    q.all = true;
    const auto want = expected_lines(q);
    std::size_t split = 0;
    for (std::size_t l = 1; l < want.size(); ++l) {
        split += want[l].front().id == want[l - 1].front().id ? 1 : 0;
    }
    EXPECT_GT(split, 100u) << "particles that vanish and return should give several lines";
    expect_both_files_exact(q, "all");
}

TEST(PathlineFiles, AStridedSubRangeIsWrittenExactly) {
    filters::PathlineRequest q;
    q.all = true;
    q.first_step = 1;
    q.last_step = 10;
    q.every = 3;  // steps 1, 4, 7, 10: step 4 is in the gap of every particle that vanishes
    expect_both_files_exact(q, "stride");
}

// Chosen particles read in many small batches: the number of samples the VTP is laid out by is
// then counted from the trajectories in a pass of its own.
TEST(PathlineFiles, ChosenParticlesInSmallBatchesAreWrittenExactly) {
    filters::PathlineRequest q;
    for (std::size_t i = 0; i < kParticles; i += 3) {
        q.ids.push_back(id_of(i));
    }
    q.ids.push_back(5);  // no such particle
    q.batch_bytes = 16 << 10;
    expect_both_files_exact(q, "batches");
}

TEST(PathlineFiles, NoSamplesGiveValidEmptyFiles) {
    filters::PathlineRequest absent;
    absent.ids = {5, 6};
    filters::PathlineRequest outside;
    outside.select_box = store::Box{10, 10, 10, 11, 11, 11};
    outside.select_step = 3;
    for (const auto& [q, name] : {std::pair{absent, "absent"}, std::pair{outside, "outside"}}) {
        const fs::path vtp = testing::scratch_path(std::string(name) + ".vtp");
        EXPECT_EQ(write(q, vtp).samples, 0u);
        const auto data = testing::read_vtp_with_vtk(vtp);
        EXPECT_EQ(data->GetNumberOfPoints(), 0) << vtp;
        EXPECT_EQ(data->GetNumberOfLines(), 0) << vtp;
        ASSERT_NE(point_array(data, "velocity"), nullptr) << vtp;
        EXPECT_EQ(point_array(data, "velocity")->GetNumberOfComponents(), 3);
        const fs::path csv = testing::scratch_path(std::string(name) + ".csv");
        EXPECT_EQ(write(q, csv).samples, 0u);
        EXPECT_TRUE(read_csv(csv, 1).empty()) << csv;
    }
}

using granary::testing::folder_entries;

// A real failure half-way through the file: the process may write no more than 256 KiB to any
// file (RLIMIT_FSIZE, with SIGXFSZ ignored so the write fails with EFBIG instead of killing us).
// Both outputs would hold about 2 MB. The old file under the name survives whole, and the
// temporary is gone.
TEST(PathlineFiles, AnErrorInTheMiddleLeavesTheOldFileAndNothingElse) {
    const auto store = store::Store::open(store_path());  // opened before the limit
    const fs::path dir = testing::scratch_path("full-disk");
    fs::create_directories(dir);
    for (const char* name : {"all.vtp", "all.csv"}) {
        std::ofstream(dir / name) << "old";
    }
    std::signal(SIGXFSZ, SIG_IGN);
    rlimit before{};
    ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &before), 0);
    rlimit small = before;
    small.rlim_cur = 256 << 10;
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
    filters::PathlineRequest q;
    q.all = true;
    for (const char* name : {"all.vtp", "all.csv"}) {
        std::string message = "(no error)";
        try {
            if (fs::path(name).extension() == ".vtp") {
                filters::VtpPathlineSink sink(dir / name);
                (void)filters::extract_pathlines(store, q, sink);
            } else {
                filters::CsvPathlineSink sink(dir / name);
                (void)filters::extract_pathlines(store, q, sink);
            }
        } catch (const IoError& e) {
            message = e.what();
        }
        EXPECT_NE(message.find("File too large"), std::string::npos) << name << ": " << message;
        std::ifstream in(dir / name);
        const std::string old((std::istreambuf_iterator<char>(in)), {});
        EXPECT_EQ(old, "old") << name;
    }
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &before), 0);
    EXPECT_EQ(folder_entries(dir), (std::vector<std::string>{"all.csv", "all.vtp"}))
        << "no temporary is left beside the outputs";
}

}  // namespace
}  // namespace granary
