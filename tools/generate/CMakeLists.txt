# The analytic sample cases and the glue that writes them as EnSight runs.
add_library(granary_generate
    dem_case.cpp
    mesh_builder.cpp
    ribbon_blender.cpp
    conveyor.cpp
    spouted_bed.cpp
    dem_neighbours.cpp
    soft_sphere_dem.cpp
    drum_fill.cpp
    rotating_drum.cpp
    random_packing.cpp
    rigid_rotation.cpp
    simple_shear.cpp
    case_registry.cpp
    run_writer.cpp
)
add_library(granary::generate ALIAS granary_generate)
target_include_directories(granary_generate PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_generate PUBLIC granary_core granary_formats glm::glm PRIVATE TBB::tbb)
granary_target_warnings(granary_generate)
