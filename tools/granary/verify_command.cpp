// `granary verify`: reads every block of a Granary store against its checksum and checks that
// every step the manifest lists is whole. Exit 0 when intact; 1 with one line per problem.
#include <fmt/format.h>

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/log.h"
#include "core/progress.h"
#include "formats/store/manifest.h"
#include "formats/store/store_verify.h"
#include "tools/granary/command_table.h"

namespace granary::cli {
namespace {

namespace fs = std::filesystem;

struct VerifyRequest {
    std::string store;
    bool json = false;
};

// Hidden staging folders ".NAME.partial-PID" that a killed conversion into `store` left.
std::vector<std::string> leftover_staging(const fs::path& store) {
    std::vector<std::string> out;
    auto target = store;
    if (target.filename().empty()) {
        target = target.parent_path();
    }
    const auto prefix = "." + target.filename().string() + ".partial-";
    const auto parent = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(parent, ec)) {
        const auto name = e.path().filename().string();
        if (name.rfind(prefix, 0) == 0) {
            out.push_back(e.path().string());
        }
    }
    return out;
}

// Why `store` is not a store to verify, or nullopt when it has a manifest.
std::optional<std::string> absent_reason(const fs::path& store) {
    std::error_code ec;
    if (!fs::exists(store, ec)) {
        auto text = fmt::format("no store at '{}': it is absent or incomplete", store.string());
        const auto staging = leftover_staging(store);
        if (!staging.empty()) {
            text += fmt::format(" ('{}' is what an interrupted conversion left: not a store)",
                                staging.front());
        }
        return text;
    }
    if (!fs::is_directory(store, ec)) {
        return fmt::format("'{}' is a file, not a Granary store (a folder NAME.granary)",
                           store.string());
    }
    if (!fs::exists(store / store::kManifestName, ec)) {
        return fmt::format(
            "'{}' has no {}: the store is absent or incomplete (not a Granary store, or a "
            "conversion that never finished)",
            store.string(), store::kManifestName);
    }
    return std::nullopt;
}

nlohmann::json problem_json(const store::VerifyProblem& p) {
    nlohmann::json j = {{"file", p.file}, {"block", p.block}, {"reason", p.reason}};
    j["step"] = p.step ? nlohmann::json(*p.step) : nlohmann::json(nullptr);
    return j;
}

int report_unopenable(const VerifyRequest& r, const std::string& status, const std::string& file,
                      const std::string& reason) {
    if (r.json) {
        const nlohmann::json j = {
            {"store", r.store},
            {"status", status},
            {"intact", false},
            {"problems",
             nlohmann::json::array(
                 {{{"file", file}, {"step", nullptr}, {"block", ""}, {"reason", reason}}})}};
        fmt::print("{}\n", j.dump(2));
    }
    log::error("{}", reason);
    return kFailure;
}

}  // namespace

Action setup_verify(CLI::App& app) {
    auto r = std::make_shared<VerifyRequest>();
    app.add_option("store", r->store, "The Granary store to check, e.g. run.granary")->required();
    app.add_flag("--json", r->json, "Print the report as JSON");
    return [r]() -> int {
        const fs::path path(r->store);
        if (const auto reason = absent_reason(path)) {
            return report_unopenable(*r, "absent", store::kManifestName, *reason);
        }
        std::optional<store::Store> opened;
        try {
            opened.emplace(store::Store::open(path));
        } catch (const Error& e) {
            return report_unopenable(*r, "damaged", store::kManifestName, e.full_message());
        }
        const auto& s = *opened;
        ProgressBar bar("verify", s.manifest().chunks.size(), !r->json);
        const auto report =
            store::verify_store(s, [&bar](std::size_t, std::size_t) { bar.advance(); });
        bar.finish();
        if (r->json) {
            nlohmann::json j = {{"store", r->store},
                                {"status", report.intact() ? "intact" : "damaged"},
                                {"intact", report.intact()},
                                {"chunks", report.chunks},
                                {"steps", report.steps},
                                {"steps_intact", report.steps_intact},
                                {"blocks_checked", report.blocks_checked},
                                {"bytes_checked", report.bytes_checked},
                                {"problems_found", report.problems_found}};
            j["problems"] = nlohmann::json::array();
            for (const auto& p : report.problems) {
                j["problems"].push_back(problem_json(p));
            }
            fmt::print("{}\n", j.dump(2));
            return report.intact() ? kOk : kFailure;
        }
        if (report.intact()) {
            fmt::print("{}: intact: {} steps in {} chunks, {} blocks ({:.1f} MB) checked\n",
                       r->store, report.steps, report.chunks, report.blocks_checked,
                       static_cast<double>(report.bytes_checked) / 1e6);
            return kOk;
        }
        for (auto p : report.problems) {
            p.file = (path / p.file).string();
            fmt::print("{}\n", store::describe(p));
        }
        const auto hidden = report.problems_found - report.problems.size();
        log::error("{}: {} problem{}{}; {} of {} steps intact", r->store, report.problems_found,
                   report.problems_found == 1 ? "" : "s",
                   hidden > 0 ? fmt::format(" ({} more not shown)", hidden) : std::string(),
                   report.steps_intact, report.steps);
        return kFailure;
    };
}

}  // namespace granary::cli
