#include "bench/grid_vtk_baseline.h"

#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkGaussianKernel.h>
#include <vtkIdList.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPointInterpolator.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSMP.h>  // the back-end macros only: vtkSMPTools.h does not compile as C++20
#include <vtkStaticPointLocator.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <thread>

namespace granary::bench {
namespace {

// VTK's weight is exp(−(s·r/R)²); a Gaussian of standard deviation W is exp(−r²/2W²), so
// s = R/(√2·W) = C/√2 for R = C·W.
void set_gaussian(vtkGaussianKernel& kernel, double width, double cutoff) {
    kernel.SetKernelFootprintToRadius();
    kernel.SetRadius(cutoff * width);
    kernel.SetSharpness(cutoff / std::numbers::sqrt2);
}

vtkNew<vtkPolyData> particle_cloud(const BaselineParticles& p) {
    vtkNew<vtkFloatArray> xyz;
    xyz->SetNumberOfComponents(3);
    xyz->SetArray(const_cast<float*>(p.position.data()),  // VTK reads it only; we keep it
                  static_cast<vtkIdType>(p.position.size()), 1);
    vtkNew<vtkPoints> points;
    points->SetData(xyz);
    vtkNew<vtkFloatArray> mass;
    mass->SetName("mass");
    mass->SetArray(const_cast<float*>(p.mass.data()), static_cast<vtkIdType>(p.count()), 1);
    vtkNew<vtkPolyData> cloud;
    cloud->SetPoints(points);
    cloud->GetPointData()->AddArray(mass);
    return cloud;
}

// Voxel centres spaced `voxel` over the cloud's bounds grown by the kernel's radius, on the
// lattice of `granary grid` (centres at integer multiples of the voxel size), so that both
// compute the same voxels.
vtkNew<vtkImageData> voxel_centres(vtkPolyData& cloud, double voxel, double reach) {
    double b[6];
    cloud.GetBounds(b);
    int dims[3];
    double origin[3];
    for (int a = 0; a < 3; ++a) {
        const double first = std::floor((b[2 * a] - reach) / voxel);
        const double last = std::ceil((b[2 * a + 1] + reach) / voxel);
        dims[a] = 1 + static_cast<int>(last - first);
        origin[a] = first * voxel;
    }
    vtkNew<vtkImageData> image;
    image->SetDimensions(dims);
    image->SetOrigin(origin);
    image->SetSpacing(voxel, voxel, voxel);
    return image;
}

}  // namespace

VtkGaussianRun vtk_gaussian_interpolation(const BaselineParticles& particles, double voxel,
                                          double width, double cutoff) {
    auto cloud = particle_cloud(particles);
    auto image = voxel_centres(*cloud, voxel, cutoff * width);
    vtkNew<vtkGaussianKernel> kernel;
    set_gaussian(*kernel, width, cutoff);
    vtkNew<vtkPointInterpolator> filter;
    filter->SetInputData(image);
    filter->SetSourceData(cloud);
    filter->SetKernel(kernel);
    filter->SetNullPointsStrategyToMaskPoints();  // marks the voxels no particle reaches
    const Stopwatch watch;
    filter->Update();
    VtkGaussianRun run;
    run.times = watch.elapsed();
    auto* out = filter->GetOutput();
    auto* values = out->GetPointData()->GetArray("mass");
    auto* valid = out->GetPointData()->GetArray(filter->GetValidPointsMaskArrayName().c_str());
    if (values == nullptr || valid == nullptr) {
        throw std::runtime_error("vtkPointInterpolator gave no mass or mask array");
    }
    run.voxels = static_cast<std::size_t>(out->GetNumberOfPoints());
    for (vtkIdType i = 0; i < out->GetNumberOfPoints(); ++i) {
        if (valid->GetTuple1(i) != 0.0) {
            ++run.valid_voxels;
            run.sum += values->GetTuple1(i);
        }
    }
    return run;
}

double vtk_gaussian_weight_ratio(double width, double cutoff) {
    BaselineParticles two;
    two.position = {static_cast<float>(width),       0.0F, 0.0F,
                    static_cast<float>(2.0 * width), 0.0F, 0.0F};
    two.mass = {1.0F, 1.0F};
    auto cloud = particle_cloud(two);
    vtkNew<vtkStaticPointLocator> locator;
    locator->SetDataSet(cloud);
    locator->BuildLocator();
    vtkNew<vtkGaussianKernel> kernel;
    set_gaussian(*kernel, width, cutoff);
    kernel->NormalizeWeightsOff();
    kernel->Initialize(locator, cloud, cloud->GetPointData());
    vtkNew<vtkIdList> ids;
    ids->InsertNextId(0);
    ids->InsertNextId(1);
    vtkNew<vtkDoubleArray> weights;
    double origin[3] = {0.0, 0.0, 0.0};
    kernel->ComputeWeights(origin, ids, nullptr, weights);
    return weights->GetValue(1) / weights->GetValue(0);
}

std::string vtk_smp_description() {
    return std::string("SMP back-end ") + VTK_SMP_BACKEND + ", " +
           std::to_string(std::thread::hardware_concurrency()) + " hardware threads";
}

}  // namespace granary::bench
