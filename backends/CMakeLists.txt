# granary_render: the scene, camera, colour maps and framebuffer every backend shares.
add_library(granary_render
    scene.cpp
    camera.cpp
    camera_file.cpp
    colormap.cpp
    colormap_tables.cpp
    colorbar.cpp
    framebuffer_compare.cpp
)
target_include_directories(granary_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_render PUBLIC granary_core glm::glm PRIVATE nlohmann_json::nlohmann_json)
granary_target_warnings(granary_render)

add_subdirectory(embree)
add_subdirectory(opengl)

# granary_backends: the table of backends by name; links whichever were compiled in.
add_library(granary_backends registry.cpp)
target_link_libraries(granary_backends PUBLIC granary_render)
if(TARGET granary_embree)
    target_link_libraries(granary_backends PRIVATE granary_embree)
    target_compile_definitions(granary_backends PRIVATE GRANARY_HAVE_EMBREE=1)
endif()
if(TARGET granary_opengl)
    target_link_libraries(granary_backends PRIVATE granary_opengl)
    target_compile_definitions(granary_backends PRIVATE GRANARY_HAVE_OPENGL=1)
endif()
granary_target_warnings(granary_backends)
