// keyrig sim's engine: the real player (firmware/player) against the simulated HAL in virtual
// time, the clock advancing only as the ticks need, with each output's actuator modelled and
// everything recorded per tick. Modbus devices keep their real path — the Modbus sink, the
// newest-frame mailbox, the I/O worker's request planning and register encoding — with a
// simulated slave under it in place of libmodbus (its request time and faults from the rig's
// "sim" settings), so the trace shows what a real slave would hold; other devices (GPIO, sim)
// are simulated devices that record what they are sent.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "kr/firmware/player/player.hpp"
#include "kr/firmware/player/tick_loop.hpp"
#include "kr/formats/rig/rig_model.hpp"
#include "kr/formats/show/show_model.hpp"
#include "kr/hal/sim/sim_register_bus.hpp"
#include "kr/sim/trace_recorder.hpp"

namespace kr::sim {

/// The longest run keyrig sim does: 24 h of virtual time (a day-long soak).
inline constexpr double max_virtual_seconds = 86400;

/// One actuator axis over the run (a register output, an RGB component, a pan or a tilt).
struct axis_trace {
    std::string name;    ///< "jaw", "eye_rgb.r", "neck.pan"
    std::string channel; ///< the show channel it follows
    std::string unit;    ///< "deg" for pan/tilt, else "" (channel units)
    rig::actuator_kind actuator = rig::actuator_kind::none;
    double tracking_threshold = 0; ///< channel units
    // One point per `sim_result::stride` ticks (trace_recorder.hpp): the values of its last tick,
    std::vector<double> target, position, device, modelled;
    std::vector<std::uint8_t> limit_hit; ///< a limit changed the output in one of its ticks
    std::vector<double> worst_error;     ///< the largest |actuator − envelope| among its ticks
    // and, from every tick of the run:
    double peak_speed = 0;         ///< of the envelope's output, per second
    double peak_error = 0;         ///< |actuator − envelope|
    std::int64_t lagging_ticks = 0; ///< ticks the actuator was further behind than its threshold
};

/// One line or coil over the run.
struct digital_trace {
    std::string name;
    std::vector<double> value;
    std::vector<std::uint8_t> level, modelled;
    std::vector<std::uint8_t> mismatch; ///< the valve differed from its command in one of the point's ticks
    std::int64_t mismatched_ticks = 0;  ///< over the whole run
};

struct sim_result {
    int rate_hz = core::default_rate_hz;
    std::int64_t ticks = 0;  ///< ticks run
    double end_time = 0;     ///< seconds since start at the last tick
    std::int64_t stride = 1; ///< ticks per kept point (1 unless the run outgrew max_trace_points)
    std::vector<double> time;      ///< seconds since start, per point
    std::vector<double> show_time; ///< show seconds, per point
    std::vector<player::player_state> state;
    std::vector<axis_trace> axes;
    std::vector<digital_trace> digitals;
    std::vector<std::pair<std::size_t, std::size_t>> pan_tilt; ///< (pan axis, tilt axis) pairs
    player::loop_stats loop;
    std::vector<player::axis_status> axis_final; ///< per axis: counters at the end
    std::vector<std::string> device_names;
    std::vector<player::device_status> devices;
    player::player_state final_state = player::player_state::done;
    player::stop_reason reason = player::stop_reason::none;
    bool followed_audio = false;           ///< show time came from the simulated card
    player::audio_clock_stats audio_clock; ///< its clock at the end
};

struct sim_options {
    player::player_options play;
    int rate_hz = 0;            ///< 0: the rig's
    bool realtime = false;      ///< pace the ticks to the wall clock
    /// Stop (with the stop ramp) after this much time: the longest show run and room to home
    /// and stop around it.
    double max_seconds = max_virtual_seconds + 3600;
    /// The plots' points are at most twice this many, whatever the run's length (0: every tick).
    std::size_t max_trace_points = 20'000;
    /// trace.csv, streamed as the run goes (null: none), with every tick or only the kept points.
    std::ostream* trace_csv = nullptr;
    trace_detail trace = trace_detail::full;
    /// Called now and then with the fraction done (0…1), for a progress bar.
    std::function<void(double)> progress;
    /// Show time from a simulated sound card playing the show's audio (hal/sim/sim_audio_output.hpp)
    /// instead of the tick index, as keyrig play follows a real one.
    bool follow_audio = false;
    std::uint32_t audio_sample_rate = 48000;
    double audio_rate_error_ppm = 0; ///< the simulated card's clock: + runs fast
    /// Called with every request a simulated Modbus slave accepts: the device's index in the rig,
    /// the tick whose frame it carries, seconds since the first tick (the trace's time), the write.
    std::function<void(std::size_t device, std::int64_t tick, double t_s, const hal::sim::recorded_write&)> bus_write;
};

/// A rig for a show that has none: every channel on one simulated device, scalars as f32
/// registers, vec3 as an RGB output (components kept in 0…1), quaternions as a Z/Y pan-tilt
/// head in degrees. No limits, no safe pose.
[[nodiscard]] rig::rig_model default_rig(const show::show_model& show);

[[nodiscard]] sim_result run_sim(const show::show_model& show, const rig::rig_model& rig, const sim_options& options);

} // namespace kr::sim
