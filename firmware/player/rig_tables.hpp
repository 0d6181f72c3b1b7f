// A rig as the player's tick reads it: flat constant tables, one entry per output, per actuator
// axis and per device, in the number type the player runs in (double on a PC, Q16.16 on a
// microcontroller without an FPU). Nothing here allocates or names a string, so the same
// tables are built from a rig file at load on the PC (rig_tables_builder.hpp) and written into
// a firmware image's flash by `keyrig compile --rig` (firmware/tables/), and the one player
// (player_core.hpp) drives both.
//
// Device values (what a map produces: µs, PWM counts, 0…65535) do not fit a channel's Q16.16,
// so for fixed point they are 64-bit with the channel's fraction bits (device_number), and a
// map's slope is Q32.32; for floating point they are double.
#pragma once

#include <cstdint>
#include <span>

#include "kr/core/motion/motion_limiter.hpp"
#include "kr/core/number/fixed.hpp"
#include "kr/core/time.hpp"
#include "kr/hal/register_format.hpp"

namespace kr::player {

/// What a device value is for channel type T: double, or for fixed<F> the raw 64-bit word with
/// F fraction bits (Q47.16 for Q16.16).
template <typename T>
struct device_number_of {
    using type = double;
};
template <int F>
struct device_number_of<core::fixed<F>> {
    using type = std::int64_t;
};
template <typename T>
using device_number = typename device_number_of<T>::type;

/// The linear map of a register target, channel units → device units: in0 ↦ out0, in1 ↦ out1.
/// For fixed point the slope (out1 − out0)/(in1 − in0) is precomputed in Q32.32.
template <typename T>
struct device_map {
    T in0{}, in1{};
    device_number<T> out0{}, out1{};
    std::int64_t slope_q32 = 0; ///< fixed point only
};

enum class output_type : std::uint8_t { reg, coil, line, rgb, pan_tilt };
enum class estop_response : std::uint8_t { hold, safe, off };
enum class device_fault_policy : std::uint8_t { stop_all, continue_others };

/// One actuator axis: a register output, an RGB component, a pan or a tilt.
template <typename T>
struct axis_entry {
    std::uint16_t output = 0; ///< index of the output it belongs to
    /// The envelope, in channel units before trim: the rig's limits less the trim (without
    /// limits the widest the type holds).
    core::motion_limits<T> limits{};
    bool has_limits = false;        ///< the rig gave limits: the trimmed value is clamped to them
    T trimmed_min{}, trimmed_max{}; ///< the rig's limits, bounding the value after trim
    bool has_safe = false;
    T safe{};
    T trim{};
    bool reverse = false;
    device_map<T> map{};
    hal::modbus::register_format format = hal::modbus::register_format::u16;
    hal::modbus::word_order order = hal::modbus::word_order::high_first;
    std::uint8_t unit = 1;
    std::uint16_t address = 0;
    device_number<T> off_value{}; ///< the e-stop "off" device value
    /// How many ticks ahead its envelope looks: the time to stop from its top speed, plus two
    /// (0: no acceleration limit, nothing to brake for).
    std::uint16_t lookahead = 0;
};

/// Number of segments of a fixed-point gamma table (it has gamma_segments + 1 entries).
inline constexpr int gamma_segments = 256;

/// One rig output.
template <typename T>
struct output_entry {
    output_type type = output_type::reg;
    estop_response estop = estop_response::hold;
    std::uint16_t track = 0;      ///< index of its channel in the clip
    std::uint16_t device = 0;     ///< index of its device (and sink)
    std::uint16_t first_axis = 0; ///< its axes: [first_axis, first_axis + axis_count)
    std::uint16_t axis_count = 0;
    std::uint16_t line_index = 0; ///< line: its index in the device's line list
    std::uint16_t line = 0;       ///< line: its offset on the GPIO chip (a board maps it to a pin)
    std::uint8_t coil_unit = 1;   ///< coil
    std::uint16_t coil = 0;
    bool safe_level = false; ///< line/coil
    T threshold{};           ///< line/coil: on at ≥ threshold + half_band, off below threshold − half_band
    T half_band{};
    core::micros min_on = 0, min_off = 0;
    std::uint8_t pan_axis = 2, tilt_axis = 1; ///< pan_tilt: 0 = X, 1 = Y, 2 = Z
    /// An LED level: clamped to [0, 1] and raised to `gamma` before its map (every RGB output,
    /// and a PCA9685 duty channel).
    bool led = false;
    double gamma = 1; ///< led, floating point: value^gamma
    /// led, fixed point: value^gamma at i/gamma_segments, raw Q16.16, gamma_segments + 1 entries;
    /// null when gamma is 1.
    const std::int32_t* gamma_table = nullptr;
    /// pan_tilt: aimed from outside too (player_core::aim; keyrig serve's look_at), blended in
    /// over `blend` instead of the show's channel and back out after the aim's end.
    bool live = false;
    core::micros blend = 0;
};

struct device_entry {
    device_fault_policy on_fault = device_fault_policy::stop_all;
    core::micros fault_after = 1'000'000; ///< lost when no frame has been written for this long
};

/// A whole rig, as spans over tables someone else owns (vectors on a PC, flash on a device).
template <typename T>
struct rig_tables {
    std::span<const output_entry<T>> outputs;
    std::span<const axis_entry<T>> axes;
    std::span<const device_entry> devices;
    int rate_hz = core::default_rate_hz;
    std::uint16_t horizon = 0; ///< the longest look-ahead of any axis, ticks
};

/// The look-ahead storage a player needs for `rig`: a ring of horizon + 1 targets for every axis
/// and every output (the digital value of lines and coils).
template <typename T>
[[nodiscard]] constexpr std::size_t lookahead_slots(const rig_tables<T>& rig) noexcept {
    return (static_cast<std::size_t>(rig.horizon) + 1) * (rig.axes.size() + rig.outputs.size());
}

} // namespace kr::player
