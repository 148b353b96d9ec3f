# The derived geometry of continuum grids: slices, contour lines, iso-surfaces
# (docs/continuum-geometry.md), checked against analytic fields.
granary_add_test(grid_slice_test LABELS unit
    SOURCES continuum/grid_slice_test.cpp
    LIBS granary_continuum_geometry granary_voxel_grid granary_core)
granary_add_test(isosurface_test LABELS unit
    SOURCES continuum/isosurface_test.cpp
    LIBS granary_continuum_geometry granary_voxel_grid granary_core)
