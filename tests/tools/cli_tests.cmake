# `granary pathlines` run as a user would: its CSV, and its VTP read by VTK's own XML reader, held
# to the generator's analytic truth (step labels, times, positions and attributes per particle).
if(GRANARY_BUILD_VTK_TESTS)
    find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
    granary_add_test(pathlines_cli_test LABELS "vtk;cli"
        SOURCES tools/pathlines_cli_test.cpp
        LIBS granary_generate granary_test_support VTK::CommonCore VTK::CommonDataModel
             VTK::IOXML)
    vtk_module_autoinit(TARGETS pathlines_cli_test MODULES VTK::CommonCore VTK::CommonDataModel
        VTK::IOXML)
    target_compile_definitions(pathlines_cli_test PRIVATE GRANARY_CLI="$<TARGET_FILE:granary>")
    add_dependencies(pathlines_cli_test granary)
endif()

# `granary convert` / `info` on runs whose particles are a part of points.
granary_add_test(convert_particles_cli_test LABELS "unit;cli"
    SOURCES tools/convert_particles_cli_test.cpp
    LIBS granary_formats granary_test_support nlohmann_json::nlohmann_json)
target_compile_definitions(convert_particles_cli_test PRIVATE GRANARY_CLI="$<TARGET_FILE:granary>"
    GRANARY_SCHEMA="${PROJECT_SOURCE_DIR}/schemas/store-manifest.schema.json")
add_dependencies(convert_particles_cli_test granary)
