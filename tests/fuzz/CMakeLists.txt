# libFuzzer targets for the EnSight parsers; built only with clang (the `fuzz` preset).
foreach(target case_file_fuzzer geometry_fuzzer variable_fuzzer)
    add_executable(${target} ${target}.cpp)
    target_link_libraries(${target} PRIVATE granary_formats)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
# The store's parsers: manifest.json, and chunk files (header, directory, blocks, then read as a
# one-chunk store).
foreach(target store_manifest_fuzzer store_chunk_fuzzer)
    add_executable(${target} ${target}.cpp)
    target_link_libraries(${target} PRIVATE granary_store)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    granary_target_warnings(${target})
endforeach()
