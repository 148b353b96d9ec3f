#include "converters/tracking/particle_tracker.h"

// How particles are matched between two steps, 0 (previous) and 1 (next), dt apart:
//
// 1. Prediction. With velocities in both steps a pair (i, j) is scored by
//    |x1_j − x0_i − dt·(v0_i + v1_j)/2|, the trapezoid rule, which is exact for constant
//    acceleration: curved and accelerating paths cost only O(dt³). As a point-to-point distance
//    it is |m1_j − m0_i| with m0 = x0 + v0·dt/2 and m1 = x1 − v1·dt/2, so a uniform grid over
//    the m1 finds the candidates within the search radius of each m0. With velocities in one step
//    only, that step's side takes the whole dt (x0 + v0·dt or x1 − v1·dt); with none, m = x.
// 2. One-to-one. A pair that is the only candidate of both its particles is linked at once; the
//    other pairs are taken by increasing score while both ends are still free (greedy by
//    distance), so no ID goes to two particles; then two such links are swapped wherever that
//    lowers their summed squared scores.
// 3. Velocity jumps. A contact can change a velocity abruptly inside the step (a landing on a
//    belt, a pick-up by a gas jet); the displacement then lies between v0·dt and v1·dt, not near
//    their mean. The particles still unmatched are matched once more, greedy again, scoring a
//    pair by the distance from x1 − x0 to the segment [v0·dt, v1·dt].
//
// Speed: the grid is a list of cells sorted by key, searched in cell order, and the tracker
// keeps the previous step in cell order too, so that memory is read nearly in sequence however
// the files shuffle the particles. Buffers are kept from call to call (TrackerWorkspace).

#include <fmt/format.h>
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <limits>
#include <string>
#include <tuple>
#include <utility>

#include "core/error.h"
#include "core/log.h"

namespace granary::tracking {

TrackingStats& TrackingStats::operator+=(const TrackingStats& other) {
    linked += other.linked;
    ambiguous += other.ambiguous;
    born += other.born;
    ended += other.ended;
    velocity_jumps += other.velocity_jumps;
    return *this;
}

namespace {

using Vec = glm::dvec3;   // arithmetic
using Point = glm::vec3;  // storage, at the files' own precision
using Index = std::uint32_t;
using Keyed = std::vector<std::pair<std::uint64_t, Index>>;
constexpr Index kNone = std::numeric_limits<Index>::max();
// Loops over particles run in tasks of this many.
constexpr std::size_t kGrain = 4096;
// The velocity-jump search may compare at most this many pairs per particle of the two steps.
constexpr std::size_t kJumpPairsPerParticle = 16;

Vec vec_at(std::span<const float> values, std::size_t i) {
    return {values[3 * i], values[3 * i + 1], values[3 * i + 2]};
}

template <typename Body>
void parallel_range(std::size_t n, Body&& body) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kGrain),
                      [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); });
}

/// Points sorted into cubic cells: finds every point within half a cell side of a query by
/// visiting the 2×2×2 cells nearest to it. Cells are runs in key order, not hashed, so that
/// queries made in cell order read them nearly in sequence.
class PointGrid {
  public:
    /// Where one task's last searches found their cell columns: the next ones start there.
    struct Cursor {
        std::array<std::size_t, 9> hint{};
    };

    /// Sorts `points` into cells of side `cell`, reusing the storage of the last build.
    void build(const std::vector<Point>& points, double cell) {
        inverse_cell_ = 1.0 / cell;
        sort_by_cell(points, keyed_);
        order_.resize(keyed_.size());
        sorted_.resize(keyed_.size());
        parallel_range(keyed_.size(), [&](std::size_t begin, std::size_t end) {
            for (std::size_t k = begin; k != end; ++k) {
                order_[k] = keyed_[k].second;
                sorted_[k] = points[keyed_[k].second];
            }
        });
        run_key_.clear();
        run_begin_.clear();
        for (std::size_t k = 0; k < keyed_.size(); ++k) {
            if (k == 0 || keyed_[k].first != keyed_[k - 1].first) {
                run_key_.push_back(keyed_[k].first);
                run_begin_.push_back(static_cast<Index>(k));
            }
        }
        run_begin_.push_back(static_cast<Index>(keyed_.size()));
    }

