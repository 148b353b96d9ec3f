# Filters over a store: pathlines (more with later issues).
add_library(granary_pathlines pathlines/pathlines.cpp pathlines/csv_sink.cpp)
target_include_directories(granary_pathlines PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_pathlines PUBLIC granary_store PRIVATE fmt::fmt)
granary_target_warnings(granary_pathlines)
