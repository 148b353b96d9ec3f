// `granary convert` as a user runs it (a fresh process, default heap, store flushed to disk)
// against reading the same EnSight files with VTK's vtkGenericEnSightReader and with our own
// reader alone, in one run on the same files (page cache warm for all); and the store's size
// against the EnSight input, lossless (every step compared bit for bit, matched by ID).
//
//   convert_bench [--case FILE.case] [--size-case FILE.case]... [--reps N] [--dir DIR]
//
// Without --case it writes the random walk of bench/random_walk_ensight.py (10^6 particles x
// 10 steps) under --dir.
#include <fmt/format.h>
#include <vtkGenericEnSightReader.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkNew.h>
#include <vtkPolyData.h>

#include <bit>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

#include "bench/bench_main.h"
#include "bench/bench_process.h"
#include "bench/bench_timing.h"
#include "bench/vtk_ensight.h"
#include "formats/ensight/ensight_run.h"
#include "formats/store/store_reader.h"

namespace fs = std::filesystem;
using namespace granary;
using namespace granary::bench;

namespace {

struct Options {
    fs::path case_file;
    std::vector<fs::path> size_cases;
    fs::path dir = "/tmp/granary-convert-bench";
    fs::path granary;
    int reps = 3;
};

double folder_bytes(const fs::path& dir) {
    std::uint64_t n = 0;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
        if (e.is_regular_file()) {
            n += e.file_size();
        }
    }
    return static_cast<double>(n);
}

// Our reader alone: open the case and load every step, exactly what the converter reads.
Times read_only(const fs::path& case_file) {
    const Stopwatch w;
    const auto run = ensight::EnsightRun::open(case_file);
    ensight::StepData d;
    std::size_t particles = 0;
    for (std::size_t s = 0; s < run.step_count(); ++s) {
        run.load_into(s, {}, d);
        particles += d.particles ? d.particles->count() : 0;
    }
    const auto t = w.elapsed();
    if (particles == 0) {
        throw std::runtime_error("the run has no measured particles");
    }
    return t;
}

// VTK's reader over every time step, every variable, as ParaView opens a run and plays it.
Times vtk_read(const fs::path& case_file) {
    const Stopwatch w;
    vtkNew<vtkGenericEnSightReader> reader;
    open_like_paraview(*reader, case_file);
    vtkIdType points = 0;
    for (const double t : time_values(*reader)) {
        reader->UpdateTimeStep(t);
        auto* out = reader->GetOutput();
        auto* particles = vtkPolyData::SafeDownCast(out->GetBlock(out->GetNumberOfBlocks() - 1));
        points += particles != nullptr ? particles->GetNumberOfPoints() : 0;
    }
    const auto elapsed = w.elapsed();
    if (points == 0) {
        throw std::runtime_error("VTK read no particles");
    }
    return elapsed;
}

Times convert_cli(const Options& o, const fs::path& case_file, const fs::path& store,
                  const std::vector<std::string>& extra) {
    fs::remove_all(store);
    std::vector<std::string> args = {"convert", case_file.string(), store.string(), "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    return run_process(o.granary.string(), args);
}

std::string fixed(double v, int digits) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", digits, v);
    return buf;
}

void speed_table(const Options& o) {
    const auto input = folder_bytes(o.case_file.parent_path());
    const auto fast = o.dir / "default.granary";
    const auto small = o.dir / "compact.granary";
    const auto t =
        interleaved({[&] { return read_only(o.case_file); }, [&] { return vtk_read(o.case_file); },
                     [&] { return convert_cli(o, o.case_file, fast, {}); },
                     [&] { return convert_cli(o, o.case_file, small, {"--compact"}); }},
                    o.reps);
    const char* names[] = {"read only (EnsightRun::open + load_into of every step)",
                           "VTK 9.1 vtkGenericEnSightReader, every step and variable",
                           "granary convert (defaults), fresh process",
                           "granary convert --compact, fresh process"};
    std::printf("| what | time | CPU time | MB/s of EnSight input | vs VTK's read |\n");
    std::printf("| --- | ---: | ---: | ---: | ---: |\n");
    for (std::size_t i = 0; i < t.size(); ++i) {
        std::printf("| %s | %s s | %s s | %s | %sx |\n", names[i], fixed(t[i].wall, 3).c_str(),
                    fixed(t[i].cpu, 3).c_str(), fixed(1e-6 * input / t[i].wall, 0).c_str(),
                    fixed(t[i].wall / t[1].wall, 2).c_str());
    }
    std::printf("\nEnSight input %s MB; stores: default %s MB, --compact %s MB\n\n",
                fixed(1e-6 * input, 1).c_str(), fixed(1e-6 * folder_bytes(fast), 1).c_str(),
                fixed(1e-6 * folder_bytes(small), 1).c_str());
}