    /// (cell, index) of each of `points` into `keyed`, sorted: each cell's points together, in
    /// the same order whatever the thread count.
    void sort_by_cell(const std::vector<Point>& points, Keyed& keyed) const {
        keyed.resize(points.size());
        parallel_range(points.size(), [&](std::size_t begin, std::size_t end) {
            for (std::size_t i = begin; i != end; ++i) {
                const auto c = cell_of(points[i]);
                keyed[i] = {key(c[0], c[1], c[2]), static_cast<Index>(i)};
            }
        });
        tbb::parallel_sort(keyed.begin(), keyed.end());
    }

    /// For each point in sorted order, its index in the points given to build().
    [[nodiscard]] const std::vector<Index>& order() const { return order_; }

    /// Calls visit(k, point) for every point within half a cell of `p` (and some farther);
    /// k is the point's place in sorted order.
    template <typename Visit>
    void visit_near(const Vec& p, Cursor& cursor, Visit&& visit) const {
        for_each_run(p, cursor, [&](Index begin, Index end) {
            for (Index k = begin; k != end; ++k) {
                visit(k, sorted_[k]);
            }
        });
    }

    /// How many points visit_near(p) would visit.
    [[nodiscard]] std::size_t count_near(const Vec& p, Cursor& cursor) const {
        std::size_t count = 0;
        for_each_run(p, cursor, [&](Index begin, Index end) { count += end - begin; });
        return count;
    }

  private:
    // 21 bits per axis. Far-out points are clamped onto the outermost cells, which keeps the
    // search exact (neighbouring cells stay neighbours) and only makes those cells fuller.
    static constexpr std::int64_t kHalfRange = std::int64_t{1} << 20;

    /// Calls f(begin, end) for the points of each of the 2×2×2 cells nearest to `p`.
    template <typename F>
    void for_each_run(const Vec& p, Cursor& cursor, F&& f) const {
        const auto c = cell_of(p);
        // The ball of radius cell/2 about p lies in the cell pair, per axis, nearer to p.
        std::array<std::int64_t, 3> low{};
        for (int a = 0; a < 3; ++a) {
            const double frac = p[a] * inverse_cell_ - static_cast<double>(c[a]);
            low[a] = frac < 0.5 ? c[a] - 1 : c[a];
        }
        for (std::int64_t x = low[0]; x <= low[0] + 1; ++x) {
            for (std::int64_t y = low[1]; y <= low[1] + 1; ++y) {
                auto& hint =
                    cursor.hint[static_cast<std::size_t>(3 * (x - c[0] + 1) + y - c[1] + 1)];
                // Cells (x, y, z) and (x, y, z + 1) have consecutive keys.
                const std::uint64_t first = key(x, y, low[2]);
                for (std::size_t r = seek(hint, first);
                     r < run_key_.size() && run_key_[r] <= first + 1; ++r) {
                    f(run_begin_[r], run_begin_[r + 1]);
                }
            }
        }
    }

    template <typename P>
    [[nodiscard]] std::array<std::int64_t, 3> cell_of(const P& p) const {
        std::array<std::int64_t, 3> c{};
        for (int a = 0; a < 3; ++a) {
            const double scaled = std::floor(static_cast<double>(p[a]) * inverse_cell_);
            c[a] = static_cast<std::int64_t>(std::clamp(
                scaled, static_cast<double>(-kHalfRange + 1), static_cast<double>(kHalfRange - 2)));
        }
        return c;
    }
    static std::uint64_t key(std::int64_t x, std::int64_t y, std::int64_t z) {
        return (static_cast<std::uint64_t>(x + kHalfRange) << 42) |
               (static_cast<std::uint64_t>(y + kHalfRange) << 21) |
               static_cast<std::uint64_t>(z + kHalfRange);
    }

    /// The first run whose key is ≥ `k`, galloping from `hint` (which it moves there): searches
    /// in cell order find it in a few steps, others in O(log n).
    std::size_t seek(std::size_t& hint, std::uint64_t k) const {
        const std::size_t n = run_key_.size();
        const std::size_t h = std::min(hint, n);
        std::size_t from = 0;  // the answer lies in [from, to]
        std::size_t to = n;
        std::size_t step = 1;
        if (h < n && run_key_[h] < k) {
            from = h + 1;
            while (from + step - 1 < n && run_key_[from + step - 1] < k) {
                from += step;
                step *= 2;
            }
            to = std::min(from + step - 1, n);
        } else {
            to = h;
            while (to >= step && run_key_[to - step] >= k) {
                to -= step;
                step *= 2;
            }
            from = to >= step ? to - step + 1 : 0;
        }
        const auto base = run_key_.begin();
        hint =
            static_cast<std::size_t>(std::lower_bound(base + static_cast<std::ptrdiff_t>(from),
                                                      base + static_cast<std::ptrdiff_t>(to), k) -
                                     base);
        return hint;
    }

