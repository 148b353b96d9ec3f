// Streamlines of a rigid rotation v = ω ẑ × (p − c) over an annulus (the field of
// tests/continuum/streamline_fields.h, a sparse Vec3s grid): `granary streamlines` as a fresh
// process (reads the .vdb, integrates, writes the .vtp) and trace_streamlines in process
// (all threads and one), against VTK 9.1's vtkStreamTracer (RUNGE_KUTTA45) on the same field
// resampled to a dense vtkImageData, in memory and as ParaView runs it from a .vti to a .vtp
// — same seeds, maximum length, terminal speed, step bounds and error per step (as lengths).
// Both sets of lines are read back with VTK's XML reader and measured the same way: how far
// each line comes back from its seed after one revolution (closure) and how far its radius
// strays. Markdown table on stdout (docs/performance.md). Not run by CI.
//
//   streamlines_vtk_bench [--dir D] [--seeds N] [--voxel H] [--reps R] [--granary PATH] [--keep]
#include <tbb/global_control.h>
#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkFloatArray.h>
#include <vtkIdList.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkStreamTracer.h>
#include <vtkXMLImageDataReader.h>
#include <vtkXMLImageDataWriter.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "bench/bench_main.h"
#include "bench/bench_process.h"
#include "bench/bench_report.h"
#include "bench/bench_timing.h"
#include "filters/continuum/streamlines.h"
#include "formats/vdb/vdb_file.h"
#include "tests/continuum/streamline_fields.h"

namespace fs = std::filesystem;
using namespace granary;
using namespace granary::bench;

namespace {

struct Options {
    fs::path dir = fs::temp_directory_path() / "granary-streamlines-bench";
    int seeds = 200;
    double voxel = 0.05;
    int reps = 5;
    fs::path granary =
        fs::read_symlink("/proc/self/exe").parent_path().parent_path() / "tools/granary/granary";
    bool keep = false;
};

std::optional<Options> parse_options(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--keep") {
            o.keep = true;
        } else if (a == "--dir") {
            o.dir = option_value(argc, argv, i);
        } else if (a == "--seeds") {
            o.seeds = std::stoi(option_value(argc, argv, i));
        } else if (a == "--voxel") {
            o.voxel = std::stod(option_value(argc, argv, i));
        } else if (a == "--reps") {
            o.reps = std::stoi(option_value(argc, argv, i));
        } else if (a == "--granary") {
            o.granary = option_value(argc, argv, i);
        } else {
            std::fprintf(stderr,
                         "usage: streamlines_vtk_bench [--dir D] [--seeds N] [--voxel H] "
                         "[--reps R] [--granary PATH] [--keep]\n");
            return std::nullopt;
        }
    }
    return o;
}

// What both sides are asked for: the seeds on a line across the annulus, one revolution of
// the outermost and a little more, forward, ParaView's step bounds in cell lengths.
struct Problem {
    testing::RotationField field;
    filters::Point3 first_seed{};
    filters::Point3 last_seed{};
    int seeds = 0;
    double max_length = 0.0;
    filters::StreamlineOptions options;
};

Problem make_problem(const Options& o) {
    Problem p;
    p.field.voxel_size = o.voxel;
    p.first_seed = {p.field.cx + 1.3, p.field.cy, 0.03};
    p.last_seed = {p.field.cx + 3.7, p.field.cy, 0.03};
    p.seeds = o.seeds;
    p.max_length = 2 * std::numbers::pi * 3.7 * 1.05;
    p.options.direction = filters::Direction::forward;
    p.options.max_length = p.max_length;
    p.options.max_steps = 1'000'000;
    return p;
}

// The grid densely: every voxel of its leaves' box, inactive ones holding 0 as OpenVDB's
// background, point (i, j, k) at (i, j, k) × h as in the grid.
vtkSmartPointer<vtkImageData> dense_image(const grid::VoxelGrid& g) {
    const auto b = *g.topology->active_index_bounds();
    auto image = vtkSmartPointer<vtkImageData>::New();
    const double h = g.voxel_size();
    image->SetOrigin(b[0][0] * h, b[0][1] * h, b[0][2] * h);
    image->SetSpacing(h, h, h);
    image->SetDimensions(b[1][0] - b[0][0] + 1, b[1][1] - b[0][1] + 1, b[1][2] - b[0][2] + 1);
    vtkNew<vtkFloatArray> v;
    v->SetName(g.name.c_str());
    v->SetNumberOfComponents(3);
    v->SetNumberOfTuples(image->GetNumberOfPoints());
    vtkIdType n = 0;
    for (int k = b[0][2]; k <= b[1][2]; ++k) {  // x fastest, as vtkImageData orders points
        for (int j = b[0][1]; j <= b[1][1]; ++j) {
            for (int i = b[0][0]; i <= b[1][0]; ++i, ++n) {
                for (int c = 0; c < 3; ++c) {
                    v->SetTypedComponent(n, c, g.voxel(i, j, k, c));
                }
            }
        }
    }
    image->GetPointData()->AddArray(v);
    image->GetPointData()->SetActiveVectors(g.name.c_str());
    return image;
}

