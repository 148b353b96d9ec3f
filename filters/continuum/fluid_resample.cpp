#include "filters/continuum/fluid_resample.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <memory>

#include "core/error.h"
#include "core/log.h"
#include "formats/store/store_reader.h"

namespace granary::continuum {
namespace {

using Vec3 = std::array<double, 3>;

enum class Shape : std::uint8_t { tetra4, pyramid5, penta6, hexa8 };

// Volume types that exist but that we do not interpolate in: asked for, they throw.
constexpr std::array<const char*, 5> kUnsupportedVolumeTypes{"tetra10", "pyramid13", "penta15",
                                                             "hexa20", "nfaced"};
// A voxel centre this close (in reference coordinates) outside a cell still counts as inside,
// so that centres on shared faces and on the mesh's boundary are not lost to rounding.
constexpr double kInsideTolerance = 1e-9;
constexpr int kNewtonIterations = 50;
// Newton converges quadratically: after a step this small the error left is of its square.
constexpr double kNewtonStep = 1e-9;
// Leaf origins are packed 21 bits an axis, as LeafTopology does.
constexpr double kMaxIndex = double{1 << 23} - 16.0;
constexpr double kMaxCandidateVoxels = 4e9;

struct Cell {
    Shape shape = Shape::hexa8;
    int nodes = 8;
    const std::int32_t* connectivity = nullptr;
    std::uint64_t element = 0;  // index over the part's elements, block by block
};

struct IndexRange {
    grid::Coord lo{};
    grid::Coord hi{};
    [[nodiscard]] bool empty() const { return lo[0] > hi[0] || lo[1] > hi[1] || lo[2] > hi[2]; }
};

// A variable that becomes a grid: where its values are and how many per node or element.
struct OutputVariable {
    std::string name;
    const std::vector<float>* values = nullptr;
    int components = 1;
    bool per_element = false;
};

// ---- Shape functions: N_a(r) and dN_a/dr in each cell's reference coordinates r ∈ [0, 1]³
// (VTK's conventions, whose node orders are EnSight's for these four types).

void hexa_functions(const Vec3& r, double* n, Vec3* dn) {
    static constexpr int kCorner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                          {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    for (int a = 0; a < 8; ++a) {
        Vec3 f{};
        Vec3 df{};
        for (int d = 0; d < 3; ++d) {
            f[d] = kCorner[a][d] == 1 ? r[d] : 1.0 - r[d];
            df[d] = kCorner[a][d] == 1 ? 1.0 : -1.0;
        }
        n[a] = f[0] * f[1] * f[2];
        dn[a] = {df[0] * f[1] * f[2], f[0] * df[1] * f[2], f[0] * f[1] * df[2]};
    }
}

void tetra_functions(const Vec3& r, double* n, Vec3* dn) {
    n[0] = 1.0 - r[0] - r[1] - r[2];
    n[1] = r[0];
    n[2] = r[1];
    n[3] = r[2];
    dn[0] = {-1.0, -1.0, -1.0};
    dn[1] = {1.0, 0.0, 0.0};
    dn[2] = {0.0, 1.0, 0.0};
    dn[3] = {0.0, 0.0, 1.0};
}

// A triangle (nodes 0-2) swept along t to its opposite (nodes 3-5).
void penta_functions(const Vec3& r, double* n, Vec3* dn) {
    const double l[3] = {1.0 - r[0] - r[1], r[0], r[1]};
    static constexpr double kDl[3][2] = {{-1.0, -1.0}, {1.0, 0.0}, {0.0, 1.0}};
    for (int a = 0; a < 3; ++a) {
        n[a] = l[a] * (1.0 - r[2]);
        n[a + 3] = l[a] * r[2];
        dn[a] = {kDl[a][0] * (1.0 - r[2]), kDl[a][1] * (1.0 - r[2]), -l[a]};
        dn[a + 3] = {kDl[a][0] * r[2], kDl[a][1] * r[2], l[a]};
    }
}

// The quad base (nodes 0-3) collapsed along t onto the apex (node 4).
void pyramid_functions(const Vec3& r, double* n, Vec3* dn) {
    const double u = r[0];
    const double v = r[1];
    const double b[4] = {(1 - u) * (1 - v), u * (1 - v), u * v, (1 - u) * v};
    const double db[4][2] = {{-(1 - v), -(1 - u)}, {1 - v, -u}, {v, u}, {-v, 1 - u}};
    for (int a = 0; a < 4; ++a) {
        n[a] = b[a] * (1.0 - r[2]);
        dn[a] = {db[a][0] * (1.0 - r[2]), db[a][1] * (1.0 - r[2]), -b[a]};
    }
    n[4] = r[2];
    dn[4] = {0.0, 0.0, 1.0};
}

void shape_functions(Shape s, const Vec3& r, double* n, Vec3* dn) {
    switch (s) {
        case Shape::hexa8:
            return hexa_functions(r, n, dn);
        case Shape::tetra4:
            return tetra_functions(r, n, dn);
        case Shape::penta6:
            return penta_functions(r, n, dn);
        case Shape::pyramid5:
            return pyramid_functions(r, n, dn);
    }
}

Vec3 reference_centre(Shape s) {
    switch (s) {
        case Shape::tetra4:
            return {0.25, 0.25, 0.25};
        case Shape::penta6:
            return {1.0 / 3.0, 1.0 / 3.0, 0.5};
        case Shape::pyramid5:
            return {0.5, 0.5, 0.2};
        case Shape::hexa8:
            break;
    }
    return {0.5, 0.5, 0.5};
}

bool inside_reference(Shape s, const Vec3& r) {
    constexpr double e = kInsideTolerance;
    const bool unit_cube =
        r[0] >= -e && r[0] <= 1 + e && r[1] >= -e && r[1] <= 1 + e && r[2] >= -e && r[2] <= 1 + e;
    switch (s) {
        case Shape::tetra4:
            return r[0] >= -e && r[1] >= -e && r[2] >= -e && r[0] + r[1] + r[2] <= 1 + e;
        case Shape::penta6:
            return unit_cube && r[0] + r[1] <= 1 + e;
        case Shape::pyramid5:
        case Shape::hexa8:
            break;
    }
    return unit_cube;
}

// Solves J d = f by Cramer's rule; false when J is singular (a degenerate cell or point).
bool solve3(const std::array<Vec3, 3>& j, const Vec3& f, Vec3& d) {
    const double det = j[0][0] * (j[1][1] * j[2][2] - j[1][2] * j[2][1]) -
                       j[0][1] * (j[1][0] * j[2][2] - j[1][2] * j[2][0]) +
                       j[0][2] * (j[1][0] * j[2][1] - j[1][1] * j[2][0]);
    if (!(std::abs(det) > 0.0) || !std::isfinite(det)) {
        return false;
    }
    for (int c = 0; c < 3; ++c) {
        std::array<Vec3, 3> m = j;
        for (int row = 0; row < 3; ++row) {
            m[row][c] = f[row];
        }
        d[c] = (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])) /
               det;
    }
    return true;
}

// Where p lies in the cell with node coordinates x: Newton's iteration on x(r) = p from r as
// given (the answer for the previous voxel centre, a step away, so that two or three
// iterations do), left in r. Fills the shape functions at the answer; false when p is outside
// the cell or the iteration fails (then r is reset to the reference centre).
bool locate(Shape s, int nodes, const Vec3* x, const Vec3& p, Vec3& r, double* n) {
    std::array<Vec3, 8> dn{};
    bool converged = false;
    for (int iteration = 0; iteration < kNewtonIterations && !converged; ++iteration) {
        shape_functions(s, r, n, dn.data());
        Vec3 f{-p[0], -p[1], -p[2]};
        std::array<Vec3, 3> jacobian{};
        for (int a = 0; a < nodes; ++a) {
            for (int i = 0; i < 3; ++i) {
                f[i] += n[a] * x[a][i];
                for (int k = 0; k < 3; ++k) {
                    jacobian[i][k] += x[a][i] * dn[a][k];
                }
            }
        }
        Vec3 d{};
        if (!solve3(jacobian, f, d)) {
            r = reference_centre(s);
            return false;
        }
        for (int k = 0; k < 3; ++k) {
            r[k] -= d[k];
        }
        if (std::max({std::abs(r[0]), std::abs(r[1]), std::abs(r[2])}) > 4.0) {
            r = reference_centre(s);
            return false;  // far outside: Newton is leaving the cell
        }
        converged = std::max({std::abs(d[0]), std::abs(d[1]), std::abs(d[2])}) < kNewtonStep;
    }
    if (!converged) {
        r = reference_centre(s);
        return false;
    }
    shape_functions(s, r, n, dn.data());
    return inside_reference(s, r);
}

// ---- The part's cells and variables.

std::string part_label(const store::PartStep& part) {
    return fmt::format("part {} '{}'", part.number, part.name);
}

std::optional<Shape> shape_of(const std::string& type) {
    if (type == "tetra4") {
        return Shape::tetra4;
    }
    if (type == "pyramid5") {
        return Shape::pyramid5;
    }
    if (type == "penta6") {
        return Shape::penta6;
    }
    if (type == "hexa8") {
        return Shape::hexa8;
    }
    return std::nullopt;
}

int node_count(Shape s) {
    static constexpr int kNodes[4] = {4, 5, 6, 8};
    return kNodes[static_cast<int>(s)];
}

void check_block(const store::PartStep& part, const store::PartElements& block, int nodes) {
    const auto node_total = static_cast<std::int32_t>(part.xyz.size() / 3);
    if (block.connectivity.size() != block.count * static_cast<std::uint64_t>(nodes)) {
        throw ValueError(fmt::format("{}: its {} block has {} connectivity entries for {} cells",
                                     part_label(part), block.type, block.connectivity.size(),
                                     block.count));
    }
    for (std::size_t k = 0; k < block.connectivity.size(); ++k) {
        const std::int32_t node = block.connectivity[k];
        if (node < 0 || node >= node_total) {
            throw ValueError(fmt::format("{}: {} cell {} names node {} of {}", part_label(part),
                                         block.type, k / static_cast<std::size_t>(nodes), node,
                                         node_total));
        }
    }
}

// The cells of every supported volume block; other volume types throw, surface, bar and point
// blocks are passed over.
std::vector<Cell> collect_cells(const store::PartStep& part, std::uint64_t& element_total) {
    std::vector<Cell> cells;
    std::vector<std::string> held;
    element_total = 0;
    for (const auto& block : part.elements) {
        const auto shape = shape_of(block.type);
        const bool unsupported =
            std::find(kUnsupportedVolumeTypes.begin(), kUnsupportedVolumeTypes.end(), block.type) !=
            kUnsupportedVolumeTypes.end();
        if (unsupported) {
            throw ValueError(fmt::format(
                "{}: {} cells are not supported; the fluid resampling interpolates in {}",
                part_label(part), block.type, fmt::join(kFluidCellTypes, ", ")));
        }
        held.push_back(fmt::format("{} {}", block.count, block.type));
        if (shape) {
            const int nodes = node_count(*shape);
            check_block(part, block, nodes);
            for (std::uint64_t e = 0; e < block.count; ++e) {
                cells.push_back(
                    {*shape, nodes, block.connectivity.data() + e * nodes, element_total + e});
            }
        }
        element_total += block.count;
    }
    if (cells.empty()) {
        throw ValueError(fmt::format(
            "{} has no volume elements (it holds {}); a fluid part needs {} cells",
            part_label(part),
            held.empty() ? std::string("none") : fmt::format("{}", fmt::join(held, ", ")),
            fmt::join(kFluidCellTypes, ", ")));
    }
    return cells;
}

std::vector<OutputVariable> output_variables(const store::PartStep& part,
                                             const std::vector<store::PartVariableInfo>& infos,
                                             std::uint64_t element_total) {
    std::vector<OutputVariable> out;
    const std::uint64_t nodes = part.xyz.size() / 3;
    for (std::size_t v = 0; v < infos.size() && v < part.values.size(); ++v) {
        const auto& info = infos[v];
        const auto& values = part.values[v];
        if (values.empty()) {
            continue;  // the part does not have this variable
        }
        if (info.components != 1 && info.components != 3) {
            log::warn(
                "{}: variable '{}' has {} components; only scalars and vectors become "
                "grids, so it is left out",
                part_label(part), info.name, info.components);
            continue;
        }
        const std::uint64_t expected = static_cast<std::uint64_t>(info.components) *
                                       (info.per_element ? element_total : nodes);
        if (values.size() != expected) {
            throw ValueError(fmt::format("{}: variable '{}' has {} values, expected {} ({} per {})",
                                         part_label(part), info.name, values.size(), expected,
                                         info.components, info.per_element ? "element" : "node"));
        }
        out.push_back({info.name, &values, info.components, info.per_element});
    }
    return out;
}

// ---- Cells binned to leaves.

Vec3 node_position(const store::PartStep& part, std::int32_t node) {
    const auto k = static_cast<std::size_t>(node) * 3;
    return {part.xyz[k], part.xyz[k + 1], part.xyz[k + 2]};
}

// The voxel centres within the cell's bounding box (and the box, if any).
IndexRange voxel_range(const store::PartStep& part, const Cell& cell, double h,
                       const std::optional<ResampleBox>& box) {
    Vec3 lo = node_position(part, cell.connectivity[0]);
    Vec3 hi = lo;
    for (int a = 1; a < cell.nodes; ++a) {
        const Vec3 p = node_position(part, cell.connectivity[a]);
        for (int d = 0; d < 3; ++d) {
            lo[d] = std::min(lo[d], p[d]);
            hi[d] = std::max(hi[d], p[d]);
        }
    }
    IndexRange r;
    for (int d = 0; d < 3; ++d) {
        double first = std::ceil(lo[d] / h - kInsideTolerance);
        double last = std::floor(hi[d] / h + kInsideTolerance);
        if (box) {
            first = std::max(first, std::ceil((*box)[d] / h));
            last = std::min(last, std::floor((*box)[d + 3] / h));
        }
        if (!(std::abs(first) < kMaxIndex && std::abs(last) < kMaxIndex)) {
            throw ValueError(fmt::format(
                "a voxel size of {} m is too small for {}: voxel indices would pass ±2^23", h,
                part_label(part)));
        }
        r.lo[d] = static_cast<std::int32_t>(first);
        r.hi[d] = static_cast<std::int32_t>(last);
    }
    return r;
}

// Leaf origins packed so that integer order is (x, y, z) order, as LeafTopology sorts them.
std::uint64_t leaf_key(const grid::Coord& origin) {
    const auto axis = [](std::int32_t v) {
        return static_cast<std::uint64_t>((v >> grid::kLeafLog2) + (1 << 20)) & 0x1FFFFF;
    };
    return (axis(origin[0]) << 42) | (axis(origin[1]) << 21) | axis(origin[2]);
}

grid::Coord leaf_of_key(std::uint64_t key) {
    const auto axis = [key](int shift) {
        return static_cast<std::int32_t>(((key >> shift) & 0x1FFFFF)) - (1 << 20);
    };
    return {axis(42) << grid::kLeafLog2, axis(21) << grid::kLeafLog2, axis(0) << grid::kLeafLog2};
}

struct LeafCell {
    std::uint64_t leaf = 0;
    std::uint32_t cell = 0;
    friend bool operator<(const LeafCell& a, const LeafCell& b) {
        return a.leaf != b.leaf ? a.leaf < b.leaf : a.cell < b.cell;
    }
};

template <typename Visit>
void for_each_leaf(const IndexRange& r, Visit&& visit) {
    const grid::Coord lo = grid::leaf_origin(r.lo[0], r.lo[1], r.lo[2]);
    for (std::int32_t i = lo[0]; i <= r.hi[0]; i += grid::kLeafDim) {
        for (std::int32_t j = lo[1]; j <= r.hi[1]; j += grid::kLeafDim) {
            for (std::int32_t k = lo[2]; k <= r.hi[2]; k += grid::kLeafDim) {
                visit(grid::Coord{i, j, k});
            }
        }
    }
}

// Every (leaf, cell) pair whose voxel ranges meet, sorted by leaf, then cell.
std::vector<LeafCell> bin_cells(const std::vector<IndexRange>& ranges) {
    std::vector<std::uint64_t> start(ranges.size() + 1, 0);
    double candidates = 0.0;
    for (std::size_t c = 0; c < ranges.size(); ++c) {
        std::uint64_t n = 0;
        if (!ranges[c].empty()) {
            for_each_leaf(ranges[c], [&n](const grid::Coord&) { ++n; });
            double voxels = 1.0;
            for (int d = 0; d < 3; ++d) {
                voxels *= ranges[c].hi[d] - ranges[c].lo[d] + 1.0;
            }
            candidates += voxels;
        }
        start[c + 1] = start[c] + n;
    }
    if (candidates > kMaxCandidateVoxels) {
        throw ValueError(
            fmt::format("the voxel size is too small: {:.3g} voxel centres to test "
                        "(at most {:.0g})",
                        candidates, kMaxCandidateVoxels));
    }
    std::vector<LeafCell> pairs(start.back());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, ranges.size(), 64), [&](auto block) {
        for (std::size_t c = block.begin(); c != block.end(); ++c) {
            std::uint64_t at = start[c];
            if (!ranges[c].empty()) {
                for_each_leaf(ranges[c], [&](const grid::Coord& origin) {
                    pairs[at++] = {leaf_key(origin), static_cast<std::uint32_t>(c)};
                });
            }
        }
    });
    tbb::parallel_sort(pairs.begin(), pairs.end());
    return pairs;
}

