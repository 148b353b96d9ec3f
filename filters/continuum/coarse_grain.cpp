// Coarse-graining, gathered per block of 2³ output leaves: particles are binned into
// block-sized cells; each block that some particle's cut-off ball reaches sums, over the
// particles of the cells around it, the channels of cg_channels.h into 16³ local voxel sums,
// then finishes the fields of its eight leaves. Blocks are disjoint, so threads never share a
// voxel and no lock is needed. Blocks rather than leaves: a particle's ball (typically 6–7
// voxels across) then meets 2–3 blocks instead of 5–6 leaves, and each meeting costs a range,
// its kernel factors and its channel values.
#include "filters/continuum/coarse_grain.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include "core/error.h"
#include "core/huge_pages.h"
#include "filters/continuum/cg_channels.h"
#include "filters/continuum/cg_reach.h"

namespace granary::continuum {
namespace {

using grid::Coord;
using grid::kLeafVoxels;

using detail::block_origin;
using detail::kBlockDim;
using detail::kBlockLog2;
constexpr int kBlockVoxels = kBlockDim * kBlockDim * kBlockDim;

// A voxel's offset in its block's sums, z fastest (as leaf_offset numbers a leaf).
constexpr int block_offset(std::int32_t i, std::int32_t j, std::int32_t k) {
    constexpr std::int32_t m = kBlockDim - 1;
    return ((i & m) << (2 * kBlockLog2)) | ((j & m) << kBlockLog2) | (k & m);
}

// The active voxels of a block: a row along z is 16 bits of one word.
struct BlockMask {
    std::array<std::uint64_t, kBlockVoxels / 64> words{};
    [[nodiscard]] bool test(int n) const { return ((words[n >> 6] >> (n & 63)) & 1U) != 0; }
};

struct FieldName {
    const char* name;
    Field field;
};
constexpr std::array<FieldName, 9> kFieldNames{{
    {"number_density", Field::number_density},
    {"density", Field::density},
    {"solid_fraction", Field::solid_fraction},
    {"momentum", Field::momentum},
    {"velocity", Field::velocity},
    {"granular_temperature", Field::granular_temperature},
    {"kinetic_stress", Field::kinetic_stress},
    {"kinetic_pressure", Field::kinetic_pressure},
    {"angular_velocity", Field::angular_velocity},
}};

std::string trim(const std::string& s) {
    const auto a = s.find_first_not_of(" \t");
    const auto b = s.find_last_not_of(" \t");
    return a == std::string::npos ? std::string{} : s.substr(a, b - a + 1);
}

FieldRequest parse_field(const std::string& entry) {
    if (entry.rfind("mean:", 0) == 0 && entry.size() > 5) {
        return {.field = Field::mean_attribute, .attribute = entry.substr(5)};
    }
    for (const auto& f : kFieldNames) {
        if (entry == f.name) {
            return {.field = f.field, .attribute = {}};
        }
    }
    std::vector<std::string> valid;
    valid.reserve(kFieldNames.size() + 1);
    for (const auto& f : kFieldNames) {
        valid.emplace_back(f.name);
    }
    valid.emplace_back("mean:ATTRIBUTE");
    throw ValueError(
        fmt::format("unknown field '{}'; the fields are: {}", entry, fmt::join(valid, ", ")));
}

}  // namespace

double GaussianKernel::normalisation() const {
    const double c = cutoff;
    const double ball = std::erf(c / std::numbers::sqrt2) -
                        std::sqrt(2.0 / std::numbers::pi) * c * std::exp(-0.5 * c * c);
    return std::pow(2.0 * std::numbers::pi * width * width, 1.5) * ball;
}

double GaussianKernel::operator()(double r_squared) const {
    const double reach_squared = reach() * reach();
    if (r_squared >= reach_squared) {
        return 0.0;
    }
    return std::exp(-0.5 * r_squared / (width * width)) / normalisation();
}

std::vector<FieldRequest> parse_fields(const std::string& list) {
    std::vector<FieldRequest> out;
    std::size_t start = 0;
    while (start <= list.size()) {
        const auto end = std::min(list.find(',', start), list.size());
        const auto entry = trim(list.substr(start, end - start));
        if (!entry.empty()) {
            out.push_back(parse_field(entry));
        }
        start = end + 1;
    }
    if (out.empty()) {
        throw ValueError(fmt::format("no fields in '{}'", list));
    }
    return out;
}

std::vector<std::string> grid_names(const std::vector<FieldRequest>& fields) {
    std::vector<std::string> out;
    for (const auto& f : fields) {
        if (f.field == Field::mean_attribute) {
            out.push_back("mean:" + f.attribute);
        } else if (f.field == Field::kinetic_stress) {
            for (const char* s : {"xx", "yy", "zz", "xy", "xz", "yz"}) {
                out.push_back(std::string("kinetic_stress_") + s);
            }
        } else {
            out.emplace_back(std::find_if(kFieldNames.begin(), kFieldNames.end(), [&](auto& n) {
                                 return n.field == f.field;
                             })->name);
        }
    }
    return out;
}

}  // namespace granary::continuum

