# Crash safety (the real binary, killed at random moments) and corruption handling of the store.
# The crash test runs `granary` dozens of times: label "store", too slow for the ASan run.
granary_add_test(store_crash_test LABELS store
    SOURCES store/crash_test.cpp
    LIBS granary_store granary_test_support)
target_compile_definitions(store_crash_test PRIVATE GRANARY_CLI="$<TARGET_FILE:granary>")
add_dependencies(store_crash_test granary)
granary_add_test(store_corruption_test LABELS unit
    SOURCES store/corruption_test.cpp
    LIBS granary_converters granary_store granary_formats granary_generate granary_test_support
        nlohmann_json::nlohmann_json)
# Writers of one store take turns (the lock file), through the real binary.
granary_add_test(store_append_lock_test LABELS store
    SOURCES store/append_lock_test.cpp
    LIBS granary_store granary_test_support)
target_compile_definitions(store_append_lock_test PRIVATE GRANARY_CLI="$<TARGET_FILE:granary>")
add_dependencies(store_append_lock_test granary)
