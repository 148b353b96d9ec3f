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
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/bench_main.h"
#include "bench/bench_process.h"
#include "bench/bench_report.h"
#include "bench/bench_timing.h"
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

std::vector<double> time_values(vtkGenericEnSightReader* reader) {
    reader->UpdateInformation();
    auto* info = reader->GetOutputInformation(0);
    const auto key = vtkStreamingDemandDrivenPipeline::TIME_STEPS();
    std::vector<double> times(static_cast<std::size_t>(info->Length(key)));
    info->Get(key, times.data());
    return times;
}

struct VtkResult {
    Times times;
    vtkSmartPointer<vtkPolyData> lines;
};

// The pathline filter over every time step, as ParaView drives it (one pipeline update per time
// value, in order); the output after the last step holds the whole trails.
VtkResult vtk_pathlines(const fs::path& case_file, std::size_t steps) {
    const Stopwatch watch;
    vtkNew<vtkGenericEnSightReader> reader;
    reader->SetCaseFileName(case_file.c_str());
    reader->ReadAllVariablesOn();
    reader->ParticleCoordinatesByIndexOn();
    vtkNew<ParticlesBlock> particles;
    particles->SetInputConnection(reader->GetOutputPort());
    vtkNew<vtkTemporalPathLineFilter> filter;
    filter->SetInputConnection(particles->GetOutputPort());
    filter->SetMaskPoints(1);  // every particle (the default keeps every 200th)
    filter->SetMaxTrackLength(static_cast<unsigned int>(steps));  // whole trails (default 10)
    const auto times = time_values(reader);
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
    reader->SetCaseFileName(case_file.c_str());
    reader->ReadAllVariablesOn();
    reader->ParticleCoordinatesByIndexOn();
    for (const double t : time_values(reader)) {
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

int run_benchmark(int argc, char** argv) {
    fs::path dir = fs::temp_directory_path() / "granary-pathlines-bench";
    std::int64_t particle_count = 20'000;
    int steps = 61;
    int reps = 5;
    int vtk_reps = 1;
    fs::path granary = granary_beside_bench();
    bool keep = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--keep") {
            keep = true;
            continue;
        }
        if (i + 1 >= argc) {
            std::fprintf(stderr,
                         "usage: pathlines_vtk_bench [--dir D] [--particles N] [--steps S] "
                         "[--reps R] [--vtk-reps R] [--granary PATH] [--keep]\n");
            return 2;
        }
        const std::string v = argv[++i];
        if (a == "--dir") {
            dir = v;
        } else if (a == "--particles") {
            particle_count = std::stoll(v);
        } else if (a == "--steps") {
            steps = std::stoi(v);
        } else if (a == "--reps") {
            reps = std::stoi(v);
        } else if (a == "--vtk-reps") {
            vtk_reps = std::stoi(v);
        } else if (a == "--granary") {
            granary = v;
        } else {
            std::fprintf(stderr, "unknown option %s\n", a.c_str());
            return 2;
        }
    }
    mallopt(M_MMAP_THRESHOLD, 1 << 30);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    const auto total_start = Clock::now();
    std::printf("pathlines_vtk_bench: load average %.2f at the start\n", load_average());

    // The run and its store (defaults).
    const auto ensight_dir = dir / "ribbon";
    const auto store_path = dir / "ribbon.granary";
    const auto csv = dir / "pathlines.csv";
    const auto vtp = dir / "pathlines.vtp";
    fs::remove_all(dir);
    fs::create_directories(ensight_dir);
    const auto c = generate::make_case("ribbon-blender", {particle_count, 1});
    generate::RunOptions ro;
    ro.steps = steps;
    ro.progress = false;
    const auto run = generate::write_run(*c, ensight_dir, ro);
    const auto case_file = ensight_dir / run.case_file;
    convert::ConvertOptions co;
    co.progress = false;
    const auto converted = convert::convert_ensight(case_file, store_path, co);
    std::fprintf(stderr, "run: %.1f MB of EnSight, store %.1f MB, converted in %.2f s\n",
                 static_cast<double>(folder_bytes(ensight_dir)) / 1e6,
                 static_cast<double>(folder_bytes(store_path)) / 1e6, converted.seconds);

    // The store's side.
    const auto st = store::Store::open(store_path);
    const auto S = static_cast<std::size_t>(steps);
    filters::PathlineRequest request;
    request.all = true;
    filters::PathlineSummary csv_summary;
    CountingSink counted;
    Samples t_csv;
    Samples t_vtp;
    Samples t_count;
    Samples t_traj;
    store::Trajectories trajectories;
    for (int r = 0; r < reps + 1; ++r) {  // the first round warms
        Stopwatch watch;
        {
            filters::CsvPathlineSink sink(csv);
            csv_summary = filters::extract_pathlines(st, request, sink);
        }
        const auto a = watch.elapsed();
        watch = Stopwatch{};
        {
            filters::VtpPathlineSink sink(vtp);
            (void)filters::extract_pathlines(st, request, sink);
        }
        const auto v = watch.elapsed();
        watch = Stopwatch{};
        counted = CountingSink{};
        filters::extract_pathlines(st, request, counted);
        const auto b = watch.elapsed();
        watch = Stopwatch{};
        const auto ids = st.particle_ids(0, S - 1);
        trajectories = st.read_trajectories(ids, 0, S - 1, {});
        const auto d = watch.elapsed();
        if (r > 0) {
            t_csv.add(a);
            t_vtp.add(v);
            t_count.add(b);
            t_traj.add(d);
        }
    }
    const auto csv_bytes = fs::file_size(csv);
    const auto vtp_bytes = fs::file_size(vtp);
    const fs::path cli_vtp = dir / "all.vtp";
    const fs::path cli_csv = dir / "all.csv";
    const Samples t_cli_vtp = time_cli(granary, store_path, cli_vtp, reps);
    const Samples t_cli_csv = time_cli(granary, store_path, cli_csv, reps);
    if (fs::file_size(cli_vtp) != vtp_bytes || fs::file_size(cli_csv) != csv_bytes) {
        throw std::runtime_error("the command's files differ in size from the sinks' in process");
    }

    // VTK's side.
    Samples t_vtk;
    Samples t_vtk_read;
    VtkResult vtk;
    for (int r = 0; r < vtk_reps; ++r) {
        t_vtk_read.add(vtk_read_only(case_file));
        vtk = vtk_pathlines(case_file, S);
        t_vtk.add(vtk.times);
    }
    if (vtk_reps == 0) {  // the store's side alone (for profiling)
        std::printf(
            "extract_pathlines into CSV %.1f ms, counting %.1f ms, read_trajectories "
            "%.1f ms\n",
            median(t_csv.wall) * 1e3, median(t_count.wall) * 1e3, median(t_traj.wall) * 1e3);
        return 0;
    }
    const auto vtk_lines = static_cast<std::size_t>(vtk.lines->GetNumberOfLines());
    const auto vtk_points = static_cast<std::size_t>(vtk.lines->GetNumberOfPoints());
    const auto mismatches = compare(vtk.lines, trajectories);

    // What VTK makes of the particles' IDs.
    {
        vtkNew<vtkGenericEnSightReader> reader;
        reader->SetCaseFileName(case_file.c_str());
        reader->ReadAllVariablesOn();
        reader->ParticleCoordinatesByIndexOn();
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

    const auto vtk_t = t_vtk.median_times();
    std::printf(
        "\n### Pathlines of every particle: ribbon-blender %lld particles x %d steps, "
        "C binary\n\n",
        static_cast<long long>(particle_count), steps);
    std::printf("| what | time | CPU time | lines | points | vs VTK |\n");
    std::printf("| --- | ---: | ---: | ---: | ---: | ---: |\n");
    auto row = [&](const char* what, Times t, std::size_t lines, std::size_t points) {
        std::printf("| %s | %s | %s | %zu | %zu | %.0fx faster |\n", what,
                    fmt_seconds(t.wall).c_str(), fmt_seconds(t.cpu).c_str(), lines, points,
                    vtk_t.wall / t.wall);
    };
    row("`granary pathlines --all -o all.vtp`: fresh process, file committed",
        t_cli_vtp.median_times(), csv_summary.lines, csv_summary.samples);
    row("`granary pathlines --all -o all.csv`: fresh process, file committed",
        t_cli_csv.median_times(), csv_summary.lines, csv_summary.samples);
    row("store: extract_pathlines(all) into CsvPathlineSink", t_csv.median_times(),
        csv_summary.lines, csv_summary.samples);
    row("store: extract_pathlines(all) into VtpPathlineSink (ParaView's file, flushed)",
        t_vtp.median_times(), csv_summary.lines, csv_summary.samples);
    row("store: extract_pathlines(all) into a sink that only counts", t_count.median_times(),
        counted.lines, counted.points);
    row("store: particle_ids + read_trajectories (all attributes) alone", t_traj.median_times(),
        trajectories.ids.size(), trajectories.ids.size() * trajectories.steps);
    std::printf(
        "| VTK 9.1: vtkGenericEnSightReader + vtkTemporalPathLineFilter, %d time steps | "
        "%s | %s | %zu | %zu | 1 |\n",
        steps, fmt_seconds(vtk_t.wall).c_str(), fmt_seconds(vtk_t.cpu).c_str(), vtk_lines,
        vtk_points);
    const auto read_t = t_vtk_read.median_times();
    std::printf("| VTK 9.1: the reader alone over the %d time steps | %s | %s | | | |\n", steps,
                fmt_seconds(read_t.wall).c_str(), fmt_seconds(read_t.cpu).c_str());
    std::printf(
        "\nThe command: %.0fx faster than VTK into .vtp, %.0fx into .csv; CSV takes %.2fx the "
        "time of VTP.\n",
        vtk_t.wall / t_cli_vtp.median_times().wall, vtk_t.wall / t_cli_csv.median_times().wall,
        t_cli_csv.median_times().wall / t_cli_vtp.median_times().wall);
    std::printf(
        "\nVTP: %.1f MB, CSV: %.1f MB. VTK trails that differ from the store's trajectory of the "
        "same particle: %zu points/lines. Medians of %d (store, command) and %d (VTK) runs.\n",
        static_cast<double>(vtp_bytes) / 1e6, static_cast<double>(csv_bytes) / 1e6, mismatches,
        reps, vtk_reps);
    if (!keep) {
        fs::remove_all(dir);
    }
    std::printf("\npathlines_vtk_bench: %.0f s in all, load average %.2f at the end\n",
                seconds_since(total_start), load_average());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    return granary::bench::run_guarded("pathlines_vtk_bench", run_benchmark, argc, argv);
}
