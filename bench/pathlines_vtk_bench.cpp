// Pathlines of every particle of a ribbon-blender run (20,000 particles × 61 steps, C binary):
// from the Granary store (the `granary pathlines --all` command as a fresh process writing .vtp
// and .csv; in process, extract_pathlines into the CSV and VTP sinks, into a sink that only
// counts, and read_trajectories alone) against VTK 9.1's vtkTemporalPathLineFilter over the same
// EnSight files read by vtkGenericEnSightReader, driven through all time steps as ParaView's
// "Temporal Particles To Pathlines" is, all in the same run. Both outputs are counted and
// compared point by point. Markdown table on stdout (docs/performance.md). Not run by CI.
//
//   pathlines_vtk_bench [--dir D] [--particles N] [--steps S] [--reps R] [--vtk-reps R]
//                       [--granary PATH] [--keep]
//
// The command is build/release/tools/granary/granary, found from this program's own place in
// the build folder unless --granary names it.
#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkGenericEnSightReader.h>
#include <vtkInformation.h>
#include <vtkInformationVector.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkNew.h>
#include <vtkObjectFactory.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataAlgorithm.h>
#include <vtkStreamingDemandDrivenPipeline.h>
#include <vtkTemporalPathLineFilter.h>

#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/bench_main.h"
#include "bench/bench_process.h"
#include "bench/bench_report.h"
#include "bench/bench_timing.h"
#include "bench/vtk_ensight.h"
#include "converters/ensight_to_store.h"
#include "filters/pathlines/csv_sink.h"
#include "filters/pathlines/pathlines.h"
#include "filters/pathlines/vtp_sink.h"
#include "formats/store/store_reader.h"
#include "tools/generate/dem_case.h"
#include "tools/generate/run_writer.h"

namespace fs = std::filesystem;
using namespace granary;

// The reader's last block (the measured particles) as one vtkPolyData, with the block's time:
// vtkTemporalPathLineFilter takes a single vtkDataSet, not the reader's multiblock (in ParaView
// one extracts the particles block first, likewise).
class ParticlesBlock : public vtkPolyDataAlgorithm {
  public:
    static ParticlesBlock* New();
    vtkTypeMacro(ParticlesBlock, vtkPolyDataAlgorithm)

        protected : int FillInputPortInformation(int, vtkInformation* info) override {
        info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkMultiBlockDataSet");
        return 1;
    }
    int RequestData(vtkInformation*, vtkInformationVector** inputs,
                    vtkInformationVector* outputs) override {
        auto* in = vtkMultiBlockDataSet::GetData(inputs[0]);
        auto* out = vtkPolyData::GetData(outputs);
        if (in == nullptr || in->GetNumberOfBlocks() == 0) {
            return 0;
        }
        auto* block = vtkPolyData::SafeDownCast(in->GetBlock(in->GetNumberOfBlocks() - 1));
        if (block == nullptr) {
            return 0;
        }
        out->ShallowCopy(block);
        if (in->GetInformation()->Has(vtkDataObject::DATA_TIME_STEP())) {
            out->GetInformation()->Set(vtkDataObject::DATA_TIME_STEP(),
                                       in->GetInformation()->Get(vtkDataObject::DATA_TIME_STEP()));
        }
        return 1;
    }
};
vtkStandardNewMacro(ParticlesBlock);

