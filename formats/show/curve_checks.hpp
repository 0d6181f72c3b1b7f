// Checks of a loaded show's curves that are advice, not errors: where Catmull-Rom swings past
// its keys (it is not shape-preserving: on unevenly spaced keys a short steep segment carries
// its slope into the long one beside it).
#pragma once

#include <cstddef>
#include <vector>

#include "kr/formats/show/show_model.hpp"

namespace kr::show {

struct curve_overshoot {
    std::size_t channel = 0; ///< index in show_model::channels
    std::size_t key = 0;     ///< the key the segment starts at
    double beyond = 0;       ///< how far the curve goes past the segment's two keys (channel units)
    double range = 0;        ///< the channel's range of key values
};

/// The Catmull-Rom segments (scalar and vec3) that go past their keys by more than `fraction`
/// of their channel's range, each sampled at 64 points in double.
[[nodiscard]] std::vector<curve_overshoot> catmull_rom_overshoots(const show_model& show, double fraction = 0.1);

} // namespace kr::show
