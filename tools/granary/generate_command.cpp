#include "tools/granary/generate_command.h"

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>

#include "core/staged_directory.h"
#include "tools/generate/dem_case.h"
#include "tools/granary/command_table.h"

namespace granary::cli {
namespace {

using ensight::ByteOrder;
using ensight::Dialect;
using ensight::Encoding;
using ensight::IdMode;

const std::map<std::string, Dialect> kDialects{{"6", Dialect::ensight6}, {"gold", Dialect::gold}};
const std::map<std::string, Encoding> kEncodings{{"ascii", Encoding::ascii},
                                                 {"cbinary", Encoding::c_binary},
                                                 {"fbinary", Encoding::fortran_binary}};
const std::map<std::string, ByteOrder> kOrders{{"little", ByteOrder::little},
                                               {"big", ByteOrder::big}};
const std::map<std::string, bool> kIds{{"given", true}, {"off", false}};

template <typename T>
std::string name_of(const std::map<std::string, T>& table, T value) {
    for (const auto& [name, v] : table) {
        if (v == value) {
            return name;
        }
    }
    return "?";
}

std::string encoding_words(const generate::RunOptions& o) {
    const auto& w = o.write;
    std::string text = fmt::format("EnSight {}, {}", w.dialect == Dialect::gold ? "Gold" : "6",
                                   name_of(kEncodings, w.encoding));
    if (w.encoding != Encoding::ascii) {
        text += fmt::format(", {}-endian", name_of(kOrders, w.byte_order));
    }
    return text;
}

}  // namespace

generate::RunSummary run_generate(const GenerateRequest& r) {
    const auto c = generate::make_case(r.case_name, {r.particles, r.run.seed});
    StagedDirectory out(r.out_dir, r.force);
    auto summary = generate::write_run(*c, out.path(), r.run);
    out.commit();
    return summary;
}

void print_summary(const generate::RunSummary& s, const GenerateRequest& r) {
    const auto [min_count, max_count] =
        std::minmax_element(s.particle_counts.begin(), s.particle_counts.end());
    const double dt = s.times.size() > 1 ? s.times[1] - s.times[0] : 0.0;
    const auto case_path = (r.out_dir / s.case_file).string();
    if (r.json) {
        nlohmann::json j;
        j["case"] = s.case_name;
        j["description"] = s.description;
        j["case_file"] = case_path;
        j["encoding"] = encoding_words(r.run);
        j["steps"] = s.times.size();
        j["time_first"] = s.times.front();
        j["time_last"] = s.times.back();
        j["dt"] = dt;
        j["particle_counts"] = s.particle_counts;
        j["variables"] = s.variables;
        for (const auto& p : s.parts) {
            j["parts"].push_back({{"number", p.number},
                                  {"name", p.name},
                                  {"element_type", p.element_type},
                                  {"nodes", p.nodes},
                                  {"elements", p.elements},
                                  {"moving", p.moving}});
        }
        j["files"] = s.files;
        j["bytes"] = s.bytes;
        j["seconds"] = s.seconds;
        fmt::print("{}\n", j.dump(2));
        return;
    }
    fmt::print("{}: {}\n", s.case_name, s.description);
    fmt::print("  case file  {} ({})\n", case_path, encoding_words(r.run));
    fmt::print("  steps      {}, t = {} .. {} s (dt {} s)\n", s.times.size(), s.times.front(),
               s.times.back(), dt);
    fmt::print("  particles  {} to {} per step, ids {}{}\n", *min_count, *max_count,
               r.run.particle_ids ? "given" : "off (file order)",
               r.run.shuffle ? ", order shuffled every step" : "");
    for (const auto& p : s.parts) {
        fmt::print("  part {:<5} {:<14} {:>7} {} {:>7} nodes{}\n", p.number, p.name, p.elements,
                   p.element_type, p.nodes, p.moving ? "  (moving)" : "");
    }
    for (const auto& v : s.variables) {
        fmt::print("  variable   {}\n", v);
    }
    fmt::print("  written    {} files, {:.1f} MB in {:.2f} s ({:.0f} MB/s)\n", s.files,
               static_cast<double>(s.bytes) / 1e6, s.seconds,
               static_cast<double>(s.bytes) / 1e6 / std::max(s.seconds, 1e-9));
}

Action setup_generate(CLI::App& app) {
    auto r = std::make_shared<GenerateRequest>();
    // The words as typed; mapped to values once parsing has checked them.
    struct Words {
        std::string format = "gold";
        std::string encoding = "cbinary";
        std::string endian = "little";
        std::string ids = "given";
    };
    auto words = std::make_shared<Words>();

    std::vector<std::string> names;
    for (const auto n : generate::case_names()) {
        names.emplace_back(n);
    }
    app.add_option("case", r->case_name, "Which run to generate")
        ->required()
        ->check(CLI::IsMember(names));
    app.add_option("out-dir", r->out_dir, "Folder to create (written atomically)")->required();
    app.add_option("--particles", r->particles,
                   "Particle count (conveyor: steady-state count); default: the case's")
        ->check(CLI::Range(std::int64_t{1}, std::int64_t{20'000'000}));
    app.add_option("--steps", r->run.steps, "Number of time steps")
        ->default_val(50)
        ->check(CLI::Range(1, 99'999));
    app.add_option("--dt", r->run.dt, "Time step in seconds; default: the case's")
        ->check(CLI::PositiveNumber);
    auto choice = [&app](const char* flag, auto& table, std::string& value, const char* help) {
        std::vector<std::string> allowed;
        allowed.reserve(table.size());
        for (const auto& [word, v] : table) {
            allowed.push_back(word);
        }
        app.add_option(flag, value, help)->check(CLI::IsMember(allowed))->capture_default_str();
    };
    choice("--format", kDialects, words->format, "EnSight dialect");
    choice("--encoding", kEncodings, words->encoding, "How numbers are stored");
    choice("--endian", kOrders, words->endian, "Byte order of binary files");
    choice("--ids", kIds, words->ids, "Particle, node and element ids");
    app.add_flag("--shuffle", r->run.shuffle,
                 "Write particles in a different order every step, as parallel solvers do");
    app.add_option("--seed", r->run.seed, "Seed of every random choice")->default_val(1);
    app.add_flag("--force", r->force, "Replace the output folder if it exists");
    app.add_flag("--json", r->json, "Print the summary as JSON");
    auto quiet_flag = std::make_shared<bool>(false);
    app.add_flag("--quiet", *quiet_flag, "No progress bar");

    return [=]() {
        GenerateRequest request = *r;
        const bool ids = kIds.at(words->ids);
        request.run.write.dialect = kDialects.at(words->format);
        request.run.write.encoding = kEncodings.at(words->encoding);
        request.run.write.byte_order = kOrders.at(words->endian);
        request.run.write.node_ids = ids ? IdMode::given : IdMode::off;
        request.run.write.element_ids = request.run.write.node_ids;
        request.run.particle_ids = ids;
        request.run.progress = !*quiet_flag && !request.json;
        const auto summary = run_generate(request);
        print_summary(summary, request);
        return kOk;
    };
}

}  // namespace granary::cli