namespace {

using namespace granary::bench;  // Clock, Times, Stopwatch, median, cpu_seconds, run_process

struct Samples {
    std::vector<double> wall;
    std::vector<double> cpu;
    void add(Times t) {
        wall.push_back(t.wall);
        cpu.push_back(t.cpu);
    }
    [[nodiscard]] Times median_times() const { return {median(wall), median(cpu)}; }
};

class CountingSink final : public filters::PathlineSink {
  public:
    void begin(const std::vector<std::string>&, const std::vector<int>&) override {}
    void line(const filters::Pathline& line) override {
        ++lines;
        points += line.steps.size();
        checksum += static_cast<double>(line.xyz.front());
    }
    void finish() override {}
    std::size_t lines = 0;
    std::size_t points = 0;
    double checksum = 0.0;
};

struct VtkResult {
    Times times;
    vtkSmartPointer<vtkPolyData> lines;
};

// The pathline filter over every time step, as ParaView drives it (one pipeline update per time
// value, in order); the output after the last step holds the whole trails.
VtkResult vtk_pathlines(const fs::path& case_file, std::size_t steps) {
    const Stopwatch watch;
    vtkNew<vtkGenericEnSightReader> reader;
    open_like_paraview(*reader, case_file);
    vtkNew<ParticlesBlock> particles;
    particles->SetInputConnection(reader->GetOutputPort());
    vtkNew<vtkTemporalPathLineFilter> filter;
    filter->SetInputConnection(particles->GetOutputPort());
    filter->SetMaskPoints(1);  // every particle (the default keeps every 200th)
    filter->SetMaxTrackLength(static_cast<unsigned int>(steps));  // whole trails (default 10)
    const auto times = time_values(*reader);
    if (times.size() != steps) {
        throw std::runtime_error("VTK sees " + std::to_string(times.size()) + " time steps");
    }
    for (const double t : times) {
        filter->UpdateTimeStep(t);
    }
    VtkResult r;
    r.lines = vtkSmartPointer<vtkPolyData>::New();
    r.lines->ShallowCopy(filter->GetOutput(0));
    r.times = watch.elapsed();
    return r;
}

// The reader alone over every time step (where VTK's time goes).
Times vtk_read_only(const fs::path& case_file) {
    const Stopwatch watch;
    vtkNew<vtkGenericEnSightReader> reader;
    open_like_paraview(*reader, case_file);
    for (const double t : time_values(*reader)) {
        reader->UpdateTimeStep(t);
    }
    return watch.elapsed();
}

// Every VTK trail against the store's trajectory of the same particle. VTK has no particle IDs
// (see below), so its trail key is the point's index in the file; the generator writes the
// particles in ascending ID order every step, so index i is the i-th smallest ID.
std::size_t compare(vtkPolyData* lines, const store::Trajectories& t) {
    auto* trail_ids = lines->GetPointData()->GetArray("TrailId");
    if (trail_ids == nullptr) {
        throw std::runtime_error("VTK's output has no TrailId");
    }
    auto* points = lines->GetPoints();
    std::size_t mismatches = 0;
    vtkNew<vtkIdList> cell;
    auto* cells = lines->GetLines();
    cells->InitTraversal();
    while (cells->GetNextCell(cell) != 0) {
        const auto n = static_cast<std::size_t>(cell->GetNumberOfIds());
        const auto p = static_cast<std::size_t>(trail_ids->GetTuple1(cell->GetId(0)));
        if (p >= t.ids.size() || n != t.steps) {
            ++mismatches;
            continue;
        }
        for (std::size_t k = 0; k < n; ++k) {
            double x[3];
            points->GetPoint(cell->GetId(static_cast<vtkIdType>(k)), x);
            const float* y = &t.position[3 * t.at(p, k)];
            for (std::size_t a = 0; a < 3; ++a) {
                if (x[a] != static_cast<double>(y[a])) {
                    ++mismatches;
                    break;
                }
            }
        }
    }
    return mismatches;
}

// The granary command beside this benchmark in the build folder (bench/ and tools/granary/).
fs::path granary_beside_bench() {
    return fs::read_symlink("/proc/self/exe").parent_path().parent_path() / "tools" / "granary" /
           "granary";
}

// `granary pathlines STORE --all -o OUT` as a user runs it, `reps` times after one to warm the
// page cache. The previous output is removed before each run (untimed), so every run writes a
// new file rather than also freeing the old one's pages.
Samples time_cli(const fs::path& granary, const fs::path& store, const fs::path& out, int reps) {
    Samples samples;
    for (int r = 0; r < reps + 1; ++r) {
        fs::remove(out);
        const Times t = run_process(
            granary, {"pathlines", store.string(), "--all", "-o", out.string(), "--quiet"});
        if (r > 0) {
            samples.add(t);
        }
    }
    return samples;
}

std::string fmt_seconds(double s) {
    char b[32];
    std::snprintf(b, sizeof b, s < 1.0 ? "%.1f ms" : "%.2f s", s < 1.0 ? s * 1e3 : s);
    return b;
}

struct Options {
    fs::path dir = fs::temp_directory_path() / "granary-pathlines-bench";
    std::int64_t particles = 20'000;
    int steps = 61;
    int reps = 5;
    int vtk_reps = 1;
    fs::path granary = granary_beside_bench();
    bool keep = false;
};

// The options, or nothing after a usage message.
std::optional<Options> parse_options(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--keep") {
            o.keep = true;
            continue;
        }
        if (i + 1 >= argc) {
            std::fprintf(stderr,
                         "usage: pathlines_vtk_bench [--dir D] [--particles N] [--steps S] "
                         "[--reps R] [--vtk-reps R] [--granary PATH] [--keep]\n");
            return std::nullopt;
        }
        const std::string v = argv[++i];
        if (a == "--dir") {
            o.dir = v;
        } else if (a == "--particles") {
            o.particles = std::stoll(v);
        } else if (a == "--steps") {
            o.steps = std::stoi(v);
        } else if (a == "--reps") {
            o.reps = std::stoi(v);
        } else if (a == "--vtk-reps") {
            o.vtk_reps = std::stoi(v);
        } else if (a == "--granary") {
            o.granary = v;
        } else {
            std::fprintf(stderr, "unknown option %s\n", a.c_str());
            return std::nullopt;
        }
    }
    return o;
}

