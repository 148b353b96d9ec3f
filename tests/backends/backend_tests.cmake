# Issue 5: the scene, camera and camera files, the backend table, and the Embree backend.
granary_add_test(render_scene_test LABELS unit
    SOURCES backends/scene_test.cpp backends/camera_test.cpp support/scratch.cpp
    LIBS granary_scene)
target_compile_definitions(render_scene_test PRIVATE
    GRANARY_CAMERA_SCHEMA="${PROJECT_SOURCE_DIR}/schemas/camera.schema.json")
granary_add_test(backend_registry_test LABELS unit
    SOURCES backends/registry_test.cpp
    LIBS granary_backends)
if(TARGET granary_embree)
    granary_add_test(embree_renderer_test LABELS unit
        SOURCES backends/embree_renderer_test.cpp
        LIBS granary_embree TBB::tbb)
endif()
# Issue 6: the OpenGL backend against analytic coverage, depth, IDs and shading; chunked uploads;
# several contexts in one process. Skipped at run time where no OpenGL 4.5 context can be made.
if(TARGET granary_opengl)
    granary_add_test(opengl_renderer_test LABELS unit LOADS_MESA
        SOURCES backends/opengl_renderer_test.cpp
        LIBS granary_opengl granary_backends)
endif()
