# The fluid overlay (filters/continuum/fluid_resample.h): a store's fluid part (volume cells with
# node or element variables) resampled onto sparse voxel grids, plain C++ and TBB (no OpenVDB).
add_library(granary_fluid_resample STATIC ${CMAKE_CURRENT_LIST_DIR}/fluid_resample.cpp)
target_include_directories(granary_fluid_resample PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_fluid_resample PUBLIC granary_voxel_grid granary_store
    PRIVATE fmt::fmt TBB::tbb granary_core)
granary_target_warnings(granary_fluid_resample)
