# The renderer interface (backends/renderer.h) and its backends arrive with issues 5 and 6.
add_subdirectory(opengl)
add_subdirectory(embree)
