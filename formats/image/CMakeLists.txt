# granary_image: framebuffers as OpenEXR files (every channel, lossless) and PNG pictures.
find_package(Imath CONFIG REQUIRED)
find_package(OpenEXR 3 CONFIG REQUIRED)
find_package(PNG REQUIRED)

add_library(granary_image
    image_file.cpp
    exr_image.cpp
    png_image.cpp
)
add_library(granary::image ALIAS granary_image)
target_include_directories(granary_image PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(granary_image PUBLIC granary_scene granary_core
    PRIVATE OpenEXR::OpenEXR Imath::Imath PNG::PNG fmt::fmt)
granary_target_warnings(granary_image)
