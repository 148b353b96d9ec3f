# Coarse-graining against brute force, conservation and analytic kinematics.
granary_add_test(coarse_grain_test LABELS unit
    SOURCES continuum/coarse_grain_test.cpp continuum/cg_kinematics_test.cpp
    LIBS granary_coarse_grain granary_generate)

# `granary grid` as a user runs it; its .vdb read by pyopenvdb and checked with numpy.
granary_add_test(grid_cli_test LABELS "unit;cli"
    SOURCES continuum/grid_cli_test.cpp
    LIBS granary_vdb granary_voxel_grid granary_generate granary_test_support
         nlohmann_json::nlohmann_json fmt::fmt)
target_compile_definitions(grid_cli_test PRIVATE GRANARY_CLI="$<TARGET_FILE:granary>"
    GRANARY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GRANARY_REAL_RUNS_DIR="${PROJECT_SOURCE_DIR}/../shared/real-runs")
add_dependencies(grid_cli_test granary)

# The voxel grid type every continuum piece shares.
granary_add_test(voxel_grid_test LABELS unit
    SOURCES formats/voxel_grid_test.cpp
    LIBS granary_voxel_grid granary_core)

# .vdb files: pyopenvdb's read by ours, ours round-trip.
granary_add_test(vdb_file_test LABELS unit
    SOURCES formats/vdb_file_test.cpp
    LIBS granary_vdb granary_voxel_grid granary_test_support fmt::fmt)
target_compile_definitions(vdb_file_test PRIVATE GRANARY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
