// Where a live pan-tilt must look for a point (keyrig serve's look_at): the point, in the room
// (metres) or in the mount's own axes, is moved into the mount's axes (the rig gives the head's
// pivot and orientation in the room: docs/rig-format.md, "Live outputs"), and the head's
// orientation is the shortest turn of its forward axis onto the point's direction. Roll does
// not matter: the player's pan-tilt decomposition keeps where the head looks and drops it.
// The geometry is GLM's (glm_interop.hpp converts); kr::core's decomposition takes it from there.
#pragma once

#include <optional>

#include "kr/core/geometry/quat.hpp"
#include "kr/core/geometry/vec3.hpp"
#include "kr/formats/rig/rig_model.hpp"

namespace kr::player {

enum class point_frame { room, mount };

/// The orientation (in the rig's axes) that aims live pan-tilt `output` at `point`; none when the
/// point is at the head's pivot (no direction to look in).
[[nodiscard]] std::optional<core::quat<double>> look_at_orientation(const rig::output_model& output,
                                                                    const core::vec3<double>& point, point_frame frame);

} // namespace kr::player
