#include "converters/tracking/particle_tracker.h"

// How particles are linked between two steps, 0 (previous) and 1 (next), dt apart:
//
// 1. Prediction. With velocities in both steps a pair (i, j) is scored by its miss
//    |x1_j − x0_i − dt·(v0_i + v1_j)/2|, the trapezoid rule, exact for constant acceleration.
//    As a point-to-point distance it is |m1_j − m0_i| with m0 = x0 + v0·dt/2 and
//    m1 = x1 − v1·dt/2, so a grid over the m1 finds the candidates of each m0. With velocities
//    in one step only, that side takes the whole dt; with none, m = x.
// 2. Candidates (candidate_search.cpp): the `candidates` nearest m1 within the gate
//    (search_fraction × radius) of each m0 whose particle has the same radius and kind (hard
//    constraints: a sphere keeps both). Collisional flow misses the prediction by several radii
//    now and then (a collision within the frame interval), so the gate is wide and the nearest
//    candidate is not always the right one.
// 3. Cost: the squared miss over the squared gate, plus the squared changes of velocity
//    (·dt/gate) and angular velocity (·dt), each weighted relative to the miss by the mean
//    sizes the previous step's links had, so that a term counts as much as it tells.
// 4. Linking (sparse_assignment.cpp): the one-to-one linking of least total cost, a particle
//    left unlinked (ended) costing as much as a link at the gate: optimal over all candidates
//    at once, not greedy, so that a dense cluster of near misses is resolved together.
// 5. Velocity jumps (jump_candidates.cpp): particles still unlinked are linked once more where
//    the displacement lies near the segment [v0·dt, v1·dt] (an impact within the step).
// 6. Confidence: each link's regret (how much more the best linking without it costs) gives
//    the chance that the alternative is the true one, under misses distributed as Student's t
//    (heavy tails: collisions) whose scale is the links' own mean cost; the sum is
//    expected_wrong, links at 1 % or more are ambiguous. Measured against the truth: 54
//    expected for 68 wrong on the real chute run, 3.7 for 0 on the generated drum.
//
// Speed: the grid is a list of cells sorted by key, and the tracker keeps the previous step in
// cell order, so that memory is read nearly in sequence however the files shuffle the
// particles. Buffers are kept from call to call (TrackerWorkspace).

#include <fmt/format.h>

#include <cmath>
#include <string>
#include <utility>

#include "converters/tracking/candidate_search.h"
#include "converters/tracking/jump_candidates.h"
#include "converters/tracking/point_grid.h"
#include "converters/tracking/sparse_assignment.h"
#include "converters/tracking/step_checks.h"
#include "core/error.h"
#include "core/log.h"

namespace granary::tracking {

TrackingStats& TrackingStats::operator+=(const TrackingStats& other) {
    linked += other.linked;
    ambiguous += other.ambiguous;
    born += other.born;
    ended += other.ended;
    velocity_jumps += other.velocity_jumps;
    expected_wrong += other.expected_wrong;
    return *this;
}

double TrackingStats::estimated_accuracy() const {
    return linked == 0 ? 1.0 : 1.0 - expected_wrong / static_cast<double>(linked);
}

namespace {

using grid::Index;
using grid::kNone;
using grid::Point;
using grid::Vec;
using grid::vec_at;

// A row left unlinked costs as much as a link at the gate.
constexpr double kUnlinkedCost = 1.0;
// Regrets are searched up to the one that makes a link this unlikely to be wrong.
constexpr double kNegligibleChance = 1e-6;
constexpr double kAmbiguousChance = 0.01;
// The degrees of freedom of the misses' t distribution in the confidence estimate.
constexpr double kTailFreedom = 6.0;  // measured: chute 54 expected wrong for 68 true

/// m = x + share·dt·v for each particle (x itself where share is 0 or there are no velocities).
void predict(std::span<const float> xyz, std::span<const float> velocity, double share,
             std::vector<Point>& out) {
    const std::size_t n = xyz.size() / 3;
    out.resize(n);
    grid::parallel_range(n, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i != end; ++i) {
            Vec m = vec_at(xyz, i);
            if (share != 0.0) {
                m += share * vec_at(velocity, i);
            }
            out[i] = Point(m);
        }
    });
}

