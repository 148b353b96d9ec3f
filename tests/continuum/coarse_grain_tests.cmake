# Coarse-graining against brute force, conservation and analytic kinematics.
granary_add_test(coarse_grain_test LABELS unit
    SOURCES continuum/coarse_grain_test.cpp continuum/cg_kinematics_test.cpp
    LIBS granary_coarse_grain granary_generate)
