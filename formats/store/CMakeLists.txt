find_package(zstd CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
add_library(granary_store
    block_codec.cpp
    chunk_file.cpp
    chunk_builder.cpp
    chunk_rows.cpp
    block_jobs.cpp
    brick_columns.cpp
    predicted_codec.cpp
    manifest.cpp
    store_writer.cpp
    store_reader.cpp
    store_verify.cpp
    track_frames.cpp
)
target_include_directories(granary_store PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_store PUBLIC granary_core TBB::tbb
    PRIVATE fmt::fmt nlohmann_json::nlohmann_json zstd::libzstd_shared PkgConfig::XXHASH PkgConfig::LZ4)
granary_target_warnings(granary_store)
# Predictions must round identically wherever the store is read: no fused multiply-add.
set_source_files_properties(predicted_codec.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