// ---- One leaf, filled from the cells binned to it.

struct LeafResult {
    grid::Coord origin{};
    grid::ActiveMask mask;
    std::vector<std::vector<float>> values;  // per output variable: 512 × components
};

struct ResampleInputs {
    const store::PartStep* part = nullptr;
    const std::vector<Cell>* cells = nullptr;
    const std::vector<IndexRange>* ranges = nullptr;
    const std::vector<OutputVariable>* variables = nullptr;
    double voxel_size = 0.0;
};

void write_voxel(LeafResult& leaf, int offset, const ResampleInputs& in, const Cell& cell,
                 const double* n) {
    const auto& variables = *in.variables;
    if (leaf.values.empty()) {
        leaf.values.resize(variables.size());
        for (std::size_t v = 0; v < variables.size(); ++v) {
            leaf.values[v].assign(
                grid::kLeafVoxels * static_cast<std::size_t>(variables[v].components), 0.0f);
        }
    }
    for (std::size_t v = 0; v < variables.size(); ++v) {
        const OutputVariable& var = variables[v];
        const auto comps = static_cast<std::size_t>(var.components);
        float* out = leaf.values[v].data() + static_cast<std::size_t>(offset) * comps;
        for (std::size_t c = 0; c < comps; ++c) {
            double value = 0.0;
            if (var.per_element) {
                value = (*var.values)[cell.element * comps + c];
            } else {
                for (int a = 0; a < cell.nodes; ++a) {
                    value +=
                        n[a] *
                        (*var.values)[static_cast<std::size_t>(cell.connectivity[a]) * comps + c];
                }
            }
            out[c] = static_cast<float>(value);
        }
    }
}