    double inverse_cell_ = 1.0;
    Keyed keyed_;
    std::vector<Index> order_;
    std::vector<Point> sorted_;           // the points in sorted order
    std::vector<std::uint64_t> run_key_;  // one per non-empty cell, ascending
    std::vector<Index> run_begin_;        // where each cell's points start, plus the end
};

/// A possible link, scored by the squared distance between prediction and particle.
struct Candidate {
    double distance2;
    Index previous;
    Index next;

    bool operator<(const Candidate& other) const {
        return std::tie(distance2, previous, next) <
               std::tie(other.distance2, other.previous, other.next);
    }
};

/// Candidates of one search, one list per task of kGrain queries.
using Found = std::vector<std::vector<Candidate>>;

/// Runs `search(begin, end, cursor, out)` over [0, n) in tasks of kGrain, into `found`.
template <typename Search>
void search_all(std::size_t n, Found& found, Search&& search) {
    const std::size_t tasks = (n + kGrain - 1) / kGrain;
    found.resize(tasks);
    tbb::parallel_for(std::size_t{0}, tasks, [&](std::size_t t) {
        auto& out = found[t];
        out.clear();
        PointGrid::Cursor cursor;
        search(t * kGrain, std::min(n, (t + 1) * kGrain), cursor, out);
    });
}

/// Both directions of the links made so far.
struct Links {
    std::vector<Index> next_of;      // per previous particle
    std::vector<Index> previous_of;  // per next particle
};

}  // namespace

/// Buffers kept from call to call, so that a run of similar steps allocates once.
struct detail::TrackerWorkspace {
    std::vector<Point> back;   // m1, next step, file order
    std::vector<Point> ahead;  // m0, previous step, cell order
    PointGrid grid;
    Keyed queries;
    Found found;
    Links links;
    std::vector<Index> per_previous;
    std::vector<Index> per_next;
    std::vector<Candidate> contested;
    std::vector<Candidate> by_pair;  // contested, by (previous, next)
    // The velocity-jump pass: the unmatched particles and their own grid.
    std::vector<Index> left0;
    std::vector<Index> left1;
    std::vector<Point> left_points;
    PointGrid left_grid;
    // The next step in cell order, swapped with the tracker's copy at the end of a call.
    std::vector<float> xyz;
    std::vector<float> velocity;
    std::vector<float> radius;
    std::vector<std::uint64_t> ids;
};

namespace {

/// Greedy linking can take a very close cross pair of two nearly coincident particles and so
/// force a far second link; this swaps two contested links i→k, i'→k' into i→k', i'→k wherever
/// both are candidates and the sum of squared distances drops.
void improve_by_swaps(detail::TrackerWorkspace& w) {
    if (w.contested.size() < 2) {
        return;
    }
    auto& by_pair = w.by_pair;
    by_pair = w.contested;
    const auto pair_less = [](const Candidate& a, const Candidate& b) {
        return std::tie(a.previous, a.next) < std::tie(b.previous, b.next);
    };
    std::sort(by_pair.begin(), by_pair.end(), pair_less);
    const auto score = [&](Index i, Index k) {
        const auto it =
            std::lower_bound(by_pair.begin(), by_pair.end(), Candidate{0.0, i, k}, pair_less);
        return it != by_pair.end() && it->previous == i && it->next == k
                   ? it->distance2
                   : std::numeric_limits<double>::infinity();
    };
    auto& links = w.links;
    // A few sweeps settle the small clusters that contest links; each swap lowers the sum.
    for (int sweep = 0; sweep < 4; ++sweep) {
        bool swapped = false;
        for (const auto& c : w.contested) {
            const Index k = links.next_of[c.previous];
            const Index i = links.previous_of[c.next];
            if (k == kNone || i == kNone || k == c.next) {
                continue;
            }
            const double now = score(c.previous, k) + score(i, c.next);
            if (c.distance2 + score(i, k) < now) {
                links.next_of[c.previous] = c.next;
                links.previous_of[c.next] = c.previous;
                links.next_of[i] = k;
                links.previous_of[k] = i;
                swapped = true;
            }
        }
        if (!swapped) {
            break;
        }
    }
}

/// Links the candidates in `w.found` one-to-one (step 2 of the file comment); returns how many
/// it linked and adds the ambiguous ones to `ambiguous`.
std::size_t link_one_to_one(detail::TrackerWorkspace& w, std::size_t& ambiguous) {
    auto& links = w.links;
    // Candidates per particle, to tell which links had a rival.
    w.per_previous.assign(links.next_of.size(), 0);
    w.per_next.assign(links.previous_of.size(), 0);
    for (const auto& task : w.found) {
        for (const auto& c : task) {
            ++w.per_previous[c.previous];
            ++w.per_next[c.next];
        }
    }
    std::size_t linked = 0;
    w.contested.clear();
    for (const auto& task : w.found) {
        for (const auto& c : task) {
            if (w.per_previous[c.previous] == 1 && w.per_next[c.next] == 1) {
                links.next_of[c.previous] = c.next;
                links.previous_of[c.next] = c.previous;
                ++linked;
            } else {
                w.contested.push_back(c);
            }
        }
    }
    // The full order makes the result independent of how the search was split into tasks.
    tbb::parallel_sort(w.contested.begin(), w.contested.end());
    for (const auto& c : w.contested) {
        if (links.next_of[c.previous] == kNone && links.previous_of[c.next] == kNone) {
            links.next_of[c.previous] = c.next;
            links.previous_of[c.next] = c.previous;
            ++linked;
            ++ambiguous;
        }
    }
    improve_by_swaps(w);
    return linked;
}

/// The search radius of each previous-step particle.
struct SearchRadius {
    std::span<const float> radius;
    double fraction;
    double absolute;

