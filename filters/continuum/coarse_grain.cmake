# Coarse-graining of particles onto voxel grids (plain C++ and TBB; no OpenVDB).
add_library(granary_coarse_grain ${CMAKE_CURRENT_LIST_DIR}/coarse_grain.cpp
    ${CMAKE_CURRENT_LIST_DIR}/cg_reach.cpp
    ${CMAKE_CURRENT_LIST_DIR}/cg_channels.cpp
    ${CMAKE_CURRENT_LIST_DIR}/time_average.cpp)
target_include_directories(granary_coarse_grain PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_coarse_grain PUBLIC granary_voxel_grid PRIVATE fmt::fmt TBB::tbb
    granary_core)
granary_target_warnings(granary_coarse_grain)

# A store step as the coarse-graining reads it.
add_library(granary_cg_store ${CMAKE_CURRENT_LIST_DIR}/store_particles.cpp)
target_include_directories(granary_cg_store PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_cg_store PUBLIC granary_coarse_grain granary_store
    PRIVATE granary_store_attributes fmt::fmt granary_core)
granary_target_warnings(granary_cg_store)

# Store steps → .vdb files (granary grid).
add_library(granary_grid_files ${CMAKE_CURRENT_LIST_DIR}/grid_files.cpp)
target_include_directories(granary_grid_files PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_grid_files PUBLIC granary_cg_store PRIVATE granary_vdb
    granary_fluid_resample fmt::fmt granary_core)
target_compile_definitions(granary_grid_files PRIVATE GRANARY_VERSION="${PROJECT_VERSION}")
granary_target_warnings(granary_grid_files)
