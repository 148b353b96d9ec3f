# The particle tracker, checked against generated runs whose true IDs are hidden from it.
granary_add_test(particle_tracker_test LABELS unit
    SOURCES converters/particle_tracker_test.cpp
    LIBS granary_tracking granary_formats granary_generate granary_test_support)
target_compile_definitions(particle_tracker_test PRIVATE
    GRANARY_REAL_RUNS_DIR="${PROJECT_SOURCE_DIR}/../shared/real-runs")

# The optimal linking, checked against an exhaustive search of small problems.
granary_add_test(sparse_assignment_test LABELS unit
    SOURCES converters/sparse_assignment_test.cpp
    LIBS granary_tracking)
