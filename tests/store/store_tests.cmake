granary_add_test(store_format_test LABELS unit
    SOURCES store/store_format_test.cpp
    LIBS granary_store granary_test_support)
granary_add_test(predicted_test LABELS unit
    SOURCES store/predicted_test.cpp
    LIBS granary_store granary_test_support fmt::fmt)
granary_add_test(convert_test LABELS unit
    SOURCES converters/convert_test.cpp
    LIBS granary_converters granary_pathlines granary_generate granary_test_support)
granary_add_test(tracks_test LABELS unit
    SOURCES store/tracks_test.cpp
    LIBS granary_converters granary_formats granary_generate granary_test_support)
