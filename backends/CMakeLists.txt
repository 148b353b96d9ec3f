# The renderers of scene/ (backends/README.md): each backend in its own folder.
add_subdirectory(embree)
add_subdirectory(opengl)

# granary_backends: the table of backends by name; links whichever were compiled in.
add_library(granary_backends registry.cpp)
target_link_libraries(granary_backends PUBLIC granary_scene)
if(TARGET granary_embree)
    target_link_libraries(granary_backends PRIVATE granary_embree)
    target_compile_definitions(granary_backends PRIVATE GRANARY_HAVE_EMBREE=1)
endif()
if(TARGET granary_opengl)
    target_link_libraries(granary_backends PRIVATE granary_opengl)
    target_compile_definitions(granary_backends PRIVATE GRANARY_HAVE_OPENGL=1)
endif()
granary_target_warnings(granary_backends)
