# Runs whose particles are a geometry part of points (as vtkEnSightWriter writes them): our own
# writer's runs in every dialect and encoding, a run VTK itself writes (from Python), and the
# real LIGGGHTS run in ../shared/real-runs.
granary_add_test(particle_part_test LABELS unit
    SOURCES converters/particle_part_test.cpp
    LIBS granary_converters granary_pathlines granary_formats granary_test_support)
granary_add_test(vtk_particle_part_test LABELS unit
    SOURCES converters/vtk_particle_part_test.cpp
    LIBS granary_converters granary_pathlines granary_formats granary_test_support)
target_compile_definitions(vtk_particle_part_test PRIVATE
    GRANARY_VTK_WRITER_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/converters/write_vtk_ensight.py"
    GRANARY_REAL_RUNS_DIR="${PROJECT_SOURCE_DIR}/../shared/real-runs")
# A random walk written by an independent numpy script (bench/random_walk_ensight.py), checked
# against VTK's reader and converted in every coding of the store (issue 14).
granary_add_test(random_walk_test LABELS vtk
    SOURCES converters/random_walk_test.cpp
    LIBS granary_converters granary_store granary_formats granary_test_support)
target_compile_definitions(random_walk_test PRIVATE GRANARY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
