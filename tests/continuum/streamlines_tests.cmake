# Streamlines (docs/streamlines.md) against analytic fields built as voxel grids in the tests;
# their .vtp read back by VTK through /usr/bin/python3 (streamlines_vtk_check.py).
granary_add_test(streamlines_test LABELS "unit;vtk"
    SOURCES continuum/streamlines_test.cpp continuum/streamline_fields.cpp
    LIBS granary_streamlines granary_voxel_grid granary_test_support granary_core fmt::fmt)
target_compile_definitions(streamlines_test PRIVATE GRANARY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# `granary streamlines` as a user runs it, on a .vdb written by write_vdb.
granary_add_test(streamlines_cli_test LABELS "vtk;cli"
    SOURCES continuum/streamlines_cli_test.cpp continuum/streamline_fields.cpp
    LIBS granary_vdb granary_voxel_grid granary_test_support fmt::fmt nlohmann_json::nlohmann_json)
target_compile_definitions(streamlines_cli_test PRIVATE GRANARY_CLI="$<TARGET_FILE:granary>"
    GRANARY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(streamlines_cli_test granary)
