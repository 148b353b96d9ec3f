# Particle tracking between steps: persistent IDs for runs whose files carry none.
add_library(granary_tracking STATIC particle_tracker.cpp candidate_search.cpp jump_candidates.cpp
    sparse_assignment.cpp link_regret.cpp link_recovery.cpp step_checks.cpp)
add_library(granary::tracking ALIAS granary_tracking)
target_include_directories(granary_tracking PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_tracking PUBLIC granary_core PRIVATE TBB::tbb glm::glm fmt::fmt)
granary_target_warnings(granary_tracking)