vtkSmartPointer<vtkPolyData> seed_points(const Problem& p) {
    vtkNew<vtkPoints> points;
    for (const auto& s : filters::line_seeds(p.first_seed, p.last_seed, p.seeds)) {
        points->InsertNextPoint(s.data());
    }
    auto seeds = vtkSmartPointer<vtkPolyData>::New();
    seeds->SetPoints(points);
    return seeds;
}

// vtkStreamTracer set as the command is: RK45, forward, the same step bounds and error per step
// (in world units: ours are in voxels), terminal speed and maximum length.
vtkSmartPointer<vtkPolyData> vtk_trace(vtkDataSet* image, vtkPolyData* seeds, const Problem& p,
                                       bool vorticity) {
    const auto& o = p.options;
    vtkNew<vtkStreamTracer> tracer;
    tracer->SetInputData(image);
    tracer->SetSourceData(seeds);
    tracer->SetIntegratorTypeToRungeKutta45();
    tracer->SetIntegrationDirectionToForward();
    // In lengths: VTK's cell length is a cell's diagonal, √3 voxels here, ours a voxel's edge.
    const double h = p.field.voxel_size;
    tracer->SetIntegrationStepUnit(vtkStreamTracer::LENGTH_UNIT);
    tracer->SetInitialIntegrationStep(o.initial_step * h);
    tracer->SetMinimumIntegrationStep(o.min_step * h);
    tracer->SetMaximumIntegrationStep(o.max_step * h);
    tracer->SetMaximumError(o.tolerance * p.field.voxel_size);
    tracer->SetMaximumNumberOfSteps(static_cast<vtkIdType>(o.max_steps));
    tracer->SetMaximumPropagation(p.max_length);
    tracer->SetTerminalSpeed(o.min_speed);
    tracer->SetComputeVorticity(vorticity);
    tracer->Update();
    auto out = vtkSmartPointer<vtkPolyData>::New();
    out->ShallowCopy(tracer->GetOutput());
    return out;
}

// As ParaView runs it: the .vti read, the tracer (its defaults: vorticity on), the .vtp written.
Times vtk_files(const fs::path& vti, vtkPolyData* seeds, const Problem& p, const fs::path& vtp) {
    const Stopwatch watch;
    vtkNew<vtkXMLImageDataReader> reader;
    reader->SetFileName(vti.c_str());
    reader->Update();
    const auto lines = vtk_trace(reader->GetOutput(), seeds, p, true);
    vtkNew<vtkXMLPolyDataWriter> writer;
    writer->SetFileName(vtp.c_str());
    writer->SetInputData(lines);
    writer->SetDataModeToAppended();
    writer->EncodeAppendedDataOff();
    writer->Write();
    return watch.elapsed();
}

vtkSmartPointer<vtkPolyData> read_vtp(const fs::path& path) {
    vtkNew<vtkXMLPolyDataReader> reader;
    reader->SetFileName(path.c_str());
    reader->Update();
    auto out = vtkSmartPointer<vtkPolyData>::New();
    out->ShallowCopy(reader->GetOutput());
    return out;
}

// Per line: how far it comes back from its seed at its first return to the seed's half-plane
// (relative to the radius), and the largest stray of its radius anywhere (relative).
struct Accuracy {
    std::vector<double> closure;
    std::vector<double> radius_stray;
    std::size_t lines = 0;
    std::size_t points = 0;
};

