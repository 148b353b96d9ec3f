#pragma once
// A .vtp read by VTK's own vtkXMLPolyDataReader (an independent reader of what we write), failing
// the running test on any error or warning VTK reports while reading. For tests that link VTK.

#include <gtest/gtest.h>
#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkNew.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataReader.h>

#include <filesystem>

namespace granary::testing {

inline void fail_on_vtk_message(vtkObject* /*caller*/, unsigned long /*event*/, void* /*client*/,
                                void* call_data) {
    ADD_FAILURE() << "VTK: " << static_cast<const char*>(call_data);
}

inline vtkSmartPointer<vtkPolyData> read_vtp_with_vtk(const std::filesystem::path& path) {
    vtkNew<vtkXMLPolyDataReader> reader;
    vtkNew<vtkCallbackCommand> report;
    report->SetCallback(fail_on_vtk_message);
    reader->AddObserver(vtkCommand::ErrorEvent, report);
    reader->AddObserver(vtkCommand::WarningEvent, report);
    EXPECT_EQ(reader->CanReadFile(path.c_str()), 1) << path;
    reader->SetFileName(path.c_str());
    reader->Update();
    vtkSmartPointer<vtkPolyData> out = reader->GetOutput();
    return out;
}

}  // namespace granary::testing
