// How a segment between two keys is interpolated (the `interp` names of the show format).
#pragma once

#include <cstdint>

namespace kr::core {

enum class interp : std::uint8_t {
    step,        ///< hold the segment's first key
    nearest,     ///< the nearer key; at the exact midpoint the later one
    linear,      ///< (1 − s)·p_i + s·p_{i+1}
    bezier,      ///< cubic Bézier time curve through the keys with animator handles (scalar)
    bezier_n,    ///< channel-wide: every key is a control point of one degree-(n−1) Bézier
    catmull_rom, ///< through the keys, Barry–Goldman pyramid with knots at the key times
    ease,        ///< an easing curve between the two keys (see easing.hpp)
    slerp,       ///< spherical linear (quat)
    nlerp,       ///< normalised linear (quat)
    components,  ///< channel-wide (quat): four scalar tracks w, x, y, z, normalised (Blender's way)
    monotone,    ///< a C1 cubic through the keys that never overshoots them (PCHIP, see monotone.hpp)
};

enum class channel_type : std::uint8_t { scalar, vec3, quat };

/// Before the first key and after the last: hold the end value (constant), or go on in a
/// straight line (linear: scalar channels only; the slope is prepared into the first key's in
/// handle and the last key's out handle, see docs/show-format.md).
enum class extrapolation : std::uint8_t { constant, linear };

} // namespace kr::core
