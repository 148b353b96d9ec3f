#pragma once
// The VTK baseline of the grid benchmark: vtkPointInterpolator with a vtkGaussianKernel
// (ParaView's Point Volume Interpolator) of one particle scalar onto the voxel centres of a
// vtkImageData. VTK stays inside grid_vtk_baseline.cpp.

#include <cstddef>
#include <string>

#include "bench/bench_timing.h"
#include "bench/grid_particles.h"

namespace granary::bench {

struct VtkGaussianRun {
    Times times;                   ///< the filter's Update(), locator included
    std::size_t voxels = 0;        ///< points of the image
    std::size_t valid_voxels = 0;  ///< with a particle within the kernel's radius
    double sum = 0.0;              ///< of the interpolated values (a check that it ran)
};

/// The particles' mass interpolated onto an image of spacing `voxel` covering their bounds grown
/// by `cutoff`·`width` (its points on `granary grid`'s lattice of voxel centres), with a Gaussian
/// of standard deviation `width` cut at that radius (Sharpness = cutoff / √2, since VTK's weight is
/// exp(−(s·r/R)²)), weights normalised.
VtkGaussianRun vtk_gaussian_interpolation(const BaselineParticles& particles, double voxel,
                                          double width, double cutoff);

/// VTK's Gaussian weight at distance 2·`width` over its weight at `width`, with the sharpness
/// set as above: exp(−3/2) when it is a Gaussian of standard deviation `width`.
double vtk_gaussian_weight_ratio(double width, double cutoff);

/// VTK's SMP back-end as built and the machine's hardware threads.
std::string vtk_smp_description();

}  // namespace granary::bench
