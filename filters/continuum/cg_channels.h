#pragma once
// Internal to coarse_grain.cpp and its finishing step: which sums a set of fields needs per
// voxel (the "channels"), each particle's value for every channel, and how the fields come out
// of the sums. A channel is Σᵢ qᵢ φᵢ for one per-particle quantity qᵢ (1, mᵢ, Vᵢ, mᵢvᵢ, …).

#include <array>
#include <string>
#include <vector>

#include "filters/continuum/coarse_grain.h"

namespace granary::continuum::detail {

struct ChannelLayout {
    static constexpr int kNone = -1;
    static constexpr int kMaxChannels = 64;
    int count = 0;              ///< channels per voxel
    int number = kNone;         ///< Σ φ
    int mass = kNone;           ///< Σ m φ
    int volume = kNone;         ///< Σ V φ
    int momentum = kNone;       ///< 3 channels: Σ m v φ
    int energy = kNone;         ///< Σ m |v|² φ (twice the kinetic energy density)
    int second_moment = kNone;  ///< 6 channels: Σ m v_a v_b φ (xx yy zz xy xz yz)
    int spin = kNone;           ///< 3 channels: Σ m ω φ
    struct Mean {
        int first = kNone;
        int components = 1;
        std::size_t attribute = 0;  ///< index into CgParticles::attributes
    };
    std::vector<Mean> means;  ///< one per mean_attribute request, in request order
    /// > 0 without a volume channel: Σ V φ = Σ m φ × this (CgParticles::grain_density).
    double volume_per_mass = 0.0;
};

/// The channels `fields` need; throws ValueError when the particles lack what a field needs.
ChannelLayout plan_channels(const std::vector<FieldRequest>& fields, const CgParticles& particles);

/// Particle i's channel values into out[0 … layout.count − 1].
void channel_row(const ChannelLayout& layout, const CgParticles& particles, std::size_t i,
                 double* out);

/// Output grids (without topology) for `fields`, named and sized for `leaves` leaves.
std::vector<grid::VoxelGrid> make_grids(const std::vector<FieldRequest>& fields,
                                        const CgParticles& particles, std::size_t leaves);

/// Writes the fields of one voxel from its channel sums `sums` into the grids at value index
/// `voxel` (leaf × 512 + offset).
void finish_voxel(const std::vector<FieldRequest>& fields, const ChannelLayout& layout,
                  const double* sums, std::size_t voxel, std::vector<grid::VoxelGrid>& grids);

}  // namespace granary::continuum::detail