/// `out` = values[order[k]] for each k, `width` floats per particle (empty stays empty).
void gather_into(std::span<const float> values, std::size_t width, const std::vector<Index>& order,
                 std::vector<float>& out) {
    out.resize(values.empty() ? 0 : width * order.size());
    if (values.empty()) {
        return;
    }
    grid::parallel_range(order.size(), [&](std::size_t begin, std::size_t end) {
        for (std::size_t k = begin; k != end; ++k) {
            for (std::size_t c = 0; c < width; ++c) {
                out[width * k + c] = values[width * order[k] + c];
            }
        }
    });
}

/// Mean sizes of the cost terms over the links of one step, which weigh the next step's terms.
struct TermMeans {
    double miss = 0.0;
    double velocity = 0.0;
    double spin = 0.0;
    std::size_t links = 0;
};

}  // namespace

/// Buffers kept from call to call, so that a run of similar steps allocates once, and what the
/// last step's links taught about the sizes of the cost terms.
struct detail::TrackerWorkspace {
    std::vector<Point> back;   // m1, next step, file order
    std::vector<Point> ahead;  // m0, previous step, storage order
    grid::PointGrid grid;
    std::vector<Index> next_of;      // per previous particle
    std::vector<Index> previous_of;  // per next particle, in cell order
    // The next step in cell order, swapped with the tracker's copy at the end of a call.
    std::vector<float> xyz;
    std::vector<float> velocity;
    std::vector<float> radius;
    std::vector<float> angular_velocity;
    std::vector<float> kind;
    std::vector<std::uint64_t> ids;
    TermMeans learned;   // from the last step's links
    TermMeans learning;  // from this step's, until commit()
};

namespace {

/// The previous step as the tracker keeps it, and the next one in cell order.
struct StepPair {
    StepArrays previous;
    StepArrays next;
    PairScoring scoring;
};

PairScoring scoring_for(const TrackerOptions& o, const TermMeans& learned, double dt) {
    PairScoring s;
    s.search_fraction = o.search_fraction;
    s.search_radius = o.search_radius;
    s.dt = dt;
    s.per_particle = o.candidates;
    // Each extra term is weighed by how large it ran on the last step's links relative to the
    // miss: where it varies much (collisions), it counts little.
    if (learned.links > 0 && learned.miss > 0.0) {
        s.velocity_weight =
            learned.velocity > 0.0 ? o.velocity_weight * learned.miss / learned.velocity : 0.0;
        s.spin_weight = learned.spin > 0.0 ? o.spin_weight * learned.miss / learned.spin : 0.0;
    }
    return s;
}

/// The term means over the links `next_of` made (their candidate terms recomputed).
TermMeans measure_links(const StepPair& p, const std::vector<Point>& ahead,
                        const grid::PointGrid& g, const std::vector<Index>& next_of) {
    TermMeans m;
    for (std::size_t i = 0; i < next_of.size(); ++i) {
        if (next_of[i] == kNone) {
            continue;
        }
        const auto t =
            pair_terms(p.previous, i, ahead[i], p.next, next_of[i], g.point(next_of[i]), p.scoring);
        m.miss += t.miss;
        m.velocity += t.velocity;
        m.spin += t.spin;
        ++m.links;
    }
    if (m.links > 0) {
        const auto n = static_cast<double>(m.links);
        m.miss /= n;
        m.velocity /= n;
        m.spin /= n;
    }
    return m;
}

/// The cost of row r's link in `costs`.
double link_cost(const SparseCosts& costs, std::size_t r, std::uint32_t column) {
    for (auto e = costs.row_begin[r]; e != costs.row_begin[r + 1]; ++e) {
        if (costs.column[e] == column) {
            return costs.cost[e];
        }
    }
    return 0.0;
}

/// The chance that a link of cost c, whose best alternative costs `regret` more, is the wrong
/// one, under misses distributed as Student's t with kTailFreedom degrees of freedom (heavy
/// tails: a collision now and then throws a prediction far off) and scale `variance`.
double chance_wrong(double c, double regret, double variance) {
    const double nu = kTailFreedom;
    const double ratio = (1.0 + (c + regret) / (nu * variance)) / (1.0 + c / (nu * variance));
    return 1.0 / (1.0 + std::pow(ratio, (nu + 3.0) / 2.0));
}

/// Adds each link's chance of being wrong to stats.expected_wrong and counts the ambiguous.
void estimate_confidence(const SparseCosts& costs, const Assignment& a, const TermMeans& links,
                         const PairScoring& s, TrackingStats& stats) {
    // The scale of a cost per degree of freedom, from the links' mean.
    const int freedom = 3 + (s.velocity_weight > 0.0 ? 3 : 0) + (s.spin_weight > 0.0 ? 3 : 0);
    const double mean_cost =
        links.miss + s.velocity_weight * links.velocity + s.spin_weight * links.spin;
    // Misses below a tenth of a radius count as noise however well the links agree: a few
    // exact links must not make every near rival negligible.
    const double floor = 0.1 / s.search_fraction;
    const double variance = std::max(mean_cost / freedom, floor * floor);
    // Beyond this regret even a link of cost 0 is negligibly likely to be wrong.
    const double limit = kTailFreedom * variance *
                         (std::pow(1.0 / kNegligibleChance, 2.0 / (kTailFreedom + 3.0)) - 1.0);
    const auto regrets = link_regrets(costs, a, kUnlinkedCost, limit);
    for (std::size_t r = 0; r < regrets.size(); ++r) {
        const auto column = a.column_of_row[r];
        if (column == kUnlinked || regrets[r] >= limit) {
            continue;
        }
        const double chance = chance_wrong(link_cost(costs, r, column), regrets[r], variance);
        stats.expected_wrong += chance;
        stats.ambiguous += chance >= kAmbiguousChance ? 1 : 0;
    }
}

/// Steps 5 of the file comment: links what is left where the velocity jumped.
std::size_t link_jumps(const StepPair& p, const TrackerOptions& o, std::vector<Index>& next_of,
                       std::vector<Index>& previous_of) {
    const auto j = find_jump_candidates(p.previous, p.next, next_of, previous_of, p.scoring.dt,
                                        o.jump_fraction, o.search_fraction, o.search_radius,
                                        p.scoring.radius_tolerance);
    if (j.costs.column.empty()) {
        return 0;
    }
    const auto a = solve_assignment(j.costs, j.columns.size(), kUnlinkedCost);
    std::size_t linked = 0;
    for (std::size_t q = 0; q < j.rows.size(); ++q) {
        if (a.column_of_row[q] != kUnlinked) {
            const Index k = j.columns[a.column_of_row[q]];
            next_of[j.rows[q]] = k;
            previous_of[k] = j.rows[q];
            ++linked;
        }
    }
    return linked;
}

}  // namespace