bool same_bits(const float* a, const float* b, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
        if (std::bit_cast<std::uint32_t>(a[i]) != std::bit_cast<std::uint32_t>(b[i])) {
            return false;
        }
    }
    return true;
}

// One step of the store against the EnSight files, bit for bit, matched by ID.
bool same_step(const ensight::StepData& d, const store::ParticleStep& p,
               const std::vector<std::string>& names) {
    if (p.count() != d.particles->count()) {
        return false;
    }
    std::unordered_map<std::uint64_t, std::size_t> at;
    for (std::size_t i = 0; i < p.count(); ++i) {
        at[p.ids[i]] = i;
    }
    for (std::size_t j = 0; j < d.particles->count(); ++j) {
        const auto it = at.find(static_cast<std::uint64_t>(d.particles->ids[j]));
        if (it == at.end() ||
            !same_bits(&p.position[3 * it->second], &d.particles->xyz[3 * j], 3)) {
            return false;
        }
        for (std::size_t a = 0; a < names.size(); ++a) {
            const auto* v = d.find_variable(names[a]);
            const auto nc = static_cast<std::size_t>(v->components);
            if (!same_bits(&p.attributes[a][nc * it->second], &v->particle_values[nc * j], nc)) {
                return false;
            }
        }
    }
    return true;
}

// Every step of the store against the EnSight files (measured particles only: runs whose
// particles are a geometry part are checked by tests/converters/vtk_particle_part_test).
std::string lossless(const fs::path& case_file, const fs::path& store_path) {
    const auto run = ensight::EnsightRun::open(case_file);
    if (!run.definition().measured) {
        return "(a particle part: checked by vtk_particle_part_test)";
    }
    const auto store = store::Store::open(store_path);
    const auto names = store.attribute_names({});
    ensight::StepData d;
    for (std::size_t s = 0; s < run.step_count(); ++s) {
        run.load_into(s, {}, d);
        if (!d.particles || !same_step(d, store.read_step(s), names)) {
            return fmt::format("NO (step {})", s);
        }
    }
    return "yes (every step)";
}

void size_table(const Options& o) {
    std::printf("| run | EnSight MB | mode | store MB | store / EnSight | lossless |\n");
    std::printf("| --- | ---: | --- | ---: | ---: | --- |\n");
    std::vector<fs::path> cases = {o.case_file};
    cases.insert(cases.end(), o.size_cases.begin(), o.size_cases.end());
    const std::pair<const char*, std::vector<std::string>> modes[] = {
        {"default", {}}, {"--compact", {"--compact"}}, {"--no-predict", {"--no-predict"}}};
    for (const auto& c : cases) {
        const auto input = folder_bytes(c.parent_path());
        for (const auto& [mode, args] : modes) {
            const auto store = o.dir / "size.granary";
            (void)convert_cli(o, c, store, args);
            const auto bytes = folder_bytes(store);
            std::printf("| %s | %s | %s | %s | %s | %s |\n", c.parent_path().filename().c_str(),
                        fixed(1e-6 * input, 1).c_str(), mode, fixed(1e-6 * bytes, 1).c_str(),
                        fixed(bytes / input, 3).c_str(), lossless(c, store).c_str());
        }
    }
}

Options parse(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--case") {
            o.case_file = option_value(argc, argv, i);
        } else if (a == "--size-case") {
            o.size_cases.emplace_back(option_value(argc, argv, i));
        } else if (a == "--reps") {
            o.reps = std::stoi(option_value(argc, argv, i));
        } else if (a == "--dir") {
            o.dir = option_value(argc, argv, i);
        } else if (a == "--granary") {
            o.granary = option_value(argc, argv, i);
        } else {
            throw std::runtime_error("unknown option " + a);
        }
    }
    const auto self = fs::read_symlink("/proc/self/exe");
    if (o.granary.empty()) {
        o.granary = self.parent_path().parent_path() / "tools/granary/granary";
    }
    fs::create_directories(o.dir);
    if (o.case_file.empty()) {
        const auto script = fs::path(GRANARY_SOURCE_DIR) / "bench/random_walk_ensight.py";
        const auto out = o.dir / "random_walk";
        o.case_file = out / "random_walk.case";
        if (!fs::exists(o.case_file)) {
            (void)run_process("/usr/bin/python3", {script.string(), "--out", out.string()});
        }
    }
    return o;
}

int run(int argc, char** argv) {
    const auto o = parse(argc, argv);
    std::printf("## convert: %s (medians of %d)\n\n", o.case_file.c_str(), o.reps);
    speed_table(o);
    std::printf("## store size\n\n");
    size_table(o);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    return run_guarded("convert_bench", run, argc, argv);
}
