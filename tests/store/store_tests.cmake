granary_add_test(store_format_test LABELS unit
    SOURCES store/store_format_test.cpp
    LIBS granary_store granary_test_support)
