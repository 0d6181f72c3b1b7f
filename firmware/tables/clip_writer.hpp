// The clip part of a firmware header (`keyrig compile`): a show's fixed-point clip (Q16.16
// values, Q3.29 rotations, µs times) as constant arrays, exactly as the loader prepares it, so
// a bare-metal image plays the same numbers as `keyrig sample --numeric fixed`.
#pragma once

#include <ostream>

#include "kr/core/number/fixed.hpp"
#include "kr/formats/show/clip_builder.hpp"

namespace kr::tables {

/// Writes the clip's declarations (channel_names, tracks, keys, shapes, view(), show_end) into an
/// open namespace where V is Q16.16 and U is Q3.29.
void write_clip(std::ostream& o, const show::clip_storage<core::q16_16>& clip, core::micros show_end);

} // namespace kr::tables
