# granary_scene: the scene, camera, colour maps and framebuffer that every backend renders and
# every image writer reads (scene/README.md). No renderer lives here.
add_library(granary_scene
    scene.cpp
    camera.cpp
    camera_file.cpp
    colormap.cpp
    colormap_tables.cpp
    colorbar.cpp
    framebuffer_compare.cpp
)
target_include_directories(granary_scene PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_scene PUBLIC granary_core glm::glm PRIVATE nlohmann_json::nlohmann_json)
granary_target_warnings(granary_scene)
