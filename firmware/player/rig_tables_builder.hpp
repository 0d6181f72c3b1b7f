// From a loaded rig (formats/rig) to the player's tables (rig_tables.hpp) in number type T:
// the one place that decides what the tick will compute with — the envelope's limits (RGB
// components held to [0, 1], "no limits" as the widest the type holds), the maps (Q32.32 slopes
// in fixed point), the gamma tables, the axis order. `keyrig play` and `keyrig sim` build their
// player from these tables and `keyrig compile --rig` writes these same tables into a firmware
// image, so the image computes exactly what `keyrig sim --numeric fixed` shows.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "kr/firmware/player/rig_tables.hpp"
#include "kr/formats/rig/rig_model.hpp"

namespace kr::player {

/// A rig value the number type cannot hold, where it is in the rig file (a JSON pointer).
struct table_problem {
    std::string pointer;
    std::string message;
};

template <typename T>
struct rig_table_storage {
    std::vector<output_entry<T>> outputs;
    std::vector<axis_entry<T>> axes;
    std::vector<device_entry> devices;
    /// Fixed point: one gamma table per RGB output with gamma ≠ 1 (output_entry points into them).
    std::vector<std::vector<std::int32_t>> gamma_tables;
    std::vector<std::string> axis_names; ///< "jaw", "eye_rgb.r", "neck.pan"
    /// Rig values the number type cannot hold; empty for double.
    std::vector<table_problem> problems;
    int rate_hz = core::default_rate_hz;
    std::uint16_t horizon = 0; ///< the longest look-ahead, ticks

    rig_table_storage() = default;
    // The outputs point into gamma_tables: moving keeps those buffers, copying would not.
    rig_table_storage(const rig_table_storage&) = delete;
    rig_table_storage& operator=(const rig_table_storage&) = delete;
    rig_table_storage(rig_table_storage&&) noexcept = default;
    rig_table_storage& operator=(rig_table_storage&&) noexcept = default;

    [[nodiscard]] rig_tables<T> view() const noexcept { return {outputs, axes, devices, rate_hz, horizon}; }
};

/// How reports, status lines and plots name an output: its channel ("jaw"), or, when the
/// channel drives more than one output, the channel at its device ("jaw@left_board").
[[nodiscard]] std::string output_name(const rig::rig_model& rig, const rig::output_model& output);

/// The tables of `rig` for a clip whose tracks are named `channels` (every output's channel
/// among them: check_rig_against_show has said so to the user). `rate_hz` 0: the rig's.
template <typename T>
[[nodiscard]] rig_table_storage<T> build_rig_tables(const rig::rig_model& rig, std::span<const std::string> channels,
                                                   int rate_hz = 0);

/// An axis with max_acceleration and no max_speed looks this far ahead, and is held to the speed
/// it can stop from within it (max_acceleration × 0.5 s).
inline constexpr double default_lookahead_s = 0.5;
/// No look-ahead is longer: an axis is held to the speed it can stop from within it (the ring
/// of coming targets holds 2 s of ticks at most: 2,000 at 1 kHz).
inline constexpr double max_lookahead_s = 2.0;

/// One register target's axis entry (`unit_range`: an RGB component, held to [0, 1]).
template <typename T>
[[nodiscard]] axis_entry<T> axis_entry_from(const rig::register_target& target, bool unit_range = false,
                                            int rate_hz = core::default_rate_hz);

/// An output's own entry (its track, device and axes left 0; no gamma table).
template <typename T>
[[nodiscard]] output_entry<T> output_entry_from(const rig::output_model& output);

/// The fixed-point gamma table of `gamma`: gamma_segments + 1 raw Q16.16 entries of (i/256)^gamma.
[[nodiscard]] std::vector<std::int32_t> fixed_gamma_table(double gamma);

} // namespace kr::player