// The run (defaults of the case) and its store; returns the case file.
fs::path make_run(const Options& o, const fs::path& store_path) {
    const auto ensight_dir = o.dir / "ribbon";
    fs::remove_all(o.dir);
    fs::create_directories(ensight_dir);
    const auto c = generate::make_case("ribbon-blender", {o.particles, 1});
    generate::RunOptions ro;
    ro.steps = o.steps;
    ro.progress = false;
    const auto run = generate::write_run(*c, ensight_dir, ro);
    auto case_file = ensight_dir / run.case_file;
    convert::ConvertOptions co;
    co.progress = false;
    const auto converted = convert::convert_ensight(case_file, store_path, co);
    std::fprintf(stderr, "run: %.1f MB of EnSight, store %.1f MB, converted in %.2f s\n",
                 static_cast<double>(folder_bytes(ensight_dir)) / 1e6,
                 static_cast<double>(folder_bytes(store_path)) / 1e6, converted.seconds);
    return case_file;
}

struct StoreSide {
    Samples csv, vtp, count, traj, cli_vtp, cli_csv;
    filters::PathlineSummary summary;
    CountingSink counted;
    store::Trajectories trajectories;
    std::uintmax_t csv_bytes = 0;
    std::uintmax_t vtp_bytes = 0;
};

// In process, the sinks and the trajectories alone, interleaved; the first round warms.
void time_in_process(const Options& o, const fs::path& store_path, StoreSide& out) {
    const auto st = store::Store::open(store_path);
    const auto last = static_cast<std::size_t>(o.steps) - 1;
    filters::PathlineRequest request;
    request.all = true;
    for (int r = 0; r < o.reps + 1; ++r) {
        Stopwatch watch;
        {
            filters::CsvPathlineSink sink(o.dir / "pathlines.csv");
            out.summary = filters::extract_pathlines(st, request, sink);
        }
        const auto a = watch.elapsed();
        watch = Stopwatch{};
        {
            filters::VtpPathlineSink sink(o.dir / "pathlines.vtp");
            (void)filters::extract_pathlines(st, request, sink);
        }
        const auto v = watch.elapsed();
        watch = Stopwatch{};
        out.counted = CountingSink{};
        filters::extract_pathlines(st, request, out.counted);
        const auto b = watch.elapsed();
        watch = Stopwatch{};
        out.trajectories = st.read_trajectories(st.particle_ids(0, last), 0, last, {});
        const auto d = watch.elapsed();
        if (r > 0) {
            out.csv.add(a);
            out.vtp.add(v);
            out.count.add(b);
            out.traj.add(d);
        }
    }
    out.csv_bytes = fs::file_size(o.dir / "pathlines.csv");
    out.vtp_bytes = fs::file_size(o.dir / "pathlines.vtp");
}

StoreSide time_store_side(const Options& o, const fs::path& store_path) {
    StoreSide out;
    time_in_process(o, store_path, out);
    out.cli_vtp = time_cli(o.granary, store_path, o.dir / "all.vtp", o.reps);
    out.cli_csv = time_cli(o.granary, store_path, o.dir / "all.csv", o.reps);
    if (fs::file_size(o.dir / "all.vtp") != out.vtp_bytes ||
        fs::file_size(o.dir / "all.csv") != out.csv_bytes) {
        throw std::runtime_error("the command's files differ in size from the sinks' in process");
    }
    return out;
}

struct VtkSide {
    Samples pathlines, read;
    VtkResult result;
};

VtkSide time_vtk_side(const fs::path& case_file, const Options& o) {
    VtkSide out;
    for (int r = 0; r < o.vtk_reps; ++r) {
        out.read.add(vtk_read_only(case_file));
        out.result = vtk_pathlines(case_file, static_cast<std::size_t>(o.steps));
        out.pathlines.add(out.result.times);
    }
    return out;
}

// What VTK makes of the particles' IDs.
void print_vtk_particle_block(const fs::path& case_file) {
    vtkNew<vtkGenericEnSightReader> reader;
    open_like_paraview(*reader, case_file);
    reader->Update();
    auto* out = reader->GetOutput();
    auto* pd = vtkPolyData::SafeDownCast(out->GetBlock(out->GetNumberOfBlocks() - 1));
    std::string arrays;
    for (int a = 0; a < pd->GetPointData()->GetNumberOfArrays(); ++a) {
        arrays += std::string(arrays.empty() ? "" : ", ") + pd->GetPointData()->GetArrayName(a);
    }
    std::printf("VTK's particle block: %lld points, point arrays: %s; global IDs: %s\n",
                static_cast<long long>(pd->GetNumberOfPoints()), arrays.c_str(),
                pd->GetPointData()->GetGlobalIds() != nullptr ? "yes" : "none");
}