namespace granary::continuum {
namespace {

std::uint64_t cell_key(const Coord& o) {
    return grid::origin_key(o, kBlockLog2);
}

// What every block's gather reads: the particles, their channels and weights, the cells.
struct Gather {
    // The positions are copied in cell order (the order of the particle cells), so that a
    // block's scan of the cells around it reads them in sequence. The rest is read through
    // `order` for the particles that reach the block only: a store's rows are in Morton order,
    // so those reads stay local, and copies of them would be fresh memory to fault in.
    const CgParticles* particles = nullptr;  // as given
    const detail::ChannelLayout* layout = nullptr;
    std::vector<float> position;  // x y z per particle, in cell order
    double inv_z = 0.0;           // 1/Z: every particle's weight factor, unless --conserve
    std::vector<double> scale;    // with --conserve: each particle's discrete renormalisation
    double h = 0.0;
    double inv_h = 0.0;
    double reach = 0.0;
    double inv_two_w2 = 0.0;
    double gamma = 0.0;  // exp(−H²/W²)
    std::array<std::int32_t, 3> box_lo{};
    std::array<std::int32_t, 3> box_hi{};
    int reach_blocks = 1;
    std::vector<std::uint32_t> order;  // input index of each particle in cell order
    std::unordered_map<std::uint64_t, std::pair<std::uint32_t, std::uint32_t>> cells;
};

// One particle's weights along one axis over at most `N` voxels: squared distance and Gaussian
// factor per voxel. Left uninitialised: only range[0] … range[1] are written and read.
template <int N>
struct AxisWeights {
    std::array<std::int32_t, 2> range;
    std::array<double, N> d2;
    std::array<double, N> e;
};

// The factors exp(−dₜ²/2W²), dₜ = tH − x, along a range by the recurrence of fast Gaussian
// gridding: eₜ₊₁ = eₜ qₜ, qₜ₊₁ = qₜ γ with γ = exp(−H²/W²): two exponentials per range, not
// one per voxel (a few ulp apart from the direct form over at most 64 voxels).
template <int N>
void axis_weights(const Gather& g, double x, AxisWeights<N>& w) {
    const double d0 = w.range[0] * g.h - x;
    double e = std::exp(-d0 * d0 * g.inv_two_w2);
    double q = std::exp(-(2.0 * d0 * g.h + g.h * g.h) * g.inv_two_w2);
    for (int t = 0; t <= w.range[1] - w.range[0]; ++t) {
        const double d = d0 + t * g.h;
        w.d2[t] = d * d;
        w.e[t] = e;
        e *= q;
        q *= g.gamma;
    }
}

// Particle i's ranges inside the block at `o` (and the box); false when it misses the block.
bool block_ranges(const Gather& g, const float* x, const Coord& o,
                  std::array<AxisWeights<kBlockDim>, 3>& w) {
    for (int a = 0; a < 3; ++a) {
        w[a].range = detail::reach_range(x[a], g.reach, g.inv_h, std::max(o[a], g.box_lo[a]),
                                         std::min(o[a] + kBlockDim - 1, g.box_hi[a]));
        if (w[a].range[0] > w[a].range[1]) {
            return false;
        }
    }
    return true;
}

// The voxels of one axis range whose d² is below a bound: a run, contiguous around the voxel
// nearest the particle (d² is convex along the axis). Counting, on each side of that voxel,
// the d² below the bound finds the run's ends without a branch, where walking in from the
// range's ends mispredicts at every row. A voxel is in the ball when d²x + d²y + d²z < r², taken
// as d²z < (r² − d²x) − d²y in this order by the deposit and by --conserve's weight sums alike.
template <int N>
class AxisRuns {
  public:
    explicit AxisRuns(const AxisWeights<N>& w) : last_(w.range[1] - w.range[0]), d2_(w.d2) {
        for (int t = 1; t <= last_; ++t) {
            nearest_ = w.d2[t] < w.d2[nearest_] ? t : nearest_;
        }
    }

