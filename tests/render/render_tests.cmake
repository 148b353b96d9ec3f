# Scenes from a store for the renderers, and polylines read back for tubes.
granary_add_test(store_scene_test LABELS unit
    SOURCES render/store_scene_test.cpp
    LIBS granary_store_scene granary_surfaces granary_vtp_reader granary_converters
         granary_pathlines granary_generate granary_test_support)
