add_library(granary_formats
    ensight/element_type.cpp
    ensight/record_writer.cpp
    ensight/geometry_writer.cpp
    ensight/variable_writer.cpp
    ensight/case_file_writer.cpp
)
add_library(granary::formats ALIAS granary_formats)
target_include_directories(granary_formats PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_formats PUBLIC granary_core fmt::fmt)
granary_target_warnings(granary_formats)
