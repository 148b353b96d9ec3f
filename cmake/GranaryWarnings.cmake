# Warnings for Granary's own targets only; third-party headers come in as SYSTEM includes.
function(granary_target_warnings target)
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                             -Wno-sign-conversion)
    if(GRANARY_WERROR)
        target_compile_options(${target} PRIVATE -Werror)
    endif()
endfunction()
option(GRANARY_WERROR "Treat warnings in Granary's code as errors" OFF)
