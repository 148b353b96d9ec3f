# `granary streamlines` (docs/streamlines.md).
target_sources(granary PRIVATE ${CMAKE_CURRENT_LIST_DIR}/streamlines_command.cpp)
target_link_libraries(granary PRIVATE granary_streamlines granary_vdb)