    /// The run [first, last] of voxels with d² < `bound` (first > last: none).
    [[nodiscard]] std::array<int, 2> run(double bound) const {
        if (!(d2_[nearest_] < bound)) {
            return {1, 0};
        }
        int lower = 0;
        for (int t = 0; t < nearest_; ++t) {
            lower += d2_[t] < bound ? 1 : 0;
        }
        int upper = 0;
        for (int t = nearest_ + 1; t <= last_; ++t) {
            upper += d2_[t] < bound ? 1 : 0;
        }
        return {nearest_ - lower, nearest_ + upper};
    }

  private:
    int last_;
    int nearest_ = 0;
    std::array<double, N> d2_;
};

// Adds particle i's weighted channels (C of them) to the voxels of the block at `o` within
// its cut-off ball. C is a template argument so the channel loop unrolls.
template <int C>
void deposit(const Gather& g, std::size_t i, const Coord& o, double* sums, BlockMask& mask) {
    std::array<AxisWeights<kBlockDim>, 3> w;  // NOLINT(cppcoreguidelines-pro-type-member-init)
    const float* x = &g.position[3 * i];
    if (!block_ranges(g, x, o, w)) {
        return;
    }
    for (int a = 0; a < 3; ++a) {
        axis_weights(g, x[a], w[a]);
    }
    const int channels = C > 0 ? C : g.layout->count;
    const double particle_scale = g.scale.empty() ? g.inv_z : g.scale[i];
    const double r2 = g.reach * g.reach;
    std::array<double, detail::ChannelLayout::kMaxChannels> q;  // NOLINT: filled next
    detail::channel_row(*g.layout, *g.particles, g.order[i], q.data());
    // The channels times each z factor, voxel after voxel as the sums hold them: a row's run
    // is then one multiply-add over contiguous values.
    const int nz = w[2].range[1] - w[2].range[0];
    std::array<double, kBlockDim * detail::ChannelLayout::kMaxChannels> pz;  // NOLINT: filled
    for (int t = 0; t <= nz; ++t) {
        const double e = particle_scale * w[2].e[t];
        for (int c = 0; c < channels; ++c) {
            pz[t * channels + c] = e * q[c];
        }
    }
    const AxisRuns ys(w[1]);
    const AxisRuns zs(w[2]);
    for (int ix = 0; ix <= w[0].range[1] - w[0].range[0]; ++ix) {
        const double rest_x = r2 - w[0].d2[ix];
        const auto [y0, y1] = ys.run(rest_x);
        for (int iy = y0; iy <= y1; ++iy) {
            const auto [z0, z1] = zs.run(rest_x - w[1].d2[iy]);
            if (z0 > z1) {
                continue;
            }
            const double wxy = w[0].e[ix] * w[1].e[iy];
            const int row = block_offset(w[0].range[0] + ix, w[1].range[0] + iy, w[2].range[0]);
            // A row of a block is 16 bits of one mask word.
            mask.words[row >> 6] |= ((std::uint64_t{2} << (z1 - z0)) - 1) << ((row + z0) & 63);
            double* s = sums + static_cast<std::size_t>(row + z0) * channels;
            const double* p = pz.data() + static_cast<std::ptrdiff_t>(z0) * channels;
            const int values = (z1 - z0 + 1) * channels;
            for (int k = 0; k < values; ++k) {
                s[k] += wxy * p[k];
            }
        }
    }
}

using DepositFn = void (*)(const Gather&, std::size_t, const Coord&, double*, BlockMask&);

// The deposit for `channels` channels: unrolled up to 16, generic beyond.
DepositFn deposit_for(int channels) {
    static constexpr std::array<DepositFn, 17> kUnrolled{
        &deposit<0>,  &deposit<1>,  &deposit<2>,  &deposit<3>,  &deposit<4>,  &deposit<5>,
        &deposit<6>,  &deposit<7>,  &deposit<8>,  &deposit<9>,  &deposit<10>, &deposit<11>,
        &deposit<12>, &deposit<13>, &deposit<14>, &deposit<15>, &deposit<16>};
    return channels <= 16 ? kUnrolled[static_cast<std::size_t>(channels)] : &deposit<0>;
}

// The sum of particle i's kernel factors over every voxel centre in its ball (for --conserve).
double discrete_weight(const Gather& g, std::size_t i) {
    constexpr std::int32_t kUnbounded = std::numeric_limits<std::int32_t>::max() / 2;
    std::array<AxisWeights<64>, 3> w;  // NOLINT(cppcoreguidelines-pro-type-member-init)
    for (int a = 0; a < 3; ++a) {
        const double x = g.position[3 * i + a];
        w[a].range = detail::reach_range(x, g.reach, g.inv_h, -kUnbounded, kUnbounded);
        if (w[a].range[1] - w[a].range[0] >= 64) {
            throw ValueError("the cut-off reaches more than 64 voxels: raise the voxel size");
        }
        axis_weights(g, x, w[a]);
    }
    double sum = 0.0;
    const double r2 = g.reach * g.reach;
    const AxisRuns ys(w[1]);
    const AxisRuns zs(w[2]);
    for (int ix = 0; ix <= w[0].range[1] - w[0].range[0]; ++ix) {
        const double rest_x = r2 - w[0].d2[ix];
        const auto [y0, y1] = ys.run(rest_x);
        for (int iy = y0; iy <= y1; ++iy) {
            const auto [z0, z1] = zs.run(rest_x - w[1].d2[iy]);
            for (int iz = z0; iz <= z1; ++iz) {
                sum += w[0].e[ix] * w[1].e[iy] * w[2].e[iz];
            }
        }
    }
    return sum;
}

}  // namespace
}  // namespace granary::continuum

