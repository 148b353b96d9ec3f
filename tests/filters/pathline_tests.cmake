# The pathline files (VTP and CSV) against a store of known samples: VTK's own XML reader reads
# the VTP, the CSV is parsed back, every value compared bit for bit.
if(GRANARY_BUILD_VTK_TESTS)
    find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
    granary_add_test(pathline_files_test LABELS vtk
        SOURCES filters/pathline_files_test.cpp
        LIBS granary_pathlines granary_test_support VTK::CommonCore VTK::CommonDataModel
             VTK::IOXML)
    vtk_module_autoinit(TARGETS pathline_files_test MODULES VTK::CommonCore VTK::CommonDataModel
        VTK::IOXML)
endif()
