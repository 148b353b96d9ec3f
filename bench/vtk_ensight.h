#pragma once
// VTK's EnSight reader as ParaView opens a run, for the benchmarks' baselines: every variable,
// the measured particles by their index in the file (VTK's legacy Gold readers drop the IDs), and
// its time values as the pipeline reports them.

#include <vtkGenericEnSightReader.h>
#include <vtkInformation.h>
#include <vtkStreamingDemandDrivenPipeline.h>

#include <filesystem>
#include <vector>

namespace granary::bench {

inline void open_like_paraview(vtkGenericEnSightReader& reader,
                               const std::filesystem::path& case_file) {
    reader.SetCaseFileName(case_file.c_str());
    reader.ReadAllVariablesOn();
    reader.ParticleCoordinatesByIndexOn();
}

/// The run's time values, from the reader's pipeline information.
inline std::vector<double> time_values(vtkGenericEnSightReader& reader) {
    reader.UpdateInformation();
    auto* info = reader.GetOutputInformation(0);
    const auto key = vtkStreamingDemandDrivenPipeline::TIME_STEPS();
    std::vector<double> times(static_cast<std::size_t>(info->Length(key)));
    info->Get(key, times.data());
    return times;
}

}  // namespace granary::bench
