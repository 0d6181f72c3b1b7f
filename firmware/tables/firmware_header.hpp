// What `keyrig compile` writes: one C++ header for a firmware image holding a show's clip and,
// with a rig, the player's rig tables — constants in flash, nothing to parse on the device.
// The bare-metal player (firmware/boards/cortex_m/player) is built from such a header.
#pragma once

#include <string>
#include <vector>

#include "kr/firmware/player/rig_tables_builder.hpp"
#include "kr/formats/rig/rig_model.hpp"
#include "kr/formats/show/clip_builder.hpp"
#include "kr/formats/show/show_model.hpp"

namespace kr::tables {

struct firmware_header {
    std::string text;
    /// Rig values the fixed-point player cannot hold; no text then.
    std::vector<player::table_problem> problems;
};

/// The header for `show` (and `rig`, or null) in C++ namespace `ns`; `sources` names the files
/// in its opening comment; `clip` says whether the fits go in (show/clip_builder.hpp).
[[nodiscard]] firmware_header write_firmware_header(const show::show_model& show, const rig::rig_model* rig,
                                                    const std::string& ns, const std::string& sources,
                                                    const show::clip_options& clip = {});

} // namespace kr::tables