namespace granary::continuum {
namespace {

constexpr double kMaxIndex = 1 << 22;  // voxel indices stay well inside the 21-bit cell keys

Coord block_of_particle(const Gather& g, std::size_t i) {
    Coord v{};
    for (int a = 0; a < 3; ++a) {
        const double u = g.particles->position[3 * i + a] / g.h;
        if (!(std::abs(u) < kMaxIndex)) {
            throw ValueError(
                fmt::format("particle {} at {} is outside the voxel index range "
                            "(±{} voxels of {} m): raise the voxel size",
                            i, g.particles->position[3 * i + a], kMaxIndex, g.h));
        }
        v[a] = grid::nearest_index(u);
    }
    return block_origin(v[0], v[1], v[2]);
}

// Sorts the particles by the block-sized cell of their nearest voxel.
void bin_particles(Gather& g) {
    const std::size_t n = g.particles->count();
    std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed;
    resize_large(keyed, n);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const auto& r) {
        for (std::size_t i = r.begin(); i < r.end(); ++i) {
            keyed[i] = {cell_key(block_of_particle(g, i)), static_cast<std::uint32_t>(i)};
        }
    });
    tbb::parallel_sort(keyed.begin(), keyed.end());
    resize_large(g.order, n);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 65536), [&](const auto& r) {
        for (std::size_t k = r.begin(); k < r.end(); ++k) {
            g.order[k] = keyed[k].second;
        }
    });
    // One hash entry per cell, at the end of its run.
    for (std::size_t k = 0, first = 0; k < n; ++k) {
        if (k + 1 == n || keyed[k + 1].first != keyed[k].first) {
            g.cells.emplace(keyed[k].first, std::pair(static_cast<std::uint32_t>(first),
                                                      static_cast<std::uint32_t>(k + 1)));
            first = k + 1;
        }
    }
}

