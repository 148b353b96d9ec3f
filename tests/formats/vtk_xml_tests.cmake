# The VTK XML writers: structure and errors without VTK, then VTK's own XML readers as the
# independent truth for every value written.
granary_add_test(vtk_xml_test LABELS unit
    SOURCES formats/vtk_xml_test.cpp
    LIBS granary_vtk_xml granary_test_support)
if(GRANARY_BUILD_VTK_TESTS)
    find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML IOXMLParser)
    granary_add_test(vtk_xml_vtk_test LABELS vtk
        SOURCES formats/vtk_xml_vtk_test.cpp
        LIBS granary_vtk_xml granary_test_support VTK::CommonCore VTK::CommonDataModel
             VTK::IOXML VTK::IOXMLParser)
    vtk_module_autoinit(TARGETS vtk_xml_vtk_test MODULES VTK::CommonCore VTK::CommonDataModel
        VTK::IOXML VTK::IOXMLParser)
endif()

# GCC 12 reports a false maybe-uninitialized inside <regex> (std::function in the NFA states)
# when the test is built with -O2 and ASan; the warning is in the standard library, not ours.
set_source_files_properties(formats/vtk_xml_test.cpp PROPERTIES COMPILE_OPTIONS
    -Wno-maybe-uninitialized)
