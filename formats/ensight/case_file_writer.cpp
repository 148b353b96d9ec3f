#include "formats/ensight/case_file_writer.h"

#include <fmt/format.h>

#include <algorithm>

#include "core/error.h"
#include "formats/ensight/record_writer.h"

namespace granary::ensight {
namespace {

void check_token(const std::string& what, const std::string& text) {
    if (text.empty() || text.find_first_of(" \t\r\n\"#") != std::string::npos) {
        throw ValueError(
            fmt::format("case file {} '{}' must be one token without blanks, "
                        "quotes or '#'",
                        what, text));
    }
}

std::string time_prefix(bool transient) {
    return transient ? "1 " : "";
}

}  // namespace

std::string step_file_name(const std::string& pattern, int number) {
    const auto first = pattern.find('*');
    if (first == std::string::npos) {
        return pattern;
    }
    const auto last = pattern.find_first_not_of('*', first);
    const auto width = (last == std::string::npos ? pattern.size() : last) - first;
    auto digits = fmt::format("{:0{}d}", number, width);
    if (digits.size() > width) {
        throw ValueError(
            fmt::format("step number {} does not fit the {} wildcard characters of "
                        "'{}'",
                        number, width, pattern));
    }
    return pattern.substr(0, first) + digits + pattern.substr(first + width);
}

void write_case_file(const std::filesystem::path& path, const CaseFile& c) {
    check_token("model file", c.model_file);
    if (!c.measured_file.empty()) {
        check_token("measured file", c.measured_file);
    }
    for (const auto& v : c.variables) {
        check_token("variable name", v.name);
        check_token("variable file", v.file);
    }
    if (c.times.empty()) {
        throw ValueError("a case file needs at least one time step");
    }
    if (!std::is_sorted(c.times.begin(), c.times.end())) {
        throw ValueError("case file time values must not decrease");
    }

    std::string text = "FORMAT\n";
    text += c.dialect == Dialect::gold ? "type: ensight gold\n" : "type: ensight\n";
    text += "\nGEOMETRY\n";
    text += fmt::format("model: {}{}\n", time_prefix(c.model_transient), c.model_file);
    if (!c.measured_file.empty()) {
        text += fmt::format("measured: {}{}\n", time_prefix(c.measured_transient), c.measured_file);
    }
    if (!c.variables.empty()) {
        text += "\nVARIABLE\n";
        for (const auto& v : c.variables) {
            text += fmt::format("{}: {}{} {}\n", v.kind, time_prefix(v.transient), v.name, v.file);
        }
    }
    text += "\nTIME\ntime set: 1\n";
    text += fmt::format("number of steps: {}\n", c.times.size());
    text += fmt::format("filename start number: {}\n", c.start_number);
    text += fmt::format("filename increment: {}\n", c.increment);
    text += "time values:\n";
    for (std::size_t i = 0; i < c.times.size(); ++i) {
        // Shortest text that reads back as the same double; five values per line.
        const bool end = i % 5 == 4 || i + 1 == c.times.size();
        text += fmt::format("{}{}", c.times[i], end ? "\n" : " ");
    }

    OutputFile file(path);
    file.write(text.data(), text.size());
    file.close();
}

}  // namespace granary::ensight
