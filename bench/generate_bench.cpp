// How fast `granary generate` writes a run, against a raw write of the same bytes into the same
// number of files measured in the same run (the floor any writer can reach on this disk).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "tools/generate/dem_case.h"
#include "tools/generate/run_writer.h"

namespace fs = std::filesystem;
using namespace granary;

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Writes `sizes` files of zeros-and-pattern bytes from one buffer: no formatting, no model.
double raw_write_seconds(const fs::path& dir, const std::vector<std::uintmax_t>& sizes) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::vector<char> buffer(*std::max_element(sizes.begin(), sizes.end()));
    for (std::size_t i = 0; i < buffer.size(); ++i) {
        buffer[i] = static_cast<char>(i * 31);
    }
    const auto start = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < sizes.size(); ++i) {
        std::FILE* f = std::fopen((dir / std::to_string(i)).c_str(), "wb");
        std::fwrite(buffer.data(), 1, sizes[i], f);
        std::fclose(f);
    }
    return seconds_since(start);
}

void generate_run(benchmark::State& state, const char* case_name, ensight::Encoding encoding) {
    const auto c = generate::make_case(case_name, {});
    const fs::path dir = fs::temp_directory_path() / "granary-bench-generate";
    const fs::path raw = fs::temp_directory_path() / "granary-bench-raw";
    generate::RunOptions o;
    o.steps = 50;
    o.progress = false;
    o.write.encoding = encoding;
    // Page-cache write-back from the previous iteration disturbs single timings, so the
    // fastest of several is reported for each side.
    double generate_seconds = 1e30;
    double raw_seconds = 1e30;
    double model_seconds = 1e30;
    std::uint64_t bytes = 0;
    for (auto _ : state) {
        fs::remove_all(dir);
        fs::create_directories(dir);
        const auto start = std::chrono::steady_clock::now();
        const auto summary = generate::write_run(*c, dir, o);
        generate_seconds = std::min(generate_seconds, seconds_since(start));
        bytes = summary.bytes;

        state.PauseTiming();
        std::vector<std::uintmax_t> sizes;
        for (const auto& e : fs::directory_iterator(dir)) {
            sizes.push_back(e.file_size());
        }
        raw_seconds = std::min(raw_seconds, raw_write_seconds(raw, sizes));
        const auto model_start = std::chrono::steady_clock::now();
        for (int step = 0; step < o.steps; ++step) {
            benchmark::DoNotOptimize(c->particles(step * c->default_dt()));
        }
        model_seconds = std::min(model_seconds, seconds_since(model_start));
        state.ResumeTiming();
    }
    state.counters["MB"] = static_cast<double>(bytes) / 1e6;
    state.counters["generate_s"] = generate_seconds;
    state.counters["raw_write_s"] = raw_seconds;
    state.counters["model_s"] = model_seconds;
    state.counters["ratio_vs_raw"] = generate_seconds / raw_seconds;
    fs::remove_all(dir);
    fs::remove_all(raw);
}

}  // namespace

BENCHMARK_CAPTURE(generate_run, ribbon_blender_cbinary, "ribbon-blender",
                  ensight::Encoding::c_binary)
    ->Unit(benchmark::kSecond)
    ->Iterations(5);
BENCHMARK_CAPTURE(generate_run, ribbon_blender_fbinary, "ribbon-blender",
                  ensight::Encoding::fortran_binary)
    ->Unit(benchmark::kSecond)
    ->Iterations(5);
BENCHMARK_CAPTURE(generate_run, ribbon_blender_ascii, "ribbon-blender", ensight::Encoding::ascii)
    ->Unit(benchmark::kSecond)
    ->Iterations(3);
BENCHMARK_CAPTURE(generate_run, conveyor_cbinary, "conveyor", ensight::Encoding::c_binary)
    ->Unit(benchmark::kSecond)
    ->Iterations(5);
BENCHMARK_CAPTURE(generate_run, spouted_bed_cbinary, "spouted-bed", ensight::Encoding::c_binary)
    ->Unit(benchmark::kSecond)
    ->Iterations(5);

BENCHMARK_MAIN();
