# The one place compile flags are decided. Every keyrig target calls kr_target_flags();
# nothing touches CMAKE_CXX_FLAGS.
#
#   kr_target_flags(<target> [CORE])
#     CORE: the product's embedded rules (-fno-exceptions -fno-rtti), also used by the core's tests.
#
# Cache options read here:
#   KR_SANITIZE   comma list passed to -fsanitize= (host only), e.g. "address,undefined"
#   KR_WERROR     warnings are errors (ON by default)
#   KR_FUZZ       the libFuzzer build (clang only; scripts/fuzz): every target gets libFuzzer's
#                 coverage instrumentation, and tests/fuzz builds the fuzz targets

set(KR_SANITIZE "" CACHE STRING "Sanitizers for host builds, e.g. address,undefined")
option(KR_WERROR "Treat warnings as errors" ON)
option(KR_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; see scripts/fuzz)" OFF)
if(KR_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "KR_FUZZ needs clang (libFuzzer): configure with CXX=clang++ CC=clang")
endif()

function(kr_target_flags target)
    cmake_parse_arguments(PARSE_ARGV 1 arg "CORE" "" "")
    get_target_property(type ${target} TYPE)
    if(type STREQUAL "INTERFACE_LIBRARY")
        set(scope INTERFACE)
    else()
        set(scope PRIVATE)
    endif()
    target_compile_features(${target} ${scope} cxx_std_20)
    set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF)
    target_compile_options(${target} ${scope} -Wall -Wextra -Wshadow -Wconversion -Wno-sign-conversion)
    if(KR_WERROR)
        target_compile_options(${target} ${scope} -Werror)
    endif()
    if(arg_CORE)
        target_compile_options(${target} ${scope} -fno-exceptions -fno-rtti)
    endif()
    if(CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR MATCHES "^arm" AND NOT KR_BAREMETAL)
        # GCC's note about the ARM parameter-passing ABI change of GCC 7.1; not actionable here.
        target_compile_options(${target} ${scope} -Wno-psabi)
    endif()
    if(KR_SANITIZE AND NOT CMAKE_CROSSCOMPILING)
        target_compile_options(${target} ${scope} -fsanitize=${KR_SANITIZE} -fno-omit-frame-pointer
                                                  -fno-sanitize-recover=all)
        target_link_options(${target} ${scope} -fsanitize=${KR_SANITIZE})
    endif()
    if(KR_FUZZ)
        target_compile_options(${target} ${scope} -fsanitize=fuzzer-no-link)
    endif()
endfunction()
