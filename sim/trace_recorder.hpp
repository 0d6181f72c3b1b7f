// What a simulation keeps of every tick, in memory that does not grow with the run.
//
// Each tick the runner hands over its values (one per axis and per digital output). The recorder
//   - keeps the figures of the whole run exactly, tick by tick: peak speed, peak tracking error,
//     ticks the actuator lagged past its threshold, ticks a valve differed from its command;
//   - keeps at most 2 × max_points points per series for the plots: one point per `stride`
//     ticks (the stride doubles, merging pairs of points, whenever the series fill up), each the
//     values of the bucket's last tick, with what must not be hidden carried over the whole
//     bucket — a limit hit anywhere in it, its worst tracking error, a valve mismatch;
//   - streams trace.csv as it goes: every tick (`full`), or every `csv_every`-th tick
//     (`decimated`: the runner picks it so that the run has about max_points rows per output).
#pragma once

#include <cstddef>
#include <cstdint>
#include <ostream>
#include <vector>

#include "kr/firmware/player/player_core.hpp"

namespace kr::sim {

struct axis_trace;
struct digital_trace;
struct sim_result;

enum class trace_detail : std::uint8_t { none, decimated, full };

/// One axis at one tick.
struct axis_tick {
    double target = 0, position = 0, device = 0, modelled = 0;
    bool limit_hit = false;
};
/// One line or coil at one tick.
struct digital_tick {
    double value = 0;
    bool level = false, modelled = false;
};

class trace_recorder {
public:
    /// `r` already has its axes and digitals named (their series empty). max_points 0: keep
    /// every tick. `csv` (may be null) receives trace.csv, header first.
    trace_recorder(sim_result& r, std::size_t max_points, std::ostream* csv, trace_detail detail,
                   std::int64_t csv_every = 1);

    /// This tick's values: fill axes()[a] and digitals()[d], then call record().
    [[nodiscard]] std::vector<axis_tick>& axes() noexcept { return m_axes; }
    [[nodiscard]] std::vector<digital_tick>& digitals() noexcept { return m_digitals; }
    void record(std::int64_t tick, double time_s, double show_time_s, player::player_state state);
    /// Keeps the last, partly filled bucket; call once after the last tick.
    void finish();

private:
    void keep_point();
    void halve();
    void write_row(std::int64_t tick, double time_s, double show_time_s, player::player_state state);

    sim_result& m_r;
    std::size_t m_max_points;
    std::ostream* m_csv;
    trace_detail m_detail;
    std::int64_t m_csv_every;
    std::vector<axis_tick> m_axes;
    std::vector<digital_tick> m_digitals;
    // The bucket being filled: its last tick, and what is carried over it.
    std::int64_t m_in_bucket = 0;
    std::int64_t m_tick = 0;
    double m_time = 0, m_show_time = 0;
    player::player_state m_state = player::player_state::idle;
    std::vector<axis_tick> m_bucket_axes;
    std::vector<double> m_bucket_worst_error;
    std::vector<digital_tick> m_bucket_digitals;
    std::vector<bool> m_bucket_mismatch;
    std::vector<double> m_previous_position;
    bool m_first = true;
};

} // namespace kr::sim
