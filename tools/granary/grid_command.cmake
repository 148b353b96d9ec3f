# granary grid: coarse-grained fields as .vdb files.
target_sources(granary PRIVATE ${CMAKE_CURRENT_LIST_DIR}/grid_command.cpp)
target_link_libraries(granary PRIVATE granary_grid_files)
