#include "tools/generate/run_writer.h"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <numeric>

#include "core/error.h"
#include "core/progress.h"
#include "formats/ensight/case_file_writer.h"
#include "formats/ensight/geometry_writer.h"
#include "formats/ensight/variable_writer.h"
#include "tools/generate/random.h"

namespace fs = std::filesystem;

namespace granary::generate {
namespace {

constexpr std::size_t kIdsPerPart = 1'000'000;
constexpr int kMaxSteps = 99'999;  // five wildcard digits

std::vector<ensight::Part> to_parts(const std::vector<Surface>& surfaces) {
    std::vector<ensight::Part> parts;
    parts.reserve(surfaces.size());
    for (std::size_t i = 0; i < surfaces.size(); ++i) {
        const auto& s = surfaces[i];
        ensight::Part p;
        p.number = static_cast<int>(i + 1);
        p.name = s.name;
        p.x.reserve(s.nodes.size());
        p.y.reserve(s.nodes.size());
        p.z.reserve(s.nodes.size());
        for (std::size_t n = 0; n < s.nodes.size(); ++n) {
            p.x.push_back(static_cast<float>(s.nodes[n].x));
            p.y.push_back(static_cast<float>(s.nodes[n].y));
            p.z.push_back(static_cast<float>(s.nodes[n].z));
            p.node_ids.push_back(node_id(p.number, n));
        }
        ensight::ElementBlock b{s.type, s.connectivity, {}, {}, {}};
        for (std::size_t e = 0; e < s.element_count(); ++e) {
            b.ids.push_back(element_id(p.number, e));
        }
        p.blocks.push_back(std::move(b));
        parts.push_back(std::move(p));
    }
    return parts;
}

std::vector<float> gather(const std::vector<glm::dvec3>& values,
                          const std::vector<std::size_t>& order) {
    std::vector<float> out;
    out.reserve(3 * order.size());
    for (const auto i : order) {
        out.push_back(static_cast<float>(values[i].x));
        out.push_back(static_cast<float>(values[i].y));
        out.push_back(static_cast<float>(values[i].z));
    }
    return out;
}

template <typename T>
std::vector<float> gather(const std::vector<T>& values, const std::vector<std::size_t>& order) {
    std::vector<float> out;
    out.reserve(order.size());
    for (const auto i : order) {
        out.push_back(static_cast<float>(values[i]));
    }
    return out;
}

void check_options(const RunOptions& o, double dt) {
    if (o.steps < 1 || o.steps > kMaxSteps) {
        throw ValueError(
            fmt::format("--steps must be between 1 and {}, not {}", kMaxSteps, o.steps));
    }
    if (!std::isfinite(dt) || dt <= 0.0) {
        throw ValueError(fmt::format("--dt must be a positive number of seconds, not {}", dt));
    }
}

}  // namespace

std::int32_t node_id(int part_number, std::size_t index) {
    if (index >= kIdsPerPart - 1) {
        throw ValueError(fmt::format("part {} has more than {} nodes", part_number, kIdsPerPart));
    }
    return static_cast<std::int32_t>(static_cast<std::size_t>(part_number) * kIdsPerPart + index +
                                     1);
}

std::int32_t element_id(int part_number, std::size_t index) {
    return node_id(part_number, index);
}

std::vector<std::size_t> write_order(std::size_t count, int step, const RunOptions& options) {
    std::vector<std::size_t> order(count);
    std::iota(order.begin(), order.end(), std::size_t{0});
    if (options.shuffle) {
        Random random(mix_seed(options.seed, 1000 + static_cast<std::uint64_t>(step)));
        for (std::size_t i = count; i > 1; --i) {
            std::swap(order[i - 1], order[random.below(i)]);
        }
    }
    return order;
}

RunSummary write_run(const DemCase& c, const fs::path& out_dir, const RunOptions& o) {
    const double dt = o.dt == 0.0 ? c.default_dt() : o.dt;
    check_options(o, dt);
    const auto start = std::chrono::steady_clock::now();
    const std::string base(c.name());
    const bool moving = c.surfaces_move();
    const std::string geometry_file = moving ? base + ".*****.geo" : base + ".geo";
    const std::string measured_file = base + ".*****.mgeo";
    auto variable_file = [&](const std::string& name) { return base + ".*****." + name; };
    const std::string description = c.description();

    RunSummary summary;
    summary.case_name = base;
    summary.description = description;
    summary.case_file = base + ".case";

    ensight::CaseFile case_file;
    case_file.dialect = o.write.dialect;
    case_file.model_file = geometry_file;
    case_file.model_transient = moving;
    case_file.measured_file = measured_file;
    case_file.variables = {
        {"scalar per measured node", "radius", variable_file("radius")},
        {"vector per measured node", "velocity", variable_file("velocity")},
        {"vector per measured node", "angular_velocity", variable_file("angular_velocity")},
        {"scalar per measured node", "material", variable_file("material")},
    };

    std::vector<Surface> surfaces;
    std::vector<Surface> first_surfaces;
    std::vector<bool> part_moves;
    std::vector<ensight::Part> parts;
    ProgressBar bar("generate " + base, static_cast<std::uint64_t>(o.steps), o.progress);
    for (int step = 0; step < o.steps; ++step) {
        const double t = step * dt;
        with_context(fmt::format("writing step {} (t = {} s) of {}", step, t, base), [&] {
            if (step == 0 || moving) {
                surfaces = c.surfaces(t);
                parts = to_parts(surfaces);
                if (step == 0) {
                    first_surfaces = surfaces;
                    part_moves.assign(surfaces.size(), false);
                }
                for (std::size_t i = 0; i < surfaces.size(); ++i) {
                    part_moves[i] = part_moves[i] || surfaces[i].nodes != first_surfaces[i].nodes;
                }
                const auto name = ensight::step_file_name(geometry_file, step);
                ensight::write_geometry(out_dir / name, parts, o.write, description);
            }
            const auto fields = c.node_fields(t, surfaces);
            for (const auto& field : fields) {
                if (step == 0) {
                    case_file.variables.push_back(
                        {"vector per node", field.name, variable_file(field.name)});
                }
                std::vector<std::vector<float>> values;
                for (const auto& part_values : field.values) {
                    std::vector<std::size_t> all(part_values.size());
                    std::iota(all.begin(), all.end(), std::size_t{0});
                    values.push_back(gather(part_values, all));
                }
                ensight::write_node_variable(
                    out_dir / ensight::step_file_name(variable_file(field.name), step), parts,
                    values, 3, o.write, field.name);
            }

            const ParticleState s = c.particles(t);
            const auto order = write_order(s.size(), step, o);
            ensight::MeasuredParticles measured;
            measured.ids.reserve(s.size());
            for (std::size_t k = 0; k < order.size(); ++k) {
                measured.ids.push_back(o.particle_ids ? s.id[order[k]]
                                                      : static_cast<std::int32_t>(k + 1));
            }
            measured.xyz = gather(s.position, order);
            ensight::write_measured_geometry(out_dir / ensight::step_file_name(measured_file, step),
                                             measured, o.write, description);
            auto write_variable = [&](const std::string& name, const std::vector<float>& values,
                                      int components) {
                ensight::write_measured_variable(
                    out_dir / ensight::step_file_name(variable_file(name), step), values,
                    components, o.write, name);
            };
            write_variable("radius", gather(s.radius, order), 1);
            write_variable("velocity", gather(s.velocity, order), 3);
            write_variable("angular_velocity", gather(s.angular_velocity, order), 3);
            write_variable("material", gather(s.material, order), 1);
            summary.particle_counts.push_back(s.size());
        });
        case_file.times.push_back(t);
        bar.advance();
    }
    bar.finish();
    ensight::write_case_file(out_dir / summary.case_file, case_file);

    for (std::size_t i = 0; i < parts.size(); ++i) {
        summary.parts.push_back(
            {parts[i].number, parts[i].name, std::string(ensight::keyword(surfaces[i].type)),
             surfaces[i].nodes.size(), surfaces[i].element_count(), part_moves[i]});
    }
    for (const auto& v : case_file.variables) {
        summary.variables.push_back(v.kind + " " + v.name);
    }
    summary.times = case_file.times;
    for (const auto& entry : fs::directory_iterator(out_dir)) {
        if (entry.is_regular_file()) {
            summary.bytes += entry.file_size();
            ++summary.files;
        }
    }
    summary.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return summary;
}

}  // namespace granary::generate
