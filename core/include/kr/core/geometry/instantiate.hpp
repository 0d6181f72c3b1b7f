// The scalar types the geometry templates are compiled for (explicit instantiation in
// core/src/geometry/*.cpp keeps the headers light and the code built once).
#pragma once

#include "kr/core/number/fixed.hpp"

#define KR_FOR_EACH_GEOMETRY_SCALAR(X)                                                                                 \
    X(float)                                                                                                           \
    X(double)                                                                                                          \
    X(::kr::core::q16_16)                                                                                              \
    X(::kr::core::q3_29)
