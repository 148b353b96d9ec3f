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
granary_target_warnings(pathlines_vtk_bench)

if(TARGET granary_embree)
    find_package(embree 3.13 CONFIG REQUIRED)
    add_executable(render_bench render_bench.cpp)
    target_link_libraries(render_bench PRIVATE granary_embree granary_render embree TBB::tbb)
    granary_target_warnings(render_bench)
endif()