ParticleTracker::ParticleTracker(TrackerOptions options)
    : options_(options), work_(std::make_unique<detail::TrackerWorkspace>()) {
    check_options(options_);
}

ParticleTracker::~ParticleTracker() = default;
ParticleTracker::ParticleTracker(ParticleTracker&&) noexcept = default;
ParticleTracker& ParticleTracker::operator=(ParticleTracker&&) noexcept = default;

void ParticleTracker::resume(const StepParticles& step, std::span<const std::uint64_t> ids,
                             std::uint64_t next_id) {
    check_step(step, options_, 0.0);
    if (ids.size() * 3 != step.xyz.size()) {
        throw ValueError(
            fmt::format("resume: {} IDs for {} particles", ids.size(), step.xyz.size() / 3));
    }
    for (const auto id : ids) {
        if (id == 0 || id >= next_id) {
            throw ValueError(fmt::format("resume: ID {} is not below the next ID {}", id, next_id));
        }
    }
    xyz_.assign(step.xyz.begin(), step.xyz.end());
    velocity_.assign(step.velocity.begin(), step.velocity.end());
    radius_.assign(step.radius.begin(), step.radius.end());
    angular_velocity_.assign(step.angular_velocity.begin(), step.angular_velocity.end());
    kind_.assign(step.kind.begin(), step.kind.end());
    ids_.assign(ids.begin(), ids.end());
    next_id_ = next_id;
    work_->learned = {};
}

