add_library(granary_core
    error.cpp
    log.cpp
    progress.cpp
    durable_io.cpp
    staged_file.cpp
    staged_directory.cpp
    staging_registry.cpp
    stale_staging.cpp
    file_lock.cpp
    edit_distance.cpp
    morton_order.cpp
    huge_pages.cpp
    pipeline_failure.cpp
)
add_library(granary::core ALIAS granary_core)
target_include_directories(granary_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_core PUBLIC fmt::fmt PRIVATE spdlog::spdlog TBB::tbb)
granary_target_warnings(granary_core)
