# Sparse voxel grids (no OpenVDB) and their .vdb files (the one OpenVDB I/O unit).
add_library(granary_voxel_grid voxel_grid.cpp)
target_include_directories(granary_voxel_grid PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_voxel_grid PUBLIC granary_core PRIVATE fmt::fmt)
granary_target_warnings(granary_voxel_grid)

include(GranaryOpenVDB)
granary_find_openvdb()
add_library(granary_vdb vdb_file.cpp)
target_include_directories(granary_vdb PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_vdb PUBLIC granary_voxel_grid PRIVATE OpenVDB::openvdb TBB::tbb fmt::fmt
    granary_core)
granary_target_warnings(granary_vdb)
