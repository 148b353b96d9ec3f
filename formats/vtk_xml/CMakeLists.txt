# Streaming VTK XML writers (PolyData .vtp, collections .pvd) for export and pathlines.
# Written from the file format alone: VTK itself is linked only by the tests that check us.
add_library(granary_vtk_xml STATIC
    value_type.cpp
    xml_text.cpp
    polydata_document.cpp
    polydata_writer.cpp
    polydata_files.cpp
    pvd_writer.cpp
)
target_include_directories(granary_vtk_xml PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_vtk_xml PUBLIC granary_core fmt::fmt)
granary_target_warnings(granary_vtk_xml)
