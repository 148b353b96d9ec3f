// Reading one 1,000,000-particle measured step with two variables (radius, velocity), C binary
// and ASCII: (a) a raw read of the same bytes, (b) Granary's EnsightRun::load, (c) VTK's
// vtkGenericEnSightReader, all in the same run on the same files (page cache warm for all).
#include <benchmark/benchmark.h>
#include <vtkGenericEnSightReader.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkNew.h>
#include <vtkPolyData.h>

#include <malloc.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <random>
#include <vector>

#include "bench/vtk_ensight.h"
#include "formats/ensight/case_file_writer.h"
#include "formats/ensight/ensight_run.h"
#include "formats/ensight/geometry_writer.h"
#include "formats/ensight/variable_writer.h"

namespace fs = std::filesystem;
using namespace granary::ensight;

namespace {

constexpr std::size_t kParticles = 1'000'000;

fs::path make_case(Encoding encoding) {
    const auto dir = fs::temp_directory_path() /
                     (encoding == Encoding::ascii ? "granary-read-ascii" : "granary-read-cbinary");
    const auto case_file = dir / "particles.case";
    if (fs::exists(case_file)) {
        return case_file;
    }
    fs::create_directories(dir);
    const WriteOptions o{Dialect::gold, encoding, ByteOrder::little, IdMode::off, IdMode::off};
    // VTK's legacy readers need a model file, so a one-triangle part stands beside the particles.
    Part p;
    p.name = "wall";
    p.x = {0, 1, 0};
    p.y = {0, 0, 1};
    p.z = {0, 0, 0};
    p.blocks.push_back({ElementType::tria3, {0, 1, 2}, {}, {}, {}});
    write_geometry(dir / "wall.geo", std::vector<Part>{p}, o, "wall");
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    MeasuredParticles m;
    std::vector<float> radius(kParticles), velocity(3 * kParticles);
    for (std::size_t i = 0; i < kParticles; ++i) {
        m.ids.push_back(static_cast<std::int32_t>(i + 1));
        m.xyz.insert(m.xyz.end(), {u(rng), u(rng), u(rng)});
        radius[i] = 0.003f * (1.0f + 0.1f * u(rng));
        velocity[3 * i] = u(rng);
        velocity[3 * i + 1] = u(rng);
        velocity[3 * i + 2] = u(rng);
    }
    write_measured_geometry(dir / "particles.mgeo", m, o, "particles");
    write_measured_variable(dir / "particles.radius", radius, 1, o, "radius");
    write_measured_variable(dir / "particles.velocity", velocity, 3, o, "velocity");
    CaseFile c;
    c.dialect = Dialect::gold;
    c.model_file = "wall.geo";
    c.measured_file = "particles.mgeo";
    c.measured_transient = false;
    c.variables = {{"scalar per measured node", "radius", "particles.radius", false},
                   {"vector per measured node", "velocity", "particles.velocity", false}};
    c.times = {0.0};
    write_case_file(case_file, c);
    return case_file;
}

std::uint64_t data_bytes(const fs::path& case_file) {
    std::uint64_t total = 0;
    for (const char* name : {"particles.mgeo", "particles.radius", "particles.velocity"}) {
        total += fs::file_size(case_file.parent_path() / name);
    }
    return total;
}

void report(benchmark::State& state, std::uint64_t bytes) {
    state.SetBytesProcessed(static_cast<std::int64_t>(bytes) * state.iterations());
    state.SetItemsProcessed(static_cast<std::int64_t>(kParticles) * state.iterations());
}

// The floor: the step's files read into freshly allocated memory and held together, as a
// reader's output must be.
void raw_read(benchmark::State& state, Encoding encoding) {
    const auto case_file = make_case(encoding);
    for (auto _ : state) {
        std::vector<std::unique_ptr<char[]>> buffers;
        for (const char* name : {"particles.mgeo", "particles.radius", "particles.velocity"}) {
            const auto path = case_file.parent_path() / name;
            const auto size = fs::file_size(path);
            buffers.emplace_back(new char[size]);
            std::FILE* f = std::fopen(path.c_str(), "rb");
            benchmark::DoNotOptimize(std::fread(buffers.back().get(), 1, size, f));
            std::fclose(f);
            benchmark::ClobberMemory();
        }
    }
    report(state, data_bytes(case_file));
}

void granary_read(benchmark::State& state, Encoding encoding) {
    const auto case_file = make_case(encoding);
    for (auto _ : state) {
        const auto run = EnsightRun::open(case_file);
        auto step = run.load(0, {false, true, {}, true});
        benchmark::DoNotOptimize(step.particles->xyz.data());
        if (step.particles->count() != kParticles) {
            state.SkipWithError("wrong particle count");
        }
    }
    report(state, data_bytes(case_file));
}

// The second phase alone: the run opened once (as a viewer or converter does), then the step
// loaded again and again.
void granary_load(benchmark::State& state, Encoding encoding) {
    const auto case_file = make_case(encoding);
    const auto run = EnsightRun::open(case_file);
    for (auto _ : state) {
        auto step = run.load(0, {false, true, {}, true});
        benchmark::DoNotOptimize(step.particles->xyz.data());
        if (step.particles->count() != kParticles) {
            state.SkipWithError("wrong particle count");
        }
    }
    report(state, data_bytes(case_file));
}

// The second phase as a converter or viewer runs it, step after step into the same StepData:
// the arrays of the last step are read into again instead of being allocated and zeroed.
void granary_load_into(benchmark::State& state, Encoding encoding) {
    const auto case_file = make_case(encoding);
    const auto run = EnsightRun::open(case_file);
    granary::ensight::StepData step;
    for (auto _ : state) {
        run.load_into(0, {false, true, {}, true}, step);
        benchmark::DoNotOptimize(step.particles->xyz.data());
        if (step.particles->count() != kParticles) {
            state.SkipWithError("wrong particle count");
        }
    }
    report(state, data_bytes(case_file));
}

void vtk_read(benchmark::State& state, Encoding encoding) {
    const auto case_file = make_case(encoding);
    for (auto _ : state) {
        vtkNew<vtkGenericEnSightReader> reader;
        granary::bench::open_like_paraview(*reader, case_file);
        reader->Update();
        auto* out = reader->GetOutput();
        auto* particles = vtkPolyData::SafeDownCast(out->GetBlock(out->GetNumberOfBlocks() - 1));
        if (particles == nullptr ||
            static_cast<std::size_t>(particles->GetNumberOfPoints()) != kParticles) {
            state.SkipWithError("VTK did not read the particles");
        }
    }
    report(state, data_bytes(case_file));
}

}  // namespace

BENCHMARK_CAPTURE(raw_read, cbinary, Encoding::c_binary)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(granary_read, cbinary, Encoding::c_binary)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(granary_load, cbinary, Encoding::c_binary)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(granary_load_into, cbinary, Encoding::c_binary)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(vtk_read, cbinary, Encoding::c_binary)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(raw_read, ascii, Encoding::ascii)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(granary_read, ascii, Encoding::ascii)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(granary_load, ascii, Encoding::ascii)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(granary_load_into, ascii, Encoding::ascii)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(vtk_read, ascii, Encoding::ascii)->Unit(benchmark::kMillisecond);

// First-touch page faults cost about 5 µs per 4 KiB page on the virtual machines this runs on,
// and glibc returns large freed blocks to the system, so which reader runs after which would
// decide the table. Keeping freed memory in the process gives every reader the same warm heap,
// so the figures compare the readers' work, not the order they ran in.
int main(int argc, char** argv) {
    mallopt(M_MMAP_THRESHOLD, 1 << 30);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