    double operator()(std::size_t i) const {
        return radius.empty() ? absolute : fraction * static_cast<double>(radius[i]);
    }
    [[nodiscard]] double largest() const {
        return radius.empty()
                   ? absolute
                   : fraction *
                         static_cast<double>(*std::max_element(radius.begin(), radius.end()));
    }
};

/// A side for a grid whose queries reach `reach`: twice it, or any side when it is 0.
double cell_side(double reach) {
    return reach > 0.0 ? 2.0 * reach : 1.0;
}

/// Step 3 of the file comment, into `w.found`: the unmatched particles, scored by the distance
/// from their displacement to the segment [v0·dt, v1·dt]. Both steps have velocities; the
/// previous step is xyz0/velocity0, the next one w.xyz/w.velocity (both in cell order).
void find_jumps(detail::TrackerWorkspace& w, std::span<const float> xyz0,
                std::span<const float> velocity0, const SearchRadius& search, double dt) {
    w.left0.clear();
    w.left1.clear();
    w.found.clear();
    for (std::size_t i = 0; i < w.links.next_of.size(); ++i) {
        if (w.links.next_of[i] == kNone) {
            w.left0.push_back(static_cast<Index>(i));
        }
    }
    for (std::size_t k = 0; k < w.links.previous_of.size(); ++k) {
        if (w.links.previous_of[k] == kNone) {
            w.left1.push_back(static_cast<Index>(k));
        }
    }
    if (w.left0.empty() || w.left1.empty()) {
        return;
    }
    const double span = std::abs(dt);
    w.left_points.resize(w.left1.size());
    double fastest1 = 0.0;
    for (std::size_t m = 0; m < w.left1.size(); ++m) {
        w.left_points[m] = Point(vec_at(w.xyz, w.left1[m]));
        fastest1 = std::max(fastest1, glm::length(vec_at(w.velocity, w.left1[m])));
    }
    // The segment lies within max(|v0|, |v1|)·dt of the origin, so a pair within the search
    // radius of it lies within this reach of x0.
    double reach = 0.0;
    for (const Index i : w.left0) {
        reach = std::max(reach,
                         search(i) + span * std::max(glm::length(vec_at(velocity0, i)), fastest1));
    }
    w.left_grid.build(w.left_points, cell_side(reach));
    // Many unmatched particles that move far per step (a wrong dt, say) would make this search
    // quadratic; it is meant for the few whose velocity jumped, so it gives up instead.
    PointGrid::Cursor counting;
    std::size_t pairs = 0;
    for (const Index i : w.left0) {
        pairs += w.left_grid.count_near(vec_at(xyz0, i), counting);
    }
    const std::size_t budget = kJumpPairsPerParticle * (xyz0.size() / 3 + w.xyz.size() / 3);
    if (pairs > budget) {
        log::warn(
            "particle tracker: {} particles unmatched by prediction; the velocity-jump search "
            "would compare {} pairs and is skipped (is dt right?)",
            w.left0.size(), pairs);
        return;
    }

    search_all(w.left0.size(), w.found,
               [&](std::size_t begin, std::size_t end, PointGrid::Cursor& cursor,
                   std::vector<Candidate>& out) {
                   for (std::size_t q = begin; q != end; ++q) {
                       const Index i = w.left0[q];
                       const Vec x0 = vec_at(xyz0, i);
                       const Vec a = dt * vec_at(velocity0, i);
                       const double limit2 = search(i) * search(i);
                       w.left_grid.visit_near(x0, cursor, [&](Index sorted, const Point& x1) {
                           const Index k = w.left1[w.left_grid.order()[sorted]];
                           const Vec ab = dt * vec_at(w.velocity, k) - a;
                           const Vec off = Vec(x1) - x0 - a;
                           const double ab2 = glm::dot(ab, ab);
                           const double t =
                               ab2 > 0.0 ? std::clamp(glm::dot(off, ab) / ab2, 0.0, 1.0) : 0.0;
                           const Vec d = off - t * ab;
                           const double d2 = glm::dot(d, d);
                           if (d2 <= limit2) {
                               out.push_back({d2, i, k});
                           }
                       });
                   }
               });
}

/// Throws ValueError unless `step` is well formed and usable with `options`.
void check_step(const StepParticles& step, const TrackerOptions& options, double dt) {
    if (!std::isfinite(dt)) {
        throw ValueError("particle tracker: the time step dt is not finite");
    }
    if (step.xyz.size() % 3 != 0) {
        throw ValueError("particle tracker: xyz holds " + std::to_string(step.xyz.size()) +
                         " values, not 3 per particle");
    }
    const std::size_t n = step.xyz.size() / 3;
    if (n >= kNone) {
        throw ValueError("particle tracker: " + std::to_string(n) +
                         " particles in one step, more than it can index");
    }
    if (!step.velocity.empty() && step.velocity.size() != 3 * n) {
        throw ValueError("particle tracker: velocity holds " +
                         std::to_string(step.velocity.size()) + " values for " + std::to_string(n) +
                         " particles (3 per particle, or none)");
    }
    if (!step.radius.empty() && step.radius.size() != n) {
        throw ValueError("particle tracker: radius holds " + std::to_string(step.radius.size()) +
                         " values for " + std::to_string(n) +
                         " particles (1 per particle, or none)");
    }
    if (step.radius.empty() && n > 0 && options.search_radius <= 0.0) {
        throw ValueError(
            "particle tracker: a step has no radii and TrackerOptions::search_radius is 0; "
            "give radii or an absolute search radius");
    }
    const auto first_bad = [](std::span<const float> values) {
        return static_cast<std::size_t>(
            std::find_if(values.begin(), values.end(), [](float v) { return !std::isfinite(v); }) -
            values.begin());
    };
    if (const auto k = first_bad(step.xyz); k != step.xyz.size()) {
        throw ValueError("particle tracker: the position of particle " + std::to_string(k / 3) +
                         " is not finite");
    }
    if (const auto k = first_bad(step.velocity); k != step.velocity.size()) {
        throw ValueError("particle tracker: the velocity of particle " + std::to_string(k / 3) +
                         " is not finite");
    }
    const auto r = std::find_if(step.radius.begin(), step.radius.end(),
                                [](float v) { return !std::isfinite(v) || v < 0.0F; });
    if (r != step.radius.end()) {
        throw ValueError("particle tracker: the radius of particle " +
                         std::to_string(r - step.radius.begin()) + " is negative or not finite");
    }
}

/// `out` = values[order[k]] for each k, `Width` floats per particle (empty stays empty).
template <std::size_t Width>
void gather_into(std::span<const float> values, const std::vector<Index>& order,
                 std::vector<float>& out) {
    out.resize(values.empty() ? 0 : Width * order.size());
    if (values.empty()) {
        return;
    }
    parallel_range(order.size(), [&](std::size_t begin, std::size_t end) {
        for (std::size_t k = begin; k != end; ++k) {
            for (std::size_t c = 0; c < Width; ++c) {
                out[Width * k + c] = values[Width * order[k] + c];
            }
        }
    });
}

}  // namespace