// The leaves the particles reach, grouped by block: [first, last) of `leaves` for each block.
struct ReachedBlocks {
    std::vector<Coord> leaves;
    std::vector<Coord> origins;
    std::vector<std::pair<std::size_t, std::size_t>> ranges;
};

ReachedBlocks reached_blocks(const Gather& g) {
    std::vector<std::pair<std::uint32_t, std::uint32_t>> cells;
    cells.reserve(g.cells.size());
    for (const auto& [key, range] : g.cells) {
        cells.push_back(range);
    }
    ReachedBlocks out;
    out.leaves = detail::reached_leaves(
        g.position, cells,
        {.voxel_size = g.h, .reach = g.reach, .box_lo = g.box_lo, .box_hi = g.box_hi});
    for (std::size_t n = 0; n < out.leaves.size(); ++n) {
        const auto& l = out.leaves[n];
        const Coord o = block_origin(l[0], l[1], l[2]);
        if (out.origins.empty() || out.origins.back() != o) {
            out.origins.push_back(o);
            out.ranges.emplace_back(n, n);
        }
        out.ranges.back().second = n + 1;
    }
    return out;
}

// Where a particle's centre must lie to reach the voxels of the block at `o` (inside the box):
// a slightly wide window, so the test only rejects; block_ranges decides exactly.
std::array<float, 6> reach_window(const Gather& g, const Coord& o) {
    std::array<float, 6> w{};
    const double slack = g.reach + 1e-6 * g.h;
    for (int a = 0; a < 3; ++a) {
        w[a] = static_cast<float>(std::max(o[a], g.box_lo[a]) * g.h - slack);
        w[3 + a] = static_cast<float>(std::min(o[a] + kBlockDim - 1, g.box_hi[a]) * g.h + slack);
    }
    return w;
}

// The channel sums of one block over the particles of the cells around it.
void gather_block(const Gather& g, const Coord& o, std::vector<double>& sums, BlockMask& mask) {
    std::fill(sums.begin(), sums.end(), 0.0);
    mask = BlockMask{};
    const DepositFn add = deposit_for(g.layout->count);
    const auto window = reach_window(g, o);
    const float* x = g.position.data();
    const int l = g.reach_blocks;
    for (int dx = -l; dx <= l; ++dx) {
        for (int dy = -l; dy <= l; ++dy) {
            for (int dz = -l; dz <= l; ++dz) {
                const auto it = g.cells.find(cell_key(
                    {o[0] + dx * kBlockDim, o[1] + dy * kBlockDim, o[2] + dz * kBlockDim}));
                if (it == g.cells.end()) {
                    continue;
                }
                for (auto k = it->second.first; k < it->second.second; ++k) {
                    const float* p = x + 3 * static_cast<std::size_t>(k);
                    if (p[0] < window[0] || p[0] > window[3] || p[1] < window[1] ||
                        p[1] > window[4] || p[2] < window[2] || p[2] > window[5]) {
                        continue;
                    }
                    add(g, k, o, sums.data(), mask);
                }
            }
        }
    }
}

