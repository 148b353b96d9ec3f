# Streaming VTK XML writers (PolyData .vtp, collections .pvd) for export and pathlines.
# Written from the file format alone (VTK checks them in the tests).
add_library(granary_vtk_xml STATIC
    value_type.cpp
    xml_text.cpp
    polydata_document.cpp
    polydata_writer.cpp
    placed_stream.cpp
    polydata_files.cpp
    pvd_writer.cpp
)
target_include_directories(granary_vtk_xml PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_vtk_xml PUBLIC granary_core fmt::fmt)
granary_target_warnings(granary_vtk_xml)

# Reading polylines back (pathlines drawn by `granary render`): through VTK's XML reader, the
# one place the tool links VTK, so that any .vtp ParaView writes can be drawn.
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
add_library(granary_vtp_reader STATIC vtp_polyline_reader.cpp)
target_include_directories(granary_vtp_reader PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_vtp_reader PUBLIC granary_core PRIVATE fmt::fmt VTK::CommonCore
    VTK::CommonDataModel VTK::IOXML)
vtk_module_autoinit(TARGETS granary_vtp_reader MODULES VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
granary_target_warnings(granary_vtp_reader)
