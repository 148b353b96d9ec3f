# Streamlines of continuum velocity grids (docs/streamlines.md): seeds, the RK45 integrator over
# trilinear samples and the .vtp writer, in plain C++ and TBB (no OpenVDB).
add_library(granary_streamlines STATIC
    ${CMAKE_CURRENT_LIST_DIR}/streamline_seeds.cpp
    ${CMAKE_CURRENT_LIST_DIR}/streamlines.cpp
    ${CMAKE_CURRENT_LIST_DIR}/streamline_vtp.cpp)
target_include_directories(granary_streamlines PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_streamlines PUBLIC granary_voxel_grid
    PRIVATE granary_vtk_xml fmt::fmt TBB::tbb granary_core)
granary_target_warnings(granary_streamlines)