void ParticleTracker::sort_next_step(const StepParticles& step, double dt) {
    auto& w = *work_;
    const bool both = !velocity_.empty() && !step.velocity.empty();
    const double share1 = step.velocity.empty() ? 0.0 : (both ? 0.5 : 1.0);
    predict(step.xyz, step.velocity, -share1 * dt, w.back);
    // Cells about a particle diameter (or a quarter gate) across: the nearest-candidate search
    // then visits a few dozen particles.
    const auto largest = [](std::span<const float> r) {
        return r.empty() ? 0.0 : static_cast<double>(*std::max_element(r.begin(), r.end()));
    };
    const double r = std::max(largest(radius_), largest(step.radius));
    const double cell = r > 0.0 ? std::min(2.0 * r, options_.search_fraction * r)
                                : std::max(options_.search_radius / 4.0, 1e-300);
    w.grid.build(w.back, cell);
    const auto& order = w.grid.order();
    gather_into(step.xyz, 3, order, w.xyz);
    gather_into(step.velocity, 3, order, w.velocity);
    gather_into(step.radius, 1, order, w.radius);
    gather_into(step.angular_velocity, 3, order, w.angular_velocity);
    gather_into(step.kind, 1, order, w.kind);
}

TrackingStats ParticleTracker::link_steps(double dt) {
    auto& w = *work_;
    StepPair p{{xyz_, velocity_, radius_, angular_velocity_, kind_},
               {w.xyz, w.velocity, w.radius, w.angular_velocity, w.kind},
               scoring_for(options_, w.learned, dt)};
    const bool both = !velocity_.empty() && !w.velocity.empty();
    const double share0 = velocity_.empty() ? 0.0 : (both ? 0.5 : 1.0);
    predict(xyz_, velocity_, share0 * dt, w.ahead);
    const auto costs = find_candidates(p.previous, w.ahead, p.next, w.grid, p.scoring);
    const auto a = solve_assignment(costs, p.next.count(), kUnlinkedCost);
    TrackingStats stats;
    for (std::size_t i = 0; i < a.column_of_row.size(); ++i) {
        const auto k = a.column_of_row[i];
        if (k != kUnlinked) {
            w.next_of[i] = k;
            w.previous_of[k] = static_cast<Index>(i);
            ++stats.linked;
        }
    }
    const auto means = measure_links(p, w.ahead, w.grid, w.next_of);
    estimate_confidence(costs, a, means, p.scoring, stats);
    if (means.links > 0) {
        w.learning = means;  // taken at commit(), so that a throw changes nothing
    }
    if (both && stats.linked < std::min(p.previous.count(), p.next.count())) {
        stats.velocity_jumps = link_jumps(p, options_, w.next_of, w.previous_of);
        stats.linked += stats.velocity_jumps;
    }
    return stats;
}

std::vector<std::uint64_t> ParticleTracker::next(const StepParticles& step, double dt) {
    check_step(step, options_, dt);
    auto& w = *work_;
    const std::size_t n1 = step.xyz.size() / 3;
    const std::size_t n0 = ids_.size();
    w.learning = w.learned;
    sort_next_step(step, dt);
    w.next_of.assign(n0, kNone);
    w.previous_of.assign(n1, kNone);
    TrackingStats stats;
    if (n0 > 0 && n1 > 0) {
        stats = link_steps(dt);
    }

    // Linked particles keep their IDs; new ones are numbered in file order, "in order of first
    // appearance".
    const auto& order = w.grid.order();
    std::vector<std::uint64_t> ids(n1, 0);
    for (std::size_t k = 0; k < n1; ++k) {
        if (w.previous_of[k] != kNone) {
            ids[order[k]] = ids_[w.previous_of[k]];
        }
    }
    std::uint64_t fresh = next_id_;
    for (auto& id : ids) {
        if (id == 0) {
            id = fresh++;
        }
    }
    w.ids.resize(n1);
    for (std::size_t k = 0; k < n1; ++k) {
        w.ids[k] = ids[order[k]];
    }
    stats.born = n1 - stats.linked;
    stats.ended = n0 - stats.linked;
    commit(fresh, stats);
    return ids;
}

void ParticleTracker::commit(std::uint64_t next_id, const TrackingStats& stats) {
    auto& w = *work_;
    std::swap(xyz_, w.xyz);
    std::swap(velocity_, w.velocity);
    std::swap(radius_, w.radius);
    std::swap(angular_velocity_, w.angular_velocity);
    std::swap(kind_, w.kind);
    std::swap(ids_, w.ids);
    next_id_ = next_id;
    w.learned = w.learning;
    last_ = stats;
    total_ += stats;
    log::debug(
        "particle tracker: {} linked ({} ambiguous, {} by a velocity jump, {:.1f} expected "
        "wrong), {} born, {} ended",
        stats.linked, stats.ambiguous, stats.velocity_jumps, stats.expected_wrong, stats.born,
        stats.ended);
}

}  // namespace granary::tracking
