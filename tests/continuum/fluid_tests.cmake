# The fluid overlay (filters/continuum/fluid_resample.h): single cells against closed-form
# truths, and the spouted bed's CFD mesh through a store against its analytic gas velocity.
granary_add_test(fluid_resample_test LABELS unit
    SOURCES continuum/fluid_resample_test.cpp
    LIBS granary_fluid_resample granary_converters granary_generate granary_test_support
        granary_store fmt::fmt)
