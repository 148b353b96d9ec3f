add_executable(granary
    main.cpp
    command_table.cpp
    generate_command.cpp
    demo_command.cpp
    info_command.cpp
    store_info.cpp
    tracking_summary.cpp
    convert_command.cpp
    verify_command.cpp
    pathlines_command.cpp
    export_command.cpp
    cli_values.cpp
    compare_command.cpp
    compare_report.cpp
    render_command.cpp
)
target_link_libraries(granary PRIVATE granary_generate granary_converters granary_store granary_pathlines granary_surfaces granary_vtk_xml granary_image granary_scene granary_backends granary_store_scene granary_store_view granary_continuum_overlay granary_vtp_reader granary_core CLI11::CLI11 nlohmann_json::nlohmann_json)
granary_target_warnings(granary)

# Continuum commands, each with its own file of sources and libraries.
include(${CMAKE_CURRENT_LIST_DIR}/grid_command.cmake OPTIONAL)
include(${CMAKE_CURRENT_LIST_DIR}/isosurface_command.cmake OPTIONAL)
include(${CMAKE_CURRENT_LIST_DIR}/streamlines_command.cmake OPTIONAL)
