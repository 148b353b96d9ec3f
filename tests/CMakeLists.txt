find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# granary_add_test(<name> LABELS <labels...> SOURCES <files...> LIBS <targets...>
#                  [LOADS_MESA])
# Label "unit" marks tests that also run under the asan preset in CI. LOADS_MESA marks tests that
# make OpenGL contexts: under the sanitizers their leak check is off (see below).
function(granary_add_test name)
    cmake_parse_arguments(T "LOADS_MESA" "" "LABELS;SOURCES;LIBS" ${ARGN})
    add_executable(${name} ${T_SOURCES})
    target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main GTest::gmock)
    granary_target_warnings(${name})
    set(environment "")
    if(T_LOADS_MESA AND GRANARY_SANITIZE)
        # LeakSanitizer's exit-time scan of every thread's TLS crashes now and then ("Tracer
        # caught signal 11") in processes that hold Mesa's dlopen'ed driver and its llvmpipe
        # threads (seen once in CI on a passing test). Address and UB checks stay on.
        set(environment ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
    endif()
    gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" ${environment}
        DISCOVERY_TIMEOUT 60)
endfunction()

# Helpers shared by tests: an independent EnSight byte reader and kinematic checks.
add_library(granary_test_support STATIC formats/byte_reader.cpp generate/kinematics_checks.cpp
    support/scratch.cpp support/child_process.cpp)
target_include_directories(granary_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_test_support PUBLIC granary_generate GTest::gtest)
granary_target_warnings(granary_test_support)

granary_add_test(core_test LABELS unit
    SOURCES core/error_test.cpp core/staged_directory_test.cpp core/edit_distance_test.cpp
        core/file_output_test.cpp core/morton_order_test.cpp core/pipeline_failure_test.cpp
    LIBS granary_core glm::glm TBB::tbb)
granary_add_test(ensight_writer_test LABELS unit
    SOURCES formats/ensight_writer_test.cpp
    LIBS granary_formats granary_test_support)
# Readers, checked on our own files and on the real samples in ../shared/ensight-samples
# (tests that need the samples report themselves skipped when the folder is absent).
set(GRANARY_SAMPLES_DIR "${PROJECT_SOURCE_DIR}/../shared/ensight-samples")
granary_add_test(case_file_test LABELS unit
    SOURCES formats/case_file_test.cpp
    LIBS granary_formats granary_test_support)
granary_add_test(geometry_reader_test LABELS unit
    SOURCES formats/geometry_reader_test.cpp
    LIBS granary_formats granary_test_support)
granary_add_test(variable_reader_test LABELS unit
    SOURCES formats/variable_reader_test.cpp
    LIBS granary_formats granary_test_support)
granary_add_test(number_spelling_test LABELS unit
    SOURCES formats/number_spelling_test.cpp
    LIBS granary_formats granary_test_support)
granary_add_test(ensight_run_test LABELS unit
    SOURCES formats/ensight_run_test.cpp
    LIBS granary_formats granary_test_support)
foreach(t case_file_test geometry_reader_test variable_reader_test ensight_run_test)
    target_compile_definitions(${t} PRIVATE GRANARY_SAMPLES_DIR="${GRANARY_SAMPLES_DIR}")
endforeach()

granary_add_test(ribbon_blender_test LABELS unit
    SOURCES generate/ribbon_blender_test.cpp
    LIBS granary_generate granary_test_support)
granary_add_test(conveyor_test LABELS unit
    SOURCES generate/conveyor_test.cpp
    LIBS granary_generate granary_test_support)
granary_add_test(spouted_bed_test LABELS unit
    SOURCES generate/spouted_bed_test.cpp
    LIBS granary_generate granary_test_support)
granary_add_test(rotating_drum_test LABELS unit
    SOURCES generate/rotating_drum_test.cpp
    LIBS granary_generate granary_test_support)
granary_add_test(run_writer_test LABELS unit
    SOURCES generate/run_writer_test.cpp
    LIBS granary_generate granary_test_support)
granary_add_test(rigid_rotation_test LABELS unit
    SOURCES generate/rigid_rotation_test.cpp generate/written_run.cpp
    LIBS granary_generate granary_formats granary_test_support)
granary_add_test(simple_shear_test LABELS unit
    SOURCES generate/simple_shear_test.cpp generate/written_run.cpp
    LIBS granary_generate granary_formats granary_test_support)

# VTK's own EnSight reader as the independent truth for what we write.
option(GRANARY_BUILD_VTK_TESTS "Build the tests that read our files with VTK" ON)
if(GRANARY_BUILD_VTK_TESTS)
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel CommonExecutionModel IOEnSight)
granary_add_test(vtk_reads_generated_test LABELS vtk
    SOURCES generate/vtk_reads_generated_test.cpp
    LIBS granary_generate granary_test_support VTK::CommonCore VTK::CommonDataModel VTK::IOEnSight)
vtk_module_autoinit(TARGETS vtk_reads_generated_test MODULES ${VTK_LIBRARIES})
granary_add_test(vtk_compare_test LABELS vtk
    SOURCES formats/vtk_compare_test.cpp
    LIBS granary_formats granary_generate VTK::CommonCore VTK::CommonDataModel VTK::IOEnSight)
target_compile_definitions(vtk_compare_test PRIVATE GRANARY_SAMPLES_DIR="${GRANARY_SAMPLES_DIR}")
vtk_module_autoinit(TARGETS vtk_compare_test MODULES ${VTK_LIBRARIES})
endif()

# The real binary, run as a user would.
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/cli_test.sh
    $<TARGET_FILE:granary> ${CMAKE_CURRENT_BINARY_DIR}/cli-work
    ${PROJECT_SOURCE_DIR}/schemas/store-manifest.schema.json)
set_tests_properties(cli PROPERTIES LABELS "unit;cli" TIMEOUT 300)

# Tests of separate components, each registered from its own file.
include(converters/tracking_tests.cmake OPTIONAL)
include(converters/particle_part_tests.cmake)
include(formats/vtk_xml_tests.cmake OPTIONAL)
include(store/store_tests.cmake)
include(store/crash_tests.cmake OPTIONAL)
include(filters/pathline_tests.cmake)
include(tools/cli_tests.cmake)

# Issue 5: images, colour maps, comparison (tests/image) and the backends (tests/backends).
include(image/image_tests.cmake)
include(backends/backend_tests.cmake)
include(render/render_tests.cmake)
include(continuum/coarse_grain_tests.cmake OPTIONAL)
include(continuum/geometry_tests.cmake OPTIONAL)
include(continuum/streamlines_tests.cmake OPTIONAL)
include(continuum/fluid_tests.cmake OPTIONAL)