void fill_from_cell(LeafResult& leaf, const ResampleInputs& in, std::uint32_t c) {
    const Cell& cell = (*in.cells)[c];
    const IndexRange& range = (*in.ranges)[c];
    std::array<Vec3, 8> x{};
    for (int a = 0; a < cell.nodes; ++a) {
        x[a] = node_position(*in.part, cell.connectivity[a]);
    }
    std::array<double, 8> n{};
    Vec3 guess = reference_centre(cell.shape);
    const grid::Coord& o = leaf.origin;
    const double h = in.voxel_size;
    const auto first = [&](int d) { return std::max(range.lo[d], o[d]); };
    const auto last = [&](int d) { return std::min(range.hi[d], o[d] + grid::kLeafDim - 1); };
    for (std::int32_t i = first(0); i <= last(0); ++i) {
        for (std::int32_t j = first(1); j <= last(1); ++j) {
            for (std::int32_t k = first(2); k <= last(2); ++k) {
                const int offset = grid::leaf_offset(i, j, k);
                if (leaf.mask.test(offset)) {
                    continue;  // an earlier cell of the part has it
                }
                if (locate(cell.shape, cell.nodes, x.data(), {i * h, j * h, k * h}, guess,
                           n.data())) {
                    leaf.mask.set(offset);
                    write_voxel(leaf, offset, in, cell, n.data());
                }
            }
        }
    }
}

