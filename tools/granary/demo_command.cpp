// `granary demo`: the data set and summary that README's first command shows.
#include <memory>

#include "tools/granary/command_table.h"
#include "tools/granary/generate_command.h"

namespace granary::cli {

Action setup_demo(CLI::App& app) {
    auto out = std::make_shared<std::filesystem::path>("build/demo");
    app.add_option("out-dir", *out, "Folder for the demo data sets")->default_str("build/demo");
    return [out]() {
        GenerateRequest request;
        request.case_name = "ribbon-blender";
        request.out_dir = *out / "ribbon-blender";
        request.force = true;
        const auto summary = run_generate(request);
        print_summary(summary, request);
        return kOk;
    };
}

}  // namespace granary::cli
