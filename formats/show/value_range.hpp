// The range every value of a show stays within — at its keys, between them and where a channel
// extrapolates up to the show's end — so that keyrig's fixed-point core (Q16.16, ±32768) holds
// the show exactly as double does. Keys are within ±30000 (checked where they are read); what a
// curve does between keys is bounded here, per segment, from the same construction the core
// evaluates:
//   - step, nearest, linear, monotone and bezier_n stay within their keys (bezier_n: the
//     convex hull of its control points; monotone: never past its two keys);
//   - bezier stays within the hull of its four control points (the handles as the core
//     shortens them), and the core forms each control point: all four must be in range;
//   - ease reaches a + (b − a)·f for f over the ease's progress (back and elastic go past 0
//     and 1), found on a fine grid of the double ease;
//   - catmull_rom is the Barry–Goldman pyramid: its three linear, two quadratic and one cubic
//     stage (and the phantom keys at a track's ends) are polynomials in time on the segment,
//     bounded exactly at their ends and turning points — a stage that extrapolates far
//     (unevenly spaced keys) is refused even where the final curve comes back;
//   - linear extrapolation is a straight line: bounded at 0 s and at the show's end.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "kr/formats/show/show_model.hpp"

namespace kr::show {

/// No value a show computes may go beyond this (in its own units): Q16.16's range, less the
/// fraction below 1 that absorbs the core's rounding.
inline constexpr double max_curve_value = 32767.0;

struct range_excess {
    std::size_t channel = 0;    ///< index in show_model::channels
    std::size_t key = 0;        ///< the key the segment starts at (the end key for extrapolation)
    int component = 0;          ///< vec3: 0, 1, 2 for x, y, z
    double value = 0;           ///< the furthest value found (beyond ±max_curve_value)
    std::string cause;          ///< what takes the curve there, and what to do instead
    bool extrapolation = false; ///< beyond the end keys (else between key and key + 1)
};

/// Every segment (and extrapolation) of the show whose values can leave ±max_curve_value; the
/// worst per segment. The show must be valid otherwise (keys in order, handles checked).
[[nodiscard]] std::vector<range_excess> values_beyond_range(const show_model& show);

} // namespace kr::show
