# kr::core — C++20, no heap, no exceptions, no RTTI, no OS headers, depends on nothing.
add_library(kr_core STATIC
    src/assert.cpp
    src/number/fixed_math.cpp
    src/number/wide_int.cpp
    src/geometry/rotation_matrix.cpp
    src/geometry/axis_angle.cpp
    src/geometry/euler.cpp
    src/curves/easing.cpp
    src/curves/bezier.cpp
    src/curves/slerp.cpp
    src/curves/quat_fit.cpp
    src/curves/scalar_fit.cpp
    src/tracks/clip.cpp
)
add_library(kr::core ALIAS kr_core)
target_include_directories(kr_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(kr_core PUBLIC cxx_std_20)
kr_target_flags(kr_core CORE)
if(KR_BAREMETAL)
    # Small microcontrollers: no per-key Bézier inverse tables (see curves/bezier.hpp).
    target_compile_definitions(kr_core PUBLIC KR_CORE_COMPACT=1)
endif()
