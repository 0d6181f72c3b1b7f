// The rig part of a firmware header (`keyrig compile --rig`): the player's rig tables
// (firmware/player/rig_tables.hpp) in Q16.16 as constant arrays — for every output its channel's
// track, device, axes, e-stop action, thresholds and gamma table; for every axis its limits,
// speed and acceleration, safe pose, trim, reverse, map and register format —, built by the
// same rig_tables_builder as `keyrig sim --numeric fixed`, so nothing is copied by hand.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "kr/core/number/fixed.hpp"
#include "kr/firmware/player/rig_tables_builder.hpp"

namespace kr::tables {

/// Writes the rig's declarations (rate_hz, device/axis names, gamma tables, axes, outputs,
/// devices, rig()) into an open namespace where V is Q16.16.
void write_rig(std::ostream& o, const player::rig_table_storage<core::q16_16>& rig,
               const std::vector<std::string>& device_names);

} // namespace kr::tables
