# Streamlines (docs/streamlines.md) against analytic fields built as voxel grids in the tests;
# their .vtp read back by VTK through /usr/bin/python3 (streamlines_vtk_check.py).
granary_add_test(streamlines_test LABELS "unit;vtk"
    SOURCES continuum/streamlines_test.cpp continuum/streamline_fields.cpp
    LIBS granary_streamlines granary_voxel_grid granary_test_support granary_core fmt::fmt)
target_compile_definitions(streamlines_test PRIVATE GRANARY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
