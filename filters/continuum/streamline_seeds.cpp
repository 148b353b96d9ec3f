#include "filters/continuum/streamline_seeds.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <optional>
#include <string>

#include "core/error.h"

namespace granary::filters {
namespace {

constexpr std::string_view kSeedForms =
    "line:X0,Y0,Z0:X1,Y1,Z1:N, plane:OX,OY,OZ:NX,NY,NZ:SIZE:N or points:FILE";

// The whole of `word` as a finite double, or nothing.
std::optional<double> to_double(std::string_view word) {
    if (word.size() > 1 && word.front() == '+') {
        word.remove_prefix(1);  // from_chars takes no plus sign, people write one
    }
    double v = 0.0;
    const auto* end = word.data() + word.size();
    const auto [ptr, ec] = std::from_chars(word.data(), end, v);
    if (ec != std::errc{} || ptr != end || !std::isfinite(v)) {
        return std::nullopt;
    }
    return v;
}

std::vector<std::string_view> split_on(std::string_view text, char sep) {
    std::vector<std::string_view> parts;
    std::size_t start = 0;
    while (true) {
        const auto at = text.find(sep, start);
        parts.push_back(text.substr(start, at == std::string_view::npos ? at : at - start));
        if (at == std::string_view::npos) {
            return parts;
        }
        start = at + 1;
    }
}

[[noreturn]] void bad_spec(std::string_view spec, std::string_view why) {
    throw ValueError(fmt::format("--seeds '{}': {} (expected {})", spec, why, kSeedForms));
}

Point3 parse_point(std::string_view spec, std::string_view text) {
    const auto parts = split_on(text, ',');
    if (parts.size() != 3) {
        bad_spec(spec, fmt::format("'{}' is not three comma-separated numbers", text));
    }
    Point3 p{};
    for (std::size_t a = 0; a < 3; ++a) {
        const auto v = to_double(parts[a]);
        if (!v) {
            bad_spec(spec, fmt::format("'{}' is not a number", parts[a]));
        }
        p[a] = *v;
    }
    return p;
}

double parse_scalar(std::string_view spec, std::string_view text) {
    const auto v = to_double(text);
    if (!v) {
        bad_spec(spec, fmt::format("'{}' is not a number", text));
    }
    return *v;
}

std::size_t parse_count(std::string_view spec, std::string_view text) {
    std::size_t n = 0;
    const auto* end = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(text.data(), end, n);
    if (ec != std::errc{} || ptr != end || n == 0) {
        bad_spec(spec, fmt::format("'{}' is not a positive whole number of seeds", text));
    }
    return n;
}

Point3 cross(const Point3& a, const Point3& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

double norm(const Point3& a) {
    return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

Point3 unit(const Point3& a) {
    const double n = norm(a);
    return {a[0] / n, a[1] / n, a[2] / n};
}

// The numbers of one line of a points file, or nothing when it holds none (a header).
std::optional<Point3> parse_point_line(const std::filesystem::path& path, std::uint64_t line_no,
                                       const std::string& line) {
    std::vector<double> numbers;
    std::vector<std::string_view> words;
    std::size_t start = std::string::npos;
    for (std::size_t i = 0; i <= line.size(); ++i) {
        const bool sep = i == line.size() || line[i] == ',' || line[i] == ' ' || line[i] == '\t' ||
                         line[i] == ';' || line[i] == '\r';
        if (!sep && start == std::string::npos) {
            start = i;
        } else if (sep && start != std::string::npos) {
            words.emplace_back(line.data() + start, i - start);
            start = std::string::npos;
        }
    }
    std::optional<std::string_view> not_a_number;
    for (const auto w : words) {
        const auto v = to_double(w);
        if (v) {
            numbers.push_back(*v);
        } else if (!not_a_number) {
            not_a_number = w;
        }
    }
    if (numbers.empty()) {
        return std::nullopt;  // a header, if it is the first line; the caller decides
    }
    if (not_a_number) {
        throw FormatError(path.string(), line_no, std::nullopt,
                          fmt::format("'{}' is not a number (expected X Y Z)", *not_a_number));
    }
    if (numbers.size() != 3) {
        throw FormatError(
            path.string(), line_no, std::nullopt,
            fmt::format("{} numbers (expected the three coordinates X Y Z)", numbers.size()));
    }
    return Point3{numbers[0], numbers[1], numbers[2]};
}

}  // namespace

std::vector<Point3> line_seeds(const Point3& a, const Point3& b, std::size_t count) {
    if (count == 0) {
        throw ValueError("a seed line needs at least one point");
    }
    std::vector<Point3> seeds;
    seeds.reserve(count);
    for (std::size_t i = 0; i < count; ++i) {
        const double t = count == 1 ? 0.5 : static_cast<double>(i) / static_cast<double>(count - 1);
        seeds.push_back(
            {a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])});
    }
    return seeds;
}

std::vector<Point3> plane_seeds(const Point3& origin, const Point3& normal, double size,
                                std::size_t count) {
    if (!(norm(normal) > 0.0) || !(size >= 0.0) || count == 0) {
        throw ValueError(fmt::format(
            "a seed plane needs a non-zero normal, a size >= 0 and a count > 0 (got normal "
            "({}, {}, {}), size {}, count {})",
            normal[0], normal[1], normal[2], size, count));
    }
    const Point3 n = unit(normal);
    // The axis least parallel to the normal gives a well-conditioned first edge.
    Point3 e{0.0, 0.0, 0.0};
    int least = 0;
    for (int a = 1; a < 3; ++a) {
        least = std::abs(n[a]) < std::abs(n[least]) ? a : least;
    }
    e[least] = 1.0;
    const Point3 u = unit(cross(n, e));
    const Point3 v = cross(n, u);
    std::vector<Point3> seeds;
    seeds.reserve(count * count);
    const auto along = [&](std::size_t i) {
        return count == 1 ? 0.0
                          : size * (static_cast<double>(i) / static_cast<double>(count - 1) - 0.5);
    };
    for (std::size_t j = 0; j < count; ++j) {
        for (std::size_t i = 0; i < count; ++i) {
            const double s = along(i);
            const double t = along(j);
            seeds.push_back({origin[0] + s * u[0] + t * v[0], origin[1] + s * u[1] + t * v[1],
                             origin[2] + s * u[2] + t * v[2]});
        }
    }
    return seeds;
}

std::vector<Point3> read_seed_points(const std::filesystem::path& path) {
    std::ifstream in(path);
    if (!in) {
        throw IoError(fmt::format("cannot read the seed points file '{}'", path.string()));
    }
    std::vector<Point3> seeds;
    std::string line;
    std::uint64_t line_no = 0;
    bool first = true;
    while (std::getline(in, line)) {
        ++line_no;
        const auto text = line.find_first_not_of(" \t\r");
        if (text == std::string::npos || line[text] == '#') {
            continue;
        }
        const auto p = parse_point_line(path, line_no, line);
        if (p) {
            seeds.push_back(*p);
        } else if (!first) {
            throw FormatError(path.string(), line_no, std::nullopt,
                              "a line without numbers after the first (expected X Y Z)");
        }
        first = false;
    }
    if (in.bad()) {
        throw IoError(fmt::format("reading the seed points file '{}' failed", path.string()));
    }
    if (seeds.empty()) {
        throw FormatError(path.string(), std::nullopt, std::nullopt, "no seed points in the file");
    }
    return seeds;
}

std::vector<Point3> parse_seeds(std::string_view spec) {
    const auto colon = spec.find(':');
    const auto kind = spec.substr(0, colon);
    if (colon == std::string_view::npos) {
        bad_spec(spec, "no kind");
    }
    const auto rest = spec.substr(colon + 1);
    if (kind == "points") {
        if (rest.empty()) {
            bad_spec(spec, "no file");
        }
        return read_seed_points(std::filesystem::path(std::string(rest)));
    }
    const auto parts = split_on(rest, ':');
    if (kind == "line") {
        if (parts.size() != 3) {
            bad_spec(spec, "a line is two points and a count");
        }
        return line_seeds(parse_point(spec, parts[0]), parse_point(spec, parts[1]),
                          parse_count(spec, parts[2]));
    }
    if (kind == "plane") {
        if (parts.size() != 4) {
            bad_spec(spec, "a plane is an origin, a normal, a size and a count");
        }
        const double size = parse_scalar(spec, parts[2]);
        if (size < 0.0) {
            bad_spec(spec, "the size is negative");
        }
        return plane_seeds(parse_point(spec, parts[0]), parse_point(spec, parts[1]), size,
                           parse_count(spec, parts[3]));
    }
    bad_spec(spec, fmt::format("unknown kind '{}'", kind));
}

}  // namespace granary::filters