void set_box(Gather& g, const CoarseGrainSettings& s) {
    constexpr auto kFar = static_cast<std::int32_t>(kMaxIndex);
    g.box_lo = {-kFar, -kFar, -kFar};
    g.box_hi = {kFar, kFar, kFar};
    if (!s.box) {
        return;
    }
    for (int a = 0; a < 3; ++a) {
        const double lo = (*s.box)[a] / s.voxel_size;
        const double hi = (*s.box)[3 + a] / s.voxel_size;
        if (!(lo <= hi) || !(std::abs(lo) < kMaxIndex) || !(std::abs(hi) < kMaxIndex)) {
            throw ValueError(
                fmt::format("box axis {}: [{}, {}] is empty or too far for voxels "
                            "of {} m",
                            "xyz"[a], (*s.box)[a], (*s.box)[3 + a], s.voxel_size));
        }
        g.box_lo[a] = static_cast<std::int32_t>(std::ceil(lo));
        g.box_hi[a] = static_cast<std::int32_t>(std::floor(hi));
    }
}

void check_settings(const CgParticles& p, const CoarseGrainSettings& s) {
    const auto& k = s.kernel;
    if (!(s.voxel_size > 0.0) || !(k.width > 0.0) || !(k.cutoff > 0.0) ||
        !std::isfinite(s.voxel_size) || !std::isfinite(k.width) || !std::isfinite(k.cutoff)) {
        throw ValueError(
            fmt::format("voxel size {}, width {} and cut-off {} must be positive "
                        "and finite",
                        s.voxel_size, k.width, k.cutoff));
    }
    if (k.cutoff > 10.0) {
        throw ValueError(
            fmt::format("cut-off {} widths: at most 10 (the Gaussian is below 1e-21 "
                        "of its peak there)",
                        k.cutoff));
    }
    if (k.reach() / s.voxel_size > 30.0) {
        throw ValueError(
            fmt::format("the cut-off C·W = {} m spans more than 30 voxels of {} m: "
                        "raise the voxel size or lower the width",
                        k.reach(), s.voxel_size));
    }
    const std::size_t n = p.count();
    if (p.position.size() != 3 * n || p.mass.size() != n) {
        throw ValueError(fmt::format("{} radii but {} position values and {} masses", n,
                                     p.position.size(), p.mass.size()));
    }
}

// The positions in cell order.
void sort_positions(Gather& g) {
    const auto& xyz = g.particles->position;
    resize_large(g.position, 3 * g.order.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, g.order.size(), 4096), [&](const auto& r) {
        for (std::size_t k = r.begin(); k < r.end(); ++k) {
            std::copy_n(&xyz[3 * std::size_t{g.order[k]}], 3, &g.position[3 * k]);
        }
    });
}

Gather prepare(const CgParticles& p, const detail::ChannelLayout& layout,
               const CoarseGrainSettings& s) {
    Gather g;
    g.particles = &p;
    g.layout = &layout;
    g.h = s.voxel_size;
    g.inv_h = 1.0 / g.h;
    g.reach = s.kernel.reach();
    g.inv_two_w2 = 0.5 / (s.kernel.width * s.kernel.width);
    g.gamma = std::exp(-2.0 * g.h * g.h * g.inv_two_w2);
    g.reach_blocks = static_cast<int>(std::ceil((std::ceil(g.reach / g.h) + 1.0) / kBlockDim));
    set_box(g, s);
    bin_particles(g);
    sort_positions(g);
    g.inv_z = 1.0 / s.kernel.normalisation();
    if (s.conserve) {
        resize_large(g.scale, p.count());
        const double cell = g.h * g.h * g.h;
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, p.count(), 1024), [&](const auto& r) {
            for (std::size_t k = r.begin(); k < r.end(); ++k) {
                const double sum = discrete_weight(g, k);
                g.scale[k] = sum > 0.0 ? 1.0 / (sum * cell) : 0.0;
            }
        });
    }
    return g;
}

