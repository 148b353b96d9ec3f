# Embree reference backend (issue 5): exact ray-traced spheres, meshes and tubes.
find_package(embree 3.13 CONFIG QUIET)
if(NOT embree_FOUND)
    message(STATUS "Embree not found: the embree backend is compiled out")
    return()
endif()
# embree_scene: geometry and filters; embree_trace: one ray; embree_renderer: the image loop.
add_library(granary_embree
    embree_device.cpp
    embree_scene.cpp
    embree_trace.cpp
    embree_renderer.cpp
)
target_link_libraries(granary_embree PUBLIC granary_scene PRIVATE embree TBB::tbb)
granary_target_warnings(granary_embree)
