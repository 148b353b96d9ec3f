# The derived geometry of continuum grids: slices, contour lines, iso-surfaces
# (docs/continuum-geometry.md), checked against analytic fields.
granary_add_test(grid_slice_test LABELS unit
    SOURCES continuum/grid_slice_test.cpp
    LIBS granary_continuum_geometry granary_voxel_grid granary_core)
granary_add_test(isosurface_test LABELS unit
    SOURCES continuum/isosurface_test.cpp
    LIBS granary_continuum_geometry granary_coarse_grain granary_voxel_grid granary_core)

# `granary isosurface` as a user runs it; its .vtp read by VTK from /usr/bin/python3.
granary_add_test(isosurface_cli_test LABELS "unit;cli"
    SOURCES continuum/isosurface_cli_test.cpp
    LIBS granary_continuum_geometry granary_vdb granary_voxel_grid granary_test_support
         nlohmann_json::nlohmann_json fmt::fmt)
target_compile_definitions(isosurface_cli_test PRIVATE GRANARY_CLI="$<TARGET_FILE:granary>"
    GRANARY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(isosurface_cli_test granary)