std::vector<LeafResult> fill_leaves(const std::vector<LeafCell>& pairs, const ResampleInputs& in) {
    std::vector<std::size_t> group_start;
    for (std::size_t p = 0; p < pairs.size(); ++p) {
        if (p == 0 || pairs[p].leaf != pairs[p - 1].leaf) {
            group_start.push_back(p);
        }
    }
    group_start.push_back(pairs.size());
    std::vector<LeafResult> leaves(group_start.size() - 1);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, leaves.size(), 4), [&](auto block) {
        for (std::size_t g = block.begin(); g != block.end(); ++g) {
            LeafResult& leaf = leaves[g];
            leaf.origin = leaf_of_key(pairs[group_start[g]].leaf);
            for (std::size_t p = group_start[g]; p < group_start[g + 1]; ++p) {
                fill_from_cell(leaf, in, pairs[p].cell);
            }
        }
    });
    return leaves;
}

std::vector<grid::VoxelGrid> assemble(std::vector<LeafResult>& leaves,
                                      const std::vector<OutputVariable>& variables, double h) {
    std::erase_if(leaves, [](const LeafResult& l) { return !l.mask.any(); });
    std::vector<grid::Coord> origins;
    std::vector<grid::ActiveMask> masks;
    origins.reserve(leaves.size());
    masks.reserve(leaves.size());
    for (const auto& l : leaves) {
        origins.push_back(l.origin);
        masks.push_back(l.mask);
    }
    auto topology =
        std::make_shared<const grid::LeafTopology>(h, std::move(origins), std::move(masks));
    std::vector<grid::VoxelGrid> grids;
    for (std::size_t v = 0; v < variables.size(); ++v) {
        grid::VoxelGrid g;
        g.name = "fluid_" + variables[v].name;
        g.components = variables[v].components;
        g.topology = topology;
        const std::size_t leaf_floats = grid::kLeafVoxels * static_cast<std::size_t>(g.components);
        g.values.resize(leaves.size() * leaf_floats);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, leaves.size()), [&](auto block) {
            for (std::size_t l = block.begin(); l != block.end(); ++l) {
                std::copy(leaves[l].values[v].begin(), leaves[l].values[v].end(),
                          g.values.begin() + static_cast<std::ptrdiff_t>(l * leaf_floats));
            }
        });
        grids.push_back(std::move(g));
    }
    return grids;
}

