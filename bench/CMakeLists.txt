find_package(benchmark CONFIG REQUIRED)
add_executable(granary_bench generate_bench.cpp)
target_link_libraries(granary_bench PRIVATE granary_generate benchmark::benchmark)
granary_target_warnings(granary_bench)

find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOEnSight)
add_executable(ensight_read_bench ensight_read_bench.cpp)
target_link_libraries(ensight_read_bench PRIVATE granary_formats benchmark::benchmark
    VTK::CommonCore VTK::CommonDataModel VTK::IOEnSight)
vtk_module_autoinit(TARGETS ensight_read_bench MODULES ${VTK_LIBRARIES})
granary_target_warnings(ensight_read_bench)

add_executable(store_bench store_bench.cpp)
target_link_libraries(store_bench PRIVATE granary_converters granary_store granary_generate
    benchmark::benchmark)
granary_target_warnings(store_bench)

find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel CommonExecutionModel
    FiltersGeneral IOEnSight)
add_executable(pathlines_vtk_bench pathlines_vtk_bench.cpp)
target_link_libraries(pathlines_vtk_bench PRIVATE granary_converters granary_store
    granary_pathlines granary_generate VTK::CommonCore VTK::CommonDataModel
    VTK::CommonExecutionModel VTK::FiltersGeneral VTK::IOEnSight)
vtk_module_autoinit(TARGETS pathlines_vtk_bench MODULES ${VTK_LIBRARIES})
add_dependencies(pathlines_vtk_bench granary)  # it times the CLI too
granary_target_warnings(pathlines_vtk_bench)

if(TARGET granary_embree)
    find_package(embree 3.13 CONFIG REQUIRED)
    add_executable(render_bench render_bench.cpp)
    target_link_libraries(render_bench PRIVATE granary_embree granary_scene embree TBB::tbb)
    granary_target_warnings(render_bench)
endif()

# VTK's own sphere impostors (vtkPointGaussianMapper, vtkOpenGLSphereMapper) on the particles,
# camera and size of the OpenGL backend: the baseline opengl_bench divides by. Debian's VTK 9.1
# renders through GLX only, so this needs an X display (xvfb-run); X11 is asked directly so that
# a missing display is an error, not VTK's abort.
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel RenderingCore
    RenderingOpenGL2)
find_package(X11 REQUIRED)
add_library(granary_vtk_baseline STATIC vtk_sphere_baseline.cpp)
target_include_directories(granary_vtk_baseline PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_vtk_baseline PUBLIC granary_scene glm::glm
    PRIVATE VTK::CommonCore VTK::CommonDataModel VTK::RenderingCore VTK::RenderingOpenGL2
    X11::X11)
vtk_module_autoinit(TARGETS granary_vtk_baseline MODULES ${VTK_LIBRARIES})
granary_target_warnings(granary_vtk_baseline)

add_executable(vtk_sphere_baseline vtk_sphere_baseline_main.cpp)
target_link_libraries(vtk_sphere_baseline PRIVATE granary_vtk_baseline granary_scene
    granary_image VTK::RenderingCore VTK::RenderingOpenGL2)
vtk_module_autoinit(TARGETS vtk_sphere_baseline MODULES ${VTK_LIBRARIES})
granary_target_warnings(vtk_sphere_baseline)

# The OpenGL backend's frames per second per mode, with VTK's impostors in the same run.
if(TARGET granary_opengl)
    add_executable(opengl_bench opengl_bench.cpp)
    target_link_libraries(opengl_bench PRIVATE granary_opengl granary_backends granary_scene
        granary_vtk_baseline fmt::fmt)
    vtk_module_autoinit(TARGETS opengl_bench MODULES ${VTK_LIBRARIES})
    granary_target_warnings(opengl_bench)
endif()

# The share of true particle links --ids track recovers on a run with known IDs
# (tracking_vs_interval.sh runs it over frame intervals).
add_executable(tracking_recovery_bench tracking_recovery_bench.cpp)
target_link_libraries(tracking_recovery_bench PRIVATE granary_converters)
granary_target_warnings(tracking_recovery_bench)

# granary convert (a fresh process) against VTK's reader and our own reading the same files, and
# the store's size against them (default, --compact, --no-predict), lossless.
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOEnSight)
add_executable(convert_bench convert_bench.cpp)
target_include_directories(convert_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(convert_bench PRIVATE GRANARY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(convert_bench PRIVATE granary_store granary_formats fmt::fmt
    VTK::CommonCore VTK::CommonDataModel VTK::IOEnSight)
vtk_module_autoinit(TARGETS convert_bench MODULES ${VTK_LIBRARIES})
add_dependencies(convert_bench granary)
granary_target_warnings(convert_bench)

# Streamlines of a rotation field: `granary streamlines` (a fresh process) and trace_streamlines
# against vtkStreamTracer on the same field as a dense vtkImageData, with both lines' closure.
find_package(TBB 2021 CONFIG REQUIRED COMPONENTS tbb)
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel FiltersFlowPaths IOXML)
add_executable(streamlines_vtk_bench streamlines_vtk_bench.cpp
    ${PROJECT_SOURCE_DIR}/tests/continuum/streamline_fields.cpp)
target_include_directories(streamlines_vtk_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(streamlines_vtk_bench PRIVATE granary_streamlines granary_vdb
    granary_voxel_grid TBB::tbb VTK::CommonCore VTK::CommonDataModel VTK::FiltersFlowPaths
    VTK::IOXML)
vtk_module_autoinit(TARGETS streamlines_vtk_bench MODULES VTK::CommonCore VTK::CommonDataModel
    VTK::FiltersFlowPaths VTK::IOXML)
add_dependencies(streamlines_vtk_bench granary)  # it times the CLI too
granary_target_warnings(streamlines_vtk_bench)

# granary grid (a fresh process) against VTK's vtkPointInterpolator with a Gaussian kernel and
# OpenVDB's trilinear point rasterisation of the same particles, its CPU time, --time-window and
# peak RSS over steps. OpenVDB only in grid_openvdb_baseline.cpp.
include(GranaryOpenVDB)
granary_find_openvdb()
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel FiltersPoints)
add_library(granary_grid_openvdb_baseline STATIC grid_openvdb_baseline.cpp)
target_include_directories(granary_grid_openvdb_baseline PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_grid_openvdb_baseline PRIVATE OpenVDB::openvdb)
granary_target_warnings(granary_grid_openvdb_baseline)
add_executable(grid_bench grid_bench.cpp grid_particles.cpp grid_breakdown.cpp
    grid_vtk_baseline.cpp)
target_include_directories(grid_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(grid_bench PRIVATE granary_grid_openvdb_baseline granary_cg_store
    granary_vdb granary_store TBB::tbb fmt::fmt
    nlohmann_json::nlohmann_json VTK::CommonCore VTK::CommonDataModel VTK::FiltersPoints)
vtk_module_autoinit(TARGETS grid_bench MODULES ${VTK_LIBRARIES})
add_executable(grid_rss_launcher grid_rss_launcher.cpp)
granary_target_warnings(grid_rss_launcher)
add_dependencies(grid_bench granary grid_rss_launcher)  # it times the CLI through the launcher
granary_target_warnings(grid_bench)
