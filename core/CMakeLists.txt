add_library(granary_core
    error.cpp
    log.cpp
    progress.cpp
    atomic_directory.cpp
    staged_file.cpp
    edit_distance.cpp
)
add_library(granary::core ALIAS granary_core)
target_include_directories(granary_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_core PUBLIC fmt::fmt PRIVATE spdlog::spdlog)
granary_target_warnings(granary_core)
