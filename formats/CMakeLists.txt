add_library(granary_formats
    ensight/element_type.cpp
    ensight/record_writer.cpp
    ensight/geometry_writer.cpp
    ensight/variable_writer.cpp
    ensight/case_file_writer.cpp
    ensight/file_bytes.cpp
    ensight/number_field.cpp
    ensight/binary_input.cpp
    ensight/ascii_input.cpp
    ensight/step_cursor.cpp
    ensight/case_file.cpp
    ensight/geometry_keywords.cpp
    ensight/geometry_nodes.cpp
    ensight/geometry_ascii_tokens.cpp
    ensight/geometry_binary_tokens.cpp
    ensight/geometry_grammar.cpp
    ensight/variable_reader.cpp
    ensight/ensight_run.cpp
)
add_library(granary::formats ALIAS granary_formats)
target_include_directories(granary_formats PUBLIC ${PROJECT_SOURCE_DIR})
find_package(FastFloat CONFIG REQUIRED)
target_link_libraries(granary_formats PUBLIC granary_core fmt::fmt PRIVATE FastFloat::fast_float)
granary_target_warnings(granary_formats)

add_subdirectory(store)
add_subdirectory(vtk_xml)
add_subdirectory(image)
add_subdirectory(vdb)