void print_table(const Options& o, const StoreSide& s, const VtkSide& v) {
    const auto vtk_t = v.pathlines.median_times();
    std::printf("| what | time | CPU time | lines | points | vs VTK |\n");
    std::printf("| --- | ---: | ---: | ---: | ---: | ---: |\n");
    auto row = [&](const char* what, Times t, std::size_t lines, std::size_t points) {
        std::printf("| %s | %s | %s | %zu | %zu | %.0fx faster |\n", what,
                    fmt_seconds(t.wall).c_str(), fmt_seconds(t.cpu).c_str(), lines, points,
                    vtk_t.wall / t.wall);
    };
    const auto lines = s.summary.lines;
    const auto samples = s.summary.samples;
    row("`granary pathlines --all -o all.vtp`: fresh process, file committed",
        s.cli_vtp.median_times(), lines, samples);
    row("`granary pathlines --all -o all.csv`: fresh process, file committed",
        s.cli_csv.median_times(), lines, samples);
    row("store: extract_pathlines(all) into CsvPathlineSink", s.csv.median_times(), lines, samples);
    row("store: extract_pathlines(all) into VtpPathlineSink (ParaView's file, flushed)",
        s.vtp.median_times(), lines, samples);
    row("store: extract_pathlines(all) into a sink that only counts", s.count.median_times(),
        s.counted.lines, s.counted.points);
    row("store: particle_ids + read_trajectories (all attributes) alone", s.traj.median_times(),
        s.trajectories.ids.size(), s.trajectories.ids.size() * s.trajectories.steps);
    std::printf(
        "| VTK 9.1: vtkGenericEnSightReader + vtkTemporalPathLineFilter, %d time steps | "
        "%s | %s | %lld | %lld | 1 |\n",
        o.steps, fmt_seconds(vtk_t.wall).c_str(), fmt_seconds(vtk_t.cpu).c_str(),
        static_cast<long long>(v.result.lines->GetNumberOfLines()),
        static_cast<long long>(v.result.lines->GetNumberOfPoints()));
    const auto read_t = v.read.median_times();
    std::printf("| VTK 9.1: the reader alone over the %d time steps | %s | %s | | | |\n", o.steps,
                fmt_seconds(read_t.wall).c_str(), fmt_seconds(read_t.cpu).c_str());
}

void print_report(const Options& o, const StoreSide& s, const VtkSide& v) {
    std::printf(
        "\n### Pathlines of every particle: ribbon-blender %lld particles x %d steps, "
        "C binary\n\n",
        static_cast<long long>(o.particles), o.steps);
    print_table(o, s, v);
    const double vtk = v.pathlines.median_times().wall;
    const double cli_vtp = s.cli_vtp.median_times().wall;
    const double cli_csv = s.cli_csv.median_times().wall;
    std::printf(
        "\nThe command: %.0fx faster than VTK into .vtp, %.0fx into .csv; CSV takes %.2fx the "
        "time of VTP.\n",
        vtk / cli_vtp, vtk / cli_csv, cli_csv / cli_vtp);
    std::printf(
        "\nVTP: %.1f MB, CSV: %.1f MB. VTK trails that differ from the store's trajectory of the "
        "same particle: %zu points/lines. Medians of %d (store, command) and %d (VTK) runs.\n",
        static_cast<double>(s.vtp_bytes) / 1e6, static_cast<double>(s.csv_bytes) / 1e6,
        compare(v.result.lines, s.trajectories), o.reps, o.vtk_reps);
}

int run_benchmark(int argc, char** argv) {
    const auto options = parse_options(argc, argv);
    if (!options) {
        return 2;
    }
    const Options& o = *options;
    mallopt(M_MMAP_THRESHOLD, 1 << 30);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    const auto total_start = Clock::now();
    std::printf("pathlines_vtk_bench: load average %.2f at the start\n", load_average());
    const auto store_path = o.dir / "ribbon.granary";
    const auto case_file = make_run(o, store_path);
    const StoreSide store_side = time_store_side(o, store_path);
    const VtkSide vtk_side = time_vtk_side(case_file, o);
    if (o.vtk_reps == 0) {  // the store's side alone (for profiling)
        std::printf(
            "extract_pathlines into CSV %.1f ms, counting %.1f ms, read_trajectories "
            "%.1f ms\n",
            median(store_side.csv.wall) * 1e3, median(store_side.count.wall) * 1e3,
            median(store_side.traj.wall) * 1e3);
        return 0;
    }
    print_vtk_particle_block(case_file);
    print_report(o, store_side, vtk_side);
    if (!o.keep) {
        fs::remove_all(o.dir);
    }
    std::printf("\npathlines_vtk_bench: %.0f s in all, load average %.2f at the end\n",
                seconds_since(total_start), load_average());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    return granary::bench::run_guarded("pathlines_vtk_bench", run_benchmark, argc, argv);
}
