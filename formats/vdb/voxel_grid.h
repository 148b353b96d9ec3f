#pragma once
// A sparse voxel grid in OpenVDB's layout, without OpenVDB: 8³-voxel leaves, each with an
// active mask and dense values, so that filters (coarse-graining, slices, streamlines) compute
// and sample grids in plain code and only formats/vdb/vdb_file.cpp includes OpenVDB.
//
// Index space is OpenVDB's cell-centred one with a uniform linear transform: voxel (i, j, k)
// has its centre at (i, j, k) × voxel_size in world coordinates. Inactive voxels hold the
// background value 0.

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

namespace granary::grid {

inline constexpr int kLeafLog2 = 3;
inline constexpr int kLeafDim = 1 << kLeafLog2;                     // voxels per leaf edge
inline constexpr int kLeafVoxels = kLeafDim * kLeafDim * kLeafDim;  // 512

using Coord = std::array<std::int32_t, 3>;

/// Offset of voxel (i, j, k) inside its leaf, as OpenVDB numbers it: z fastest.
[[nodiscard]] constexpr int leaf_offset(std::int32_t i, std::int32_t j, std::int32_t k) {
    return ((i & (kLeafDim - 1)) << (2 * kLeafLog2)) | ((j & (kLeafDim - 1)) << kLeafLog2) |
           (k & (kLeafDim - 1));
}
/// The origin (smallest index) of the leaf that holds voxel (i, j, k).
[[nodiscard]] constexpr Coord leaf_origin(std::int32_t i, std::int32_t j, std::int32_t k) {
    constexpr std::int32_t mask = ~(kLeafDim - 1);
    return {i & mask, j & mask, k & mask};
}

/// floor(v), ceil(v) and the nearest integer (halves up) of a voxel coordinate, |v| < 2³¹,
/// without a library call: std::floor and friends are calls on x86-64 without SSE4.1, and the
/// coarse-graining takes several per particle and block.
[[nodiscard]] constexpr std::int32_t floor_index(double v) {
    const auto t = static_cast<std::int32_t>(v);
    return t - (v < t ? 1 : 0);
}
[[nodiscard]] constexpr std::int32_t ceil_index(double v) {
    const auto t = static_cast<std::int32_t>(v);
    return t + (v > t ? 1 : 0);
}
[[nodiscard]] constexpr std::int32_t nearest_index(double v) {
    return floor_index(v + 0.5);
}

/// A hash key of an origin whose coordinates are multiples of 2^log2 (a leaf's, log2 = 3, or a
/// block of leaves'): 21 bits per axis after the shift, so distinct for |index| < 2^(19 + log2).
[[nodiscard]] std::uint64_t origin_key(const Coord& origin, int log2);

/// 512 active bits of one leaf; bit n is the voxel at leaf_offset n.
struct ActiveMask {
    std::array<std::uint64_t, kLeafVoxels / 64> words{};
    [[nodiscard]] bool test(int n) const { return ((words[n >> 6] >> (n & 63)) & 1U) != 0; }
    void set(int n) { words[n >> 6] |= std::uint64_t{1} << (n & 63); }
    [[nodiscard]] int count() const;
    [[nodiscard]] bool any() const;
};

/// Which leaves exist and which of their voxels are active; shared by the grids of one
/// coarse-graining (they have the same active voxels).
class LeafTopology {
  public:
    LeafTopology() = default;
    /// `origins` unique leaf origins (in any order), one mask per origin.
    LeafTopology(double voxel_size, std::vector<Coord> origins, std::vector<ActiveMask> masks);

    [[nodiscard]] double voxel_size() const { return voxel_size_; }
    [[nodiscard]] std::size_t leaf_count() const { return origins_.size(); }
    [[nodiscard]] const std::vector<Coord>& origins() const { return origins_; }
    [[nodiscard]] const std::vector<ActiveMask>& masks() const { return masks_; }
    /// The leaf that holds voxel (i, j, k), if there is one.
    [[nodiscard]] std::optional<std::size_t> find_leaf(std::int32_t i, std::int32_t j,
                                                       std::int32_t k) const;
    [[nodiscard]] std::uint64_t active_voxel_count() const;
    /// Index bounds of the active voxels (min i j k, max i j k); nullopt when none is active.
    [[nodiscard]] std::optional<std::array<Coord, 2>> active_index_bounds() const;

  private:
    double voxel_size_ = 1.0;
    std::vector<Coord> origins_;
    std::vector<ActiveMask> masks_;
    std::unordered_map<std::uint64_t, std::uint32_t> index_;  // packed origin → leaf
};

/// One named grid: a float (components 1) or Vec3s (components 3) value per voxel.
struct VoxelGrid {
    std::string name;
    int components = 1;
    std::shared_ptr<const LeafTopology> topology;
    /// leaf_count × 512 × components floats: leaf n's voxel at offset o, component c is
    /// values[(n * 512 + o) * components + c].
    std::vector<float> values;

    [[nodiscard]] double voxel_size() const { return topology->voxel_size(); }
    /// The value of voxel (i, j, k), component c (0 when inactive or outside every leaf).
    [[nodiscard]] float voxel(std::int32_t i, std::int32_t j, std::int32_t k, int c = 0) const;
    [[nodiscard]] bool active(std::int32_t i, std::int32_t j, std::int32_t k) const;
    /// Checks components, topology and the size of values; throws ValueError naming the grid.
    void validate() const;
};

/// Trilinear interpolation of a grid at a world point, as OpenVDB's BoxSampler does: the
/// eight voxel centres around the point, inactive ones contributing the background 0.
struct GridSample {
    std::array<float, 3> value{};  ///< components used: the grid's
    /// How many of the eight corner voxels are active (0: the point is outside the field).
    int active_corners = 0;
};
[[nodiscard]] GridSample sample_trilinear(const VoxelGrid& grid, const std::array<double, 3>& p);

/// What a grid file says besides its grids: per-file metadata, as OpenVDB stores it.
struct GridFileMetadata {
    std::unordered_map<std::string, std::string> strings;
    std::unordered_map<std::string, double> numbers;
    std::unordered_map<std::string, std::int64_t> integers;
};

}  // namespace granary::grid
