# The derived geometry of continuum grids (docs/continuum-geometry.md): slices and their contour
# lines in plain code, iso-surfaces through OpenVDB (isosurface.cpp alone includes it), and the
# .obj writer of meshes (formats/mesh, declared here as its only user so far).
include(GranaryOpenVDB)
granary_find_openvdb()

add_library(granary_mesh_obj STATIC ${PROJECT_SOURCE_DIR}/formats/mesh/obj_writer.cpp)
target_include_directories(granary_mesh_obj PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_mesh_obj PUBLIC granary_core PRIVATE fmt::fmt)
granary_target_warnings(granary_mesh_obj)

add_library(granary_continuum_geometry STATIC
    ${CMAKE_CURRENT_LIST_DIR}/grid_slice.cpp
    ${CMAKE_CURRENT_LIST_DIR}/contour.cpp
    ${CMAKE_CURRENT_LIST_DIR}/isosurface.cpp
    ${CMAKE_CURRENT_LIST_DIR}/surface_measures.cpp)
target_include_directories(granary_continuum_geometry PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_continuum_geometry PUBLIC granary_voxel_grid
    PRIVATE OpenVDB::openvdb fmt::fmt granary_core)
granary_target_warnings(granary_continuum_geometry)
