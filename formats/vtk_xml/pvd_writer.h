#pragma once
// ParaView collections (.pvd): one XML file listing datasets by time and part, so a whole run
// of .vtp files opens as one time series.

#include <filesystem>
#include <vector>

namespace granary::vtk_xml {

/// One dataset of a collection.
struct PvdEntry {
    double timestep = 0.0;
    int part = 0;
    /// Relative to the .pvd's folder; an absolute path is made relative to it when written.
    std::filesystem::path file;
};

/// Writes the collection to `path` atomically (a committed StagedFile); throws ValueError for a
/// non-finite time or an empty file name, IoError on I/O.
void write_pvd(const std::filesystem::path& path, const std::vector<PvdEntry>& entries);

}  // namespace granary::vtk_xml