// Drops the leaves no voxel of which is active (reached_leaves keeps a leaf whose nearest
// voxel centre is within the reach by a rounding), moving the values of the others down.
std::shared_ptr<const grid::LeafTopology> compact(double h, std::vector<Coord>& leaves,
                                                  std::vector<grid::ActiveMask>& masks,
                                                  std::vector<grid::VoxelGrid>& grids) {
    std::size_t kept = 0;
    for (std::size_t n = 0; n < leaves.size(); ++n) {
        if (!masks[n].any()) {
            continue;
        }
        if (kept != n) {
            leaves[kept] = leaves[n];
            masks[kept] = masks[n];
            for (auto& gr : grids) {
                const auto block =
                    static_cast<std::size_t>(kLeafVoxels) * static_cast<std::size_t>(gr.components);
                std::copy_n(gr.values.begin() + static_cast<std::ptrdiff_t>(n * block), block,
                            gr.values.begin() + static_cast<std::ptrdiff_t>(kept * block));
            }
        }
        ++kept;
    }
    leaves.resize(kept);
    masks.resize(kept);
    for (auto& gr : grids) {
        // Not shrunk: a copy into a fresh array would cost more than the few dropped leaves.
        gr.values.resize(kept * kLeafVoxels * static_cast<std::size_t>(gr.components));
    }
    return std::make_shared<grid::LeafTopology>(h, std::move(leaves), std::move(masks));
}

// The fields of output leaf n (origin `leaf`) from its block's sums.
void finish_leaf(const std::vector<FieldRequest>& fields, const detail::ChannelLayout& layout,
                 const Coord& leaf, const std::vector<double>& sums, const BlockMask& block_mask,
                 std::size_t n, grid::ActiveMask& mask, std::vector<grid::VoxelGrid>& grids) {
    for (int o = 0; o < kLeafVoxels; ++o) {
        const int at =
            block_offset(leaf[0] + (o >> 6), leaf[1] + ((o >> 3) & 7), leaf[2] + (o & 7));
        if (!block_mask.test(at)) {
            continue;
        }
        mask.set(o);
        detail::finish_voxel(fields, layout, &sums[static_cast<std::size_t>(at) * layout.count],
                             n * kLeafVoxels + static_cast<std::size_t>(o), grids);
    }
}

}  // namespace

std::vector<grid::VoxelGrid> coarse_grain(const CgParticles& particles,
                                          const std::vector<FieldRequest>& fields,
                                          const CoarseGrainSettings& settings) {
    check_settings(particles, settings);
    const auto layout = detail::plan_channels(fields, particles);
    const Gather g = prepare(particles, layout, settings);
    auto reached = reached_blocks(g);
    auto& leaves = reached.leaves;
    std::vector<grid::ActiveMask> masks(leaves.size());
    auto grids = detail::make_grids(fields, particles, leaves.size());
    // One block's sums per thread, reused: a fresh 200 kB buffer per task would be fresh pages
    // each time (glibc maps allocations that large), and faulting them in costs more than
    // filling them.
    tbb::enumerable_thread_specific<std::vector<double>> scratch(
        static_cast<std::size_t>(kBlockVoxels) * layout.count);
    tbb::parallel_for(std::size_t{0}, reached.origins.size(), [&](std::size_t b) {
        auto& sums = scratch.local();
        BlockMask block_mask;
        gather_block(g, reached.origins[b], sums, block_mask);
        for (auto n = reached.ranges[b].first; n < reached.ranges[b].second; ++n) {
            finish_leaf(fields, layout, leaves[n], sums, block_mask, n, masks[n], grids);
        }
    });
    const auto topology = compact(settings.voxel_size, leaves, masks, grids);
    for (auto& gr : grids) {
        gr.topology = topology;
    }
    return grids;
}

}  // namespace granary::continuum
