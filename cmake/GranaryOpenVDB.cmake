# OpenVDB 10 through Debian's FindOpenVDB module. Its folder also holds its own FindTBB and
# FindOpenEXR: it goes on the module path only here, after the CONFIG finds of those, or they
# shadow the real configs (../shared/build-notes.md). Call from each folder whose targets link
# OpenVDB::openvdb (imported targets are folder-scoped). A function, not a macro: the module
# sets BUILD_SHARED_LIBS ON, which must not leak into the caller (it would make every later
# library of the folder shared).
function(granary_find_openvdb)
    find_package(TBB 2021 CONFIG REQUIRED COMPONENTS tbb)
    list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
    find_package(OpenVDB 10 REQUIRED)
endfunction()
