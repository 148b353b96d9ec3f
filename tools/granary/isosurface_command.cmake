# `granary isosurface` (docs/continuum-geometry.md).
target_sources(granary PRIVATE ${CMAKE_CURRENT_LIST_DIR}/isosurface_command.cpp)
target_link_libraries(granary PRIVATE granary_continuum_geometry granary_mesh_obj granary_vdb
    granary_vtk_xml)
