# OpenGL impostor backend (issue 6): headless EGL contexts (Mesa's surfaceless platform without a
# GPU, the vendor's EGL device on one), sphere impostors in three modes, meshes, tubes, sorted
# transparency and an ID pass. libepoxy loads the GL and EGL functions.
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY QUIET IMPORTED_TARGET epoxy)
pkg_check_modules(EGL QUIET IMPORTED_TARGET egl)
if(NOT EPOXY_FOUND OR NOT EGL_FOUND)
    message(STATUS "libepoxy or EGL not found: the opengl backend is compiled out")
    return()
endif()

# The shaders, embedded at build time (cmake/embed_shaders.cmake).
file(GLOB granary_shader_files CONFIGURE_DEPENDS
    ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*.glsl ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*.vert
    ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*.frag ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*.comp)
set(granary_shader_cpp ${CMAKE_CURRENT_BINARY_DIR}/shader_sources.cpp)
add_custom_command(
    OUTPUT ${granary_shader_cpp}
    COMMAND ${CMAKE_COMMAND} -DSHADER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/shaders
            -DOUTPUT=${granary_shader_cpp} -P ${PROJECT_SOURCE_DIR}/cmake/embed_shaders.cmake
    DEPENDS ${granary_shader_files} ${PROJECT_SOURCE_DIR}/cmake/embed_shaders.cmake
    COMMENT "Embedding the OpenGL shaders")

add_library(granary_opengl
    egl_context.cpp
    gl_program.cpp
    particle_buffers.cpp
    opengl_renderer.cpp
    ${granary_shader_cpp}
)
target_link_libraries(granary_opengl PUBLIC granary_scene PRIVATE PkgConfig::EPOXY PkgConfig::EGL
    TBB::tbb fmt::fmt)
granary_target_warnings(granary_opengl)