ParticleTracker::ParticleTracker(TrackerOptions options)
    : options_(options), work_(std::make_unique<detail::TrackerWorkspace>()) {
    if (!std::isfinite(options_.search_fraction) || options_.search_fraction <= 0.0) {
        throw ValueError("particle tracker: search_fraction must be positive, not " +
                         std::to_string(options_.search_fraction));
    }
    if (!std::isfinite(options_.search_radius) || options_.search_radius < 0.0) {
        throw ValueError("particle tracker: search_radius must be 0 or positive, not " +
                         std::to_string(options_.search_radius));
    }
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
    ids_.assign(ids.begin(), ids.end());
    next_id_ = next_id;
}

std::vector<std::uint64_t> ParticleTracker::next(const StepParticles& step, double dt) {
    check_step(step, options_, dt);
    auto& w = *work_;
    const std::size_t n1 = step.xyz.size() / 3;
    const std::size_t n0 = ids_.size();
    const bool matching = n0 > 0 && n1 > 0;
    const SearchRadius search0{radius_, options_.search_fraction, options_.search_radius};
    const SearchRadius search1{step.radius, options_.search_fraction, options_.search_radius};

    // The share of dt each side's velocity accounts for (step 1 of the file comment).
    const bool both = !velocity_.empty() && !step.velocity.empty();
    const double w0 = velocity_.empty() ? 0.0 : (both ? 0.5 : 1.0);
    const double w1 = step.velocity.empty() ? 0.0 : (both ? 0.5 : 1.0);
    w.back.resize(n1);
    parallel_range(n1, [&](std::size_t begin, std::size_t end) {
        for (std::size_t j = begin; j != end; ++j) {
            Vec m = vec_at(step.xyz, j);
            if (w1 != 0.0) {
                m -= (w1 * dt) * vec_at(step.velocity, j);
            }
            w.back[j] = Point(m);
        }
    });
    // The grid serves this call's searches, made with the previous step's radii, and puts the
    // next step in the cell order that the following call searches in.
    w.grid.build(w.back, cell_side(matching ? search0.largest() : n1 > 0 ? search1.largest() : 0));
    const auto& order = w.grid.order();
    gather_into<3>(step.xyz, order, w.xyz);
    gather_into<3>(step.velocity, order, w.velocity);
    gather_into<1>(step.radius, order, w.radius);

    TrackingStats stats;
    w.links.next_of.assign(n0, kNone);
    w.links.previous_of.assign(n1, kNone);
    if (matching) {
        w.ahead.resize(n0);
        parallel_range(n0, [&](std::size_t begin, std::size_t end) {
            for (std::size_t i = begin; i != end; ++i) {
                Vec m = vec_at(xyz_, i);
                if (w0 != 0.0) {
                    m += (w0 * dt) * vec_at(velocity_, i);
                }
                w.ahead[i] = Point(m);
            }
        });
        // Searching in cell order reads the grid nearly in sequence, however particles moved.
        w.grid.sort_by_cell(w.ahead, w.queries);
        search_all(n0, w.found,
                   [&](std::size_t begin, std::size_t end, PointGrid::Cursor& cursor,
                       std::vector<Candidate>& out) {
                       for (std::size_t q = begin; q != end; ++q) {
                           const Index i = w.queries[q].second;
                           const Vec p = w.ahead[i];
                           const double limit = search0(i);
                           w.grid.visit_near(p, cursor, [&](Index k, const Point& point) {
                               const Vec d = Vec(point) - p;
                               const double d2 = glm::dot(d, d);
                               if (d2 <= limit * limit) {
                                   out.push_back({d2, i, k});
                               }
                           });
                       }
                   });
        stats.linked = link_one_to_one(w, stats.ambiguous);
        if (both && stats.linked < std::min(n0, n1)) {
            find_jumps(w, xyz_, velocity_, search0, dt);
            stats.velocity_jumps = link_one_to_one(w, stats.ambiguous);
            stats.linked += stats.velocity_jumps;
        }
    }

    // Linked particles keep their IDs; new ones are numbered in file order, "in order of first
    // appearance".
    std::vector<std::uint64_t> ids(n1, 0);
    for (std::size_t k = 0; k < n1; ++k) {
        if (w.links.previous_of[k] != kNone) {
            ids[order[k]] = ids_[w.links.previous_of[k]];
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

    // Nothing above has changed the tracker, so a throw leaves it as it was.
    std::swap(xyz_, w.xyz);
    std::swap(velocity_, w.velocity);
    std::swap(radius_, w.radius);
    std::swap(ids_, w.ids);
    next_id_ = fresh;
    last_ = stats;
    total_ += stats;
    log::debug(
        "particle tracker: {} linked ({} ambiguous, {} by a velocity jump), {} born, {} "
        "ended",
        stats.linked, stats.ambiguous, stats.velocity_jumps, stats.born, stats.ended);
    return ids;
}

}  // namespace granary::tracking
