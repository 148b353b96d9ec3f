#include "formats/vtk_xml/vtp_polyline_reader.h"

#include <fmt/format.h>
#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkIdList.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataReader.h>

#include <cmath>

#include "core/error.h"

namespace granary::vtk_xml {

Polylines read_vtp_polylines(const std::filesystem::path& path, const std::string& array) {
    if (!std::filesystem::is_regular_file(path)) {
        throw IoError(fmt::format("cannot open '{}': no such file", path.string()));
    }
    auto reader = vtkSmartPointer<vtkXMLPolyDataReader>::New();
    if (reader->CanReadFile(path.c_str()) == 0) {
        throw FormatError(path.string(), std::nullopt, 0,
                          "not a VTK XML PolyData file (expected <VTKFile type=\"PolyData\">)");
    }
    reader->SetFileName(path.c_str());
    reader->Update();
    vtkPolyData* data = reader->GetOutput();
    if (reader->GetErrorCode() != 0 || data == nullptr) {
        throw FormatError(path.string(), std::nullopt, std::nullopt,
                          "VTK's XML reader could not read the PolyData");
    }
    vtkDataArray* values = nullptr;
    if (!array.empty()) {
        values = data->GetPointData()->GetArray(array.c_str());
        if (values == nullptr) {
            std::string names;
            for (int a = 0; a < data->GetPointData()->GetNumberOfArrays(); ++a) {
                names += (names.empty() ? "" : ", ") +
                         std::string(data->GetPointData()->GetArrayName(a));
            }
            throw ValueError(fmt::format("'{}' has no point array '{}'; it has: {}", path.string(),
                                         array, names));
        }
    }
    Polylines out;
    for (int a = 0; a < data->GetPointData()->GetNumberOfArrays(); ++a) {
        const char* name = data->GetPointData()->GetArrayName(a);
        out.point_arrays.emplace_back(name != nullptr ? name : "");
    }
    out.line_starts.push_back(0);
    auto ids = vtkSmartPointer<vtkIdList>::New();
    vtkCellArray* lines = data->GetLines();
    for (lines->InitTraversal(); lines->GetNextCell(ids) != 0;) {
        for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k) {
            const vtkIdType point = ids->GetId(k);
            double p[3];
            data->GetPoint(point, p);
            out.xyz.insert(out.xyz.end(), {static_cast<float>(p[0]), static_cast<float>(p[1]),
                                           static_cast<float>(p[2])});
            if (values != nullptr) {
                double sum = 0.0;
                for (int c = 0; c < values->GetNumberOfComponents(); ++c) {
                    const double v = values->GetComponent(point, c);
                    sum += v * v;
                }
                out.values.push_back(static_cast<float>(values->GetNumberOfComponents() == 1
                                                            ? values->GetComponent(point, 0)
                                                            : std::sqrt(sum)));
            }
        }
        out.line_starts.push_back(static_cast<std::uint32_t>(out.xyz.size() / 3));
    }
    return out;
}

}  // namespace granary::vtk_xml
