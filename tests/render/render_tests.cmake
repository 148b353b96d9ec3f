# Scenes from a store for the renderers, and polylines read back for tubes.
granary_add_test(store_scene_test LABELS unit
    SOURCES render/store_scene_test.cpp
    LIBS granary_store_scene granary_surfaces granary_vtp_reader granary_converters
         granary_pathlines granary_generate granary_test_support)
# Issue 6: the scenes and measures that hold the OpenGL backend to the Embree reference
# (backend_agreement_test skips, naming why, while the opengl backend is absent).
if(TARGET granary_embree)
    granary_add_test(agreement_scenes_test LABELS unit
        SOURCES render/agreement_scenes_test.cpp render/agreement_scenes.cpp
        LIBS granary_backends granary_generate granary_image granary_test_support)
    granary_add_test(backend_agreement_test LABELS unit LOADS_MESA
        SOURCES render/backend_agreement_test.cpp render/agreement_scenes.cpp
            render/agreement_overlay_scene.cpp
        LIBS granary_backends granary_generate granary_image granary_test_support)
endif()
# `granary render` with continuum overlays (--grid --slice --contours --isosurface
# --streamlines) on a .vdb of analytic fields, both backends.
granary_add_test(render_overlay_cli_test LABELS "cli;unit" LOADS_MESA
    SOURCES render/render_overlay_cli_test.cpp
    LIBS granary_vdb granary_voxel_grid granary_image granary_scene granary_test_support fmt::fmt
        nlohmann_json::nlohmann_json)
target_compile_definitions(render_overlay_cli_test PRIVATE GRANARY_CLI="$<TARGET_FILE:granary>")
add_dependencies(render_overlay_cli_test granary)
