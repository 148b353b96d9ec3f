// `granary`: the command line. Only this layer catches exceptions and chooses exit codes.
#include <fmt/format.h>

#include <cstdio>

#include "core/error.h"
#include "tools/granary/command_table.h"

using granary::cli::ExitCode;

int main(int argc, char** argv) {
    CLI::App app{"granary: fast, exact visualisation and measurement of DEM particle runs"};
    app.require_subcommand(1, 1);
    app.fallthrough(false);
    app.footer("Run 'granary <command> --help' for a command's options.");

    granary::cli::Action action;
    for (const auto& command : granary::cli::commands()) {
        CLI::App* sub = app.add_subcommand(std::string(command.name), std::string(command.help));
        auto run = command.setup(*sub);
        sub->callback([&action, run] { action = run; });
    }

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::string message = e.what();
        if (argc > 1 && app.get_subcommands().empty()) {
            const auto suggestion = granary::cli::closest_command(argv[1]);
            if (!suggestion.empty()) {
                message += fmt::format(" (did you mean '{}'?)", suggestion);
            }
        }
        fmt::print(stderr, "granary: {}\nRun 'granary --help' for the commands and options.\n",
                   message);
        return ExitCode::kUsage;
    }

    try {
        return action();
    } catch (const granary::ValueError& e) {
        fmt::print(stderr, "granary: {}\n", e.full_message());
        return ExitCode::kUsage;
    } catch (const granary::Error& e) {
        fmt::print(stderr, "granary: {}\n", e.full_message());
        return ExitCode::kFailure;
    } catch (const std::exception& e) {
        fmt::print(stderr, "granary: unexpected error: {}\n", e.what());
        return ExitCode::kFailure;
    }
}
