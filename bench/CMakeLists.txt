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