void measure_line(const std::vector<testing::Vec3>& p, const testing::RotationField& f,
                  Accuracy& a) {
    const double r0 = f.radius(p.front());
    const double a0 = std::atan2(p[0][1] - f.cy, p[0][0] - f.cx);
    auto angle = [&](const testing::Vec3& q) {
        return std::remainder(std::atan2(q[1] - f.cy, q[0] - f.cx) - a0, 2 * std::numbers::pi);
    };
    double stray = 0.0;
    for (const auto& q : p) {
        stray = std::max(stray, std::abs(f.radius(q) - r0) / r0);
    }
    a.radius_stray.push_back(stray);
    for (std::size_t i = 1; i + 1 < p.size(); ++i) {
        const double u = angle(p[i]);
        const double w = angle(p[i + 1]);
        if (u < 0.0 && w >= 0.0 && w - u < 1.0) {
            const double t = -u / (w - u);
            const double x = p[i][0] + t * (p[i + 1][0] - p[i][0]) - p[0][0];
            const double y = p[i][1] + t * (p[i + 1][1] - p[i][1]) - p[0][1];
            const double z = p[i][2] + t * (p[i + 1][2] - p[i][2]) - p[0][2];
            a.closure.push_back(std::sqrt(x * x + y * y + z * z) / r0);
            return;
        }
    }
    a.closure.push_back(std::nan(""));  // never came round
}

Accuracy measure(vtkPolyData* lines, const testing::RotationField& f) {
    Accuracy a;
    vtkNew<vtkIdList> cell;
    auto* cells = lines->GetLines();
    cells->InitTraversal();
    while (cells->GetNextCell(cell) != 0) {
        std::vector<testing::Vec3> p(static_cast<std::size_t>(cell->GetNumberOfIds()));
        for (std::size_t k = 0; k < p.size(); ++k) {
            lines->GetPoint(cell->GetId(static_cast<vtkIdType>(k)), p[k].data());
        }
        measure_line(p, f, a);
        ++a.lines;
        a.points += p.size();
    }
    return a;
}

double worst(const std::vector<double>& v) {
    return v.empty() ? std::nan("") : *std::max_element(v.begin(), v.end());
}

std::string fmt_seconds(double s) {
    char b[32];
    std::snprintf(b, sizeof b, s < 1.0 ? "%.1f ms" : "%.2f s", s < 1.0 ? s * 1e3 : s);
    return b;
}

struct Files {
    fs::path vdb, vti, granary_vtp, vtk_vtp;
};

Files write_inputs(const Options& o, const grid::VoxelGrid& field, vtkImageData* image) {
    fs::remove_all(o.dir);
    fs::create_directories(o.dir);
    Files f{o.dir / "rotation.vdb", o.dir / "rotation.vti", o.dir / "granary.vtp",
            o.dir / "vtk.vtp"};
    grid::write_vdb(f.vdb, {field}, {});
    vtkNew<vtkXMLImageDataWriter> writer;
    writer->SetFileName(f.vti.c_str());
    writer->SetInputData(image);
    writer->SetDataModeToAppended();
    writer->EncodeAppendedDataOff();
    writer->Write();
    return f;
}

std::vector<std::string> cli_args(const Problem& p, const Files& f) {
    const auto point = [](const filters::Point3& s) {
        char b[96];
        std::snprintf(b, sizeof b, "%.17g,%.17g,%.17g", s[0], s[1], s[2]);
        return std::string(b);
    };
    char length[32];
    std::snprintf(length, sizeof length, "%.17g", p.max_length);
    return {
        "streamlines",
        f.vdb.string(),
        "--seeds",
        "line:" + point(p.first_seed) + ":" + point(p.last_seed) + ":" + std::to_string(p.seeds),
        "--direction",
        "forward",
        "--max-length",
        length,
        "--max-steps",
        std::to_string(p.options.max_steps),
        "-o",
        f.granary_vtp.string(),
        "--quiet"};
}

struct Timings {
    Times cli, in_process, one_thread, vtk_memory, vtk_vorticity, vtk_files;
};

Timings time_all(const Options& o, const Problem& p, const Files& f, const grid::VoxelGrid& field,
                 vtkImageData* image, vtkPolyData* seeds) {
    const auto seed_list = filters::line_seeds(p.first_seed, p.last_seed, p.seeds);
    const auto in_process = [&] {
        const Stopwatch w;
        (void)filters::trace_streamlines(field, seed_list, p.options);
        return w.elapsed();
    };
    const std::vector<std::function<Times()>> fns = {
        [&] { return run_process(o.granary, cli_args(p, f)); },
        in_process,
        [&] {
            const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
            return in_process();
        },
        [&] {
            const Stopwatch w;
            (void)vtk_trace(image, seeds, p, false);
            return w.elapsed();
        },
        [&] {
            const Stopwatch w;
            (void)vtk_trace(image, seeds, p, true);
            return w.elapsed();
        },
        [&] { return vtk_files(f.vti, seeds, p, f.vtk_vtp); },
    };
    (void)interleaved(fns, 1);  // warm the page cache and both libraries
    const auto t = interleaved(fns, o.reps);
    return {t[0], t[1], t[2], t[3], t[4], t[5]};
}

