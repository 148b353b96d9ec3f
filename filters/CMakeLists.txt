# Filters over a store: pathlines (more with later issues).
find_package(TBB 2021 CONFIG REQUIRED COMPONENTS tbb)
add_library(granary_pathlines pathlines/pathlines.cpp pathlines/csv_rows.cpp pathlines/csv_sink.cpp
    pathlines/vtp_sink.cpp)
target_include_directories(granary_pathlines PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_pathlines PUBLIC granary_store granary_vtk_xml PRIVATE fmt::fmt
    TBB::tbb)
granary_target_warnings(granary_pathlines)

add_library(granary_surfaces surfaces/triangulate.cpp)
target_include_directories(granary_surfaces PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_surfaces PUBLIC granary_store PRIVATE fmt::fmt granary_core)
granary_target_warnings(granary_surfaces)

# A store's attributes by what they mean (render and the continuum).
add_library(granary_store_attributes store_attributes.cpp)
target_include_directories(granary_store_attributes PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_store_attributes PUBLIC granary_store granary_attribute_roles)
granary_target_warnings(granary_store_attributes)

# Scenes for the renderers from a store's step.
add_library(granary_store_scene render/store_scene.cpp)
target_include_directories(granary_store_scene PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_store_scene PUBLIC granary_store granary_scene
    PRIVATE granary_surfaces granary_store_attributes fmt::fmt granary_core)
granary_target_warnings(granary_store_scene)

# The defaults of a view of a store's steps (colour-by, ranges, camera, pathline tubes), shared by
# `granary render` and the viewer.
add_library(granary_store_view render/store_view.cpp)
target_include_directories(granary_store_view PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_store_view PUBLIC granary_store_scene granary_vtp_reader
    granary_scene PRIVATE granary_store_attributes granary_core)
granary_target_warnings(granary_store_view)

# The continuum (filters/continuum/README.md): each piece declares its library in its own file.
include(${CMAKE_CURRENT_LIST_DIR}/continuum/coarse_grain.cmake OPTIONAL)
include(${CMAKE_CURRENT_LIST_DIR}/continuum/geometry.cmake OPTIONAL)
include(${CMAKE_CURRENT_LIST_DIR}/continuum/streamlines.cmake OPTIONAL)
include(${CMAKE_CURRENT_LIST_DIR}/continuum/fluid.cmake OPTIONAL)

# Continuum overlays for the renderers (slices, contours, iso-surfaces, streamlines), after the
# continuum geometry it draws.
add_library(granary_continuum_overlay render/continuum_overlay.cpp)
target_include_directories(granary_continuum_overlay PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_continuum_overlay PUBLIC granary_scene
    PRIVATE granary_continuum_geometry granary_vdb granary_vtp_reader granary_store_scene
    granary_store_view fmt::fmt
    granary_core)
granary_target_warnings(granary_continuum_overlay)
