# Converters: EnSight → Granary store (ensight_to_store: the particles from measured data or a
# part of points, particle_part; their IDs, id_source and attribute_roles; the steps,
# step_reader), and particle identity tracking for runs written without IDs (tracking/).
add_subdirectory(tracking)

# What a variable means from its name: small, shared with the filters that find radii.
add_library(granary_attribute_roles attribute_roles.cpp)
target_include_directories(granary_attribute_roles PUBLIC ${PROJECT_SOURCE_DIR})
granary_target_warnings(granary_attribute_roles)

add_library(granary_converters ensight_to_store.cpp step_reader.cpp particle_part.cpp
    id_source.cpp)
target_include_directories(granary_converters PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(granary_converters PRIVATE GRANARY_VERSION="${PROJECT_VERSION}")
target_link_libraries(granary_converters PUBLIC granary_store granary_formats granary_tracking
    granary_attribute_roles PRIVATE TBB::tbb fmt::fmt)
granary_target_warnings(granary_converters)