void print_report(const Options& o, const Problem& p, const grid::VoxelGrid& field,
                  vtkImageData* image, const Timings& t, const Accuracy& ours,
                  const Accuracy& vtk) {
    std::printf(
        "\n### Streamlines of a rigid rotation: %d seeds, %.3g voxels, %s active of a %s-point "
        "image, max length %.4g (%.0f voxels)\n\n",
        p.seeds, o.voxel, with_commas(field.topology->active_voxel_count()).c_str(),
        with_commas(static_cast<std::uint64_t>(image->GetNumberOfPoints())).c_str(), p.max_length,
        p.max_length / o.voxel);
    std::printf(
        "| what | time | CPU time | VTK (in memory) / this |\n| --- | ---: | ---: | ---: |\n");
    const auto row = [&](const char* what, const Times& x) {
        std::printf("| %s | %s | %s | %.2f |\n", what, fmt_seconds(x.wall).c_str(),
                    fmt_seconds(x.cpu).c_str(), t.vtk_memory.wall / x.wall);
    };
    row("`granary streamlines` (fresh process: .vdb read, traced, .vtp written)", t.cli);
    row("trace_streamlines in process, all threads", t.in_process);
    row("trace_streamlines in process, one thread", t.one_thread);
    row("VTK 9.1 vtkStreamTracer RK45 on the vtkImageData in memory, vorticity off", t.vtk_memory);
    row("VTK 9.1 vtkStreamTracer RK45 in memory, vorticity on (ParaView's default)",
        t.vtk_vorticity);
    row("VTK 9.1 as ParaView: .vti read, tracer (vorticity on), .vtp written", t.vtk_files);
    std::printf(
        "\n| lines | points | worst closure / radius | median closure / radius | worst "
        "radius stray |\n| --- | ---: | ---: | ---: | ---: |\n");
    const auto acc = [](const char* who, const Accuracy& a) {
        std::vector<double> came_round;
        for (const double c : a.closure) {
            if (!std::isnan(c)) {
                came_round.push_back(c);
            }
        }
        std::printf("| %s: %zu (%zu never came round) | %zu | %.3g | %.3g | %.3g |\n", who, a.lines,
                    a.lines - came_round.size(), a.points, worst(came_round),
                    came_round.empty() ? std::nan("") : median(came_round), worst(a.radius_stray));
    };
    acc("granary", ours);
    acc("VTK", vtk);
    std::printf(
        "\nThe command against VTK's tracer in memory: %.2fx; against ParaView's way "
        "(files both sides): %.2fx. Medians of %d runs, interleaved.\n",
        t.vtk_memory.wall / t.cli.wall, t.vtk_files.wall / t.cli.wall, o.reps);
}

int run_benchmark(int argc, char** argv) {
    const auto options = parse_options(argc, argv);
    if (!options) {
        return 2;
    }
    const Options& o = *options;
    const auto start = Clock::now();
    std::printf("streamlines_vtk_bench: load average %.2f at the start\n", load_average());
    const Problem p = make_problem(o);
    const auto field = p.field.grid("velocity");
    const auto image = dense_image(field);
    const auto seeds = seed_points(p);
    const Files f = write_inputs(o, field, image);
    const Timings t = time_all(o, p, f, field, image, seeds);
    const Accuracy ours = measure(read_vtp(f.granary_vtp), p.field);
    const Accuracy vtk = measure(read_vtp(f.vtk_vtp), p.field);
    print_report(o, p, field, image, t, ours, vtk);
    if (!o.keep) {
        fs::remove_all(o.dir);
    }
    std::printf("\nstreamlines_vtk_bench: %.0f s in all, load average %.2f at the end\n",
                seconds_since(start), load_average());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    return granary::bench::run_guarded("streamlines_vtk_bench", run_benchmark, argc, argv);
}
