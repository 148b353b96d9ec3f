# Converters: EnSight → Granary store (ensight_to_store), and particle identity tracking for runs
# written without IDs (tracking/).
add_subdirectory(tracking)

add_library(granary_converters ensight_to_store.cpp)
target_include_directories(granary_converters PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(granary_converters PRIVATE GRANARY_VERSION="${PROJECT_VERSION}")
target_link_libraries(granary_converters PUBLIC granary_store granary_formats granary_tracking
    PRIVATE TBB::tbb fmt::fmt)
granary_target_warnings(granary_converters)
