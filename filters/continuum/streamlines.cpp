#include "filters/continuum/streamlines.h"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "core/error.h"
#include "core/progress.h"

namespace granary::filters {
namespace {

// The Dormand–Prince 5(4) tableau (Dormand & Prince 1980; Hairer, Nørsett & Wanner, Solving
// ODEs I, table II.5.2). Row i of kA gives stage i + 1 from stages 0..i; the last row is also
// the fifth-order weights, so the seventh stage is the field at the step's end (first same as
// last: it starts the next step).
constexpr int kStages = 7;
constexpr double kA[kStages - 1][kStages - 1] = {
    {1.0 / 5, 0, 0, 0, 0, 0},
    {3.0 / 40, 9.0 / 40, 0, 0, 0, 0},
    {44.0 / 45, -56.0 / 15, 32.0 / 9, 0, 0, 0},
    {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729, 0, 0},
    {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656, 0},
    {35.0 / 384, 0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84},
};
// Fourth-order weights of the embedded solution; their difference from the fifth-order ones
// (kA's last row, 0 for stage 7) estimates the local error.
constexpr double kB4[kStages] = {
    5179.0 / 57600, 0, 7571.0 / 16695, 393.0 / 640, -92097.0 / 339200, 187.0 / 2100, 1.0 / 40};
// Step-size control: the usual safety factor and bounds on one change (Hairer et al. II.4).
constexpr double kSafety = 0.9;
constexpr double kMaxGrowth = 5.0;
constexpr double kMaxShrink = 0.2;

// x, y, z, then the time: d/ds of the state along arc length s.
using State = std::array<double, 4>;

struct Derivative {
    State d{};
    std::array<float, 3> vector{};
    std::optional<Termination> failure;
};

// The unit tangent (signed by direction) and dt/ds = ±1/|v| at `p`, or why there is none.
Derivative evaluate(const grid::VoxelGrid& field, const State& p, double sign, double min_speed) {
    Derivative out;
    const auto s = grid::sample_trilinear(field, {p[0], p[1], p[2]});
    if (s.active_corners < 8) {
        out.failure = Termination::out_of_domain;
        return out;
    }
    out.vector = s.value;
    const double vx = s.value[0];
    const double vy = s.value[1];
    const double vz = s.value[2];
    const double speed = std::sqrt(vx * vx + vy * vy + vz * vz);
    if (!std::isfinite(speed)) {
        out.failure = Termination::unexpected_value;
    } else if (speed <= min_speed) {
        out.failure = Termination::stagnation;
    } else {
        const double k = sign / speed;
        out.d = {vx * k, vy * k, vz * k, k};
    }
    return out;
}

struct StepResult {
    State end{};
    Derivative at_end;  // stage 7: the field at `end`
    double error = 0.0;
    std::optional<Termination> failure;
};

// One Dormand–Prince step of length h from `start`, whose derivative is `k0`.
StepResult dormand_prince_step(const grid::VoxelGrid& field, const State& start,
                               const Derivative& k0, double h, double sign, double min_speed) {
    std::array<State, kStages> k{};
    k[0] = k0.d;
    StepResult r;
    for (int stage = 1; stage < kStages; ++stage) {
        State y = start;
        for (int j = 0; j < stage; ++j) {
            for (int c = 0; c < 4; ++c) {
                y[c] += h * kA[stage - 1][j] * k[j][c];
            }
        }
        Derivative d = evaluate(field, y, sign, min_speed);
        if (d.failure) {
            r.failure = d.failure;
            return r;
        }
        k[stage] = d.d;
        if (stage == kStages - 1) {
            r.end = y;
            r.at_end = d;
        }
    }
    double error2 = 0.0;
    for (int c = 0; c < 3; ++c) {  // the position only: time is carried, not controlled
        double e = 0.0;
        for (int j = 0; j < kStages; ++j) {
            const double b5 = j < kStages - 1 ? kA[kStages - 2][j] : 0.0;
            e += (b5 - kB4[j]) * k[j][c];
        }
        error2 += h * e * h * e;
    }
    r.error = std::sqrt(error2);
    return r;
}

// The factor the next step's size is multiplied by after an error `error` against `tolerance`.
double step_factor(double error, double tolerance) {
    if (error <= 0.0) {
        return kMaxGrowth;
    }
    return std::clamp(kSafety * std::pow(tolerance / error, 0.2), kMaxShrink, kMaxGrowth);
}

void record(Streamline& line, const State& y, const Derivative& d) {
    line.points.push_back({y[0], y[1], y[2]});
    line.vectors.push_back(d.vector);
    line.time.push_back(y[3]);
}

// World-unit step bounds and tolerance of one integration.
struct Limits {
    double min_step;
    double max_step;
    double tolerance;
    double max_length;
    // Arc length below which the remaining length counts as none (rounding of the sum).
    double length_slack;
};

Limits world_limits(const grid::VoxelGrid& field, const StreamlineOptions& o) {
    const double h = field.voxel_size();
    return {o.min_step * h, o.max_step * h, o.tolerance * h, o.max_length, 1e-12 * o.max_length};
}

// Integrates `line` on from its last point; returns why it ended.
Termination integrate(const grid::VoxelGrid& field, const StreamlineOptions& o, State y,
                      Derivative k0, double sign, Streamline& line) {
    const Limits lim = world_limits(field, o);
    double h = std::clamp(o.initial_step * field.voxel_size(), lim.min_step, lim.max_step);
    while (true) {
        if (line.steps >= o.max_steps) {
            return Termination::out_of_steps;
        }
        const double remaining = lim.max_length - line.length;
        if (remaining <= lim.length_slack) {
            return Termination::out_of_length;
        }
        const double h_try = std::min(h, remaining);
        const bool at_min = h_try <= lim.min_step;
        const StepResult r = dormand_prince_step(field, y, k0, h_try, sign, o.min_speed);
        if (r.failure) {
            // A stage left the field or stagnated: close in on where with shorter steps.
            if (at_min) {
                return *r.failure;
            }
            h = std::max(0.5 * h_try, lim.min_step);
            ++line.rejected_steps;
            continue;
        }
        if (r.error > lim.tolerance && !at_min) {
            h = std::max(h_try * step_factor(r.error, lim.tolerance), lim.min_step);
            ++line.rejected_steps;
            continue;
        }
        y = r.end;
        k0 = r.at_end;
        line.length += h_try;
        ++line.steps;
        record(line, y, k0);
        h = std::clamp(h_try * step_factor(r.error, lim.tolerance), lim.min_step, lim.max_step);
    }
}

}  // namespace

void check_options(const StreamlineOptions& o) {
    const auto positive = [](double v, const char* name) {
        if (!(v > 0.0) || !std::isfinite(v)) {
            throw ValueError(fmt::format("{} must be positive and finite (got {})", name, v));
        }
    };
    positive(o.tolerance, "--tolerance");
    positive(o.initial_step, "--initial-step");
    positive(o.min_step, "--min-step");
    positive(o.max_step, "--max-step");
    if (o.min_step > o.max_step) {
        throw ValueError(
            fmt::format("--min-step {} is larger than --max-step {}", o.min_step, o.max_step));
    }
    if (!(o.max_length >= 0.0) || !std::isfinite(o.max_length)) {
        throw ValueError(fmt::format("--max-length must be >= 0 (got {})", o.max_length));
    }
    if (!(o.min_speed >= 0.0) || !std::isfinite(o.min_speed)) {
        throw ValueError(fmt::format("--min-speed must be >= 0 (got {})", o.min_speed));
    }
    if (o.max_steps == 0) {
        throw ValueError("--max-steps must be at least 1");
    }
}

double active_diagonal(const grid::VoxelGrid& field) {
    const auto bounds = field.topology->active_index_bounds();
    if (!bounds) {
        return 0.0;
    }
    double d2 = 0.0;
    for (int a = 0; a < 3; ++a) {
        const double e = static_cast<double>((*bounds)[1][a] - (*bounds)[0][a]);
        d2 += e * e;
    }
    return std::sqrt(d2) * field.voxel_size();
}

Streamline trace_streamline(const grid::VoxelGrid& field, const Point3& seed, std::uint32_t seed_id,
                            bool backward, const StreamlineOptions& options) {
    Streamline line;
    line.seed = seed_id;
    line.backward = backward;
    const double sign = backward ? -1.0 : 1.0;
    const State y{seed[0], seed[1], seed[2], 0.0};
    const Derivative k0 = evaluate(field, y, sign, options.min_speed);
    record(line, y, k0);
    line.reason = k0.failure ? *k0.failure : integrate(field, options, y, k0, sign, line);
    return line;
}

StreamlineSet trace_streamlines(const grid::VoxelGrid& field, std::span<const Point3> seeds,
                                const StreamlineOptions& options, bool progress) {
    field.validate();
    if (field.components != 3) {
        throw ValueError(
            fmt::format("grid '{}' holds scalars; streamlines need a vector grid", field.name));
    }
    StreamlineOptions o = options;
    if (o.max_length == 0.0) {
        o.max_length = active_diagonal(field);
    }
    check_options(o);
    const bool both = o.direction == Direction::both;
    const std::size_t per_seed = both ? 2 : 1;
    std::vector<Streamline> traced(seeds.size() * per_seed);
    // In batches, so that the bar advances from this thread (it is not thread-safe).
    ProgressBar bar("streamlines", seeds.size(), progress);
    constexpr std::size_t kBatch = 256;
    for (std::size_t first = 0; first < seeds.size(); first += kBatch) {
        const std::size_t last = std::min(seeds.size(), first + kBatch);
        tbb::parallel_for(first * per_seed, last * per_seed, [&](std::size_t task) {
            const std::size_t s = task / per_seed;
            const bool backward = o.direction == Direction::backward || (both && task % 2 == 1);
            traced[task] =
                trace_streamline(field, seeds[s], static_cast<std::uint32_t>(s), backward, o);
        });
        bar.advance(last - first);
    }
    bar.finish();
    StreamlineSet set;
    set.max_length = o.max_length;
    std::vector<bool> alive(seeds.size(), false);
    for (std::size_t d = 0; d < per_seed; ++d) {  // every forward line, then every backward one
        for (std::size_t s = 0; s < seeds.size(); ++s) {
            auto& line = traced[s * per_seed + d];
            if (line.points.size() >= 2) {
                alive[s] = true;
                set.lines.push_back(std::move(line));
            }
        }
    }
    set.dead_seeds = static_cast<std::uint64_t>(std::count(alive.begin(), alive.end(), false));
    return set;
}

std::vector<float> sample_along(const grid::VoxelGrid& grid, const std::vector<Streamline>& lines) {
    std::vector<std::size_t> starts(lines.size() + 1, 0);
    for (std::size_t i = 0; i < lines.size(); ++i) {
        starts[i + 1] = starts[i] + lines[i].points.size();
    }
    std::vector<float> values(starts.back());
    tbb::parallel_for(std::size_t{0}, lines.size(), [&](std::size_t i) {
        for (std::size_t p = 0; p < lines[i].points.size(); ++p) {
            values[starts[i] + p] = grid::sample_trilinear(grid, lines[i].points[p]).value[0];
        }
    });
    return values;
}

}  // namespace granary::filters
