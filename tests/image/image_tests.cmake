# Issue 5: colour maps, colour bars, framebuffer comparison and the EXR/PNG image files.
granary_add_test(colormap_test LABELS unit
    SOURCES image/colormap_test.cpp
    LIBS granary_scene)
find_package(OpenEXR 3 CONFIG REQUIRED)
find_package(PNG REQUIRED)
granary_add_test(exr_image_test LABELS unit
    SOURCES image/exr_image_test.cpp support/scratch.cpp
    LIBS granary_image OpenEXR::OpenEXR)
granary_add_test(png_image_test LABELS unit
    SOURCES image/png_image_test.cpp support/scratch.cpp
    LIBS granary_image PNG::PNG)
granary_add_test(framebuffer_compare_test LABELS unit
    SOURCES image/framebuffer_compare_test.cpp
    LIBS granary_scene)
granary_add_test(colorbar_test LABELS unit
    SOURCES image/colorbar_test.cpp
    LIBS granary_scene)
# The compare command, run as a user would.
granary_add_test(compare_command_test LABELS "unit;cli"
    SOURCES image/compare_command_test.cpp support/scratch.cpp support/child_process.cpp
    LIBS granary_image nlohmann_json::nlohmann_json)
add_dependencies(compare_command_test granary)
target_compile_definitions(compare_command_test PRIVATE GRANARY_BINARY="$<TARGET_FILE:granary>")