// The part named `wanted`, else the part whose number it is.
const store::PartStep* find_part(const std::vector<store::PartStep>& parts,
                                 const std::string& wanted) {
    for (const auto& p : parts) {
        if (p.name == wanted) {
            return &p;
        }
    }
    int number = 0;
    const auto [end, error] = std::from_chars(wanted.data(), wanted.data() + wanted.size(), number);
    if (error == std::errc() && end == wanted.data() + wanted.size()) {
        for (const auto& p : parts) {
            if (p.number == number) {
                return &p;
            }
        }
    }
    return nullptr;
}

}  // namespace

std::vector<grid::VoxelGrid> resample_fluid_part(
    const store::PartStep& part, const std::vector<store::PartVariableInfo>& variables,
    double voxel_size, const std::optional<ResampleBox>& box) {
    if (!(voxel_size > 0.0) || !std::isfinite(voxel_size)) {
        throw ValueError(fmt::format("voxel size {} must be positive and finite", voxel_size));
    }
    std::uint64_t element_total = 0;
    const std::vector<Cell> cells = collect_cells(part, element_total);
    const std::vector<OutputVariable> outputs = output_variables(part, variables, element_total);
    std::vector<IndexRange> ranges(cells.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells.size(), 256), [&](auto block) {
        for (std::size_t c = block.begin(); c != block.end(); ++c) {
            ranges[c] = voxel_range(part, cells[c], voxel_size, box);
        }
    });
    const std::vector<LeafCell> pairs = bin_cells(ranges);
    const ResampleInputs in{&part, &cells, &ranges, &outputs, voxel_size};
    std::vector<LeafResult> leaves = fill_leaves(pairs, in);
    return assemble(leaves, outputs, voxel_size);
}

std::vector<grid::VoxelGrid> resample_store_fluid(const store::Store& store, std::size_t step,
                                                  const std::string& part, double voxel_size,
                                                  const std::optional<ResampleBox>& box) {
    const std::vector<store::PartStep> parts = store.read_parts(step);
    if (parts.empty()) {
        throw ValueError(fmt::format("store '{}' has no parts at step {}, so no fluid part",
                                     store.path().string(), step));
    }
    const store::PartStep* found = find_part(parts, part);
    if (found == nullptr) {
        std::vector<std::string> names;
        names.reserve(parts.size());
        for (const auto& p : parts) {
            names.push_back(fmt::format("{} '{}'", p.number, p.name));
        }
        throw ValueError(fmt::format("no part '{}' at step {} of store '{}'; the parts are: {}",
                                     part, step, store.path().string(), fmt::join(names, ", ")));
    }
    return with_context(fmt::format("resampling {} at step {} of store '{}'", part_label(*found),
                                    step, store.path().string()),
                        [&] {
                            return resample_fluid_part(*found, store.manifest().part_variables,
                                                       voxel_size, box);
                        });
}

}  // namespace granary::continuum
