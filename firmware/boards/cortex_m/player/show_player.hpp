// The bare-metal player of a show compiled into flash (show_tables.hpp, from `keyrig compile
// --rig`): its working memory as static arrays sized by the tables, its devices (register images
// and the board's pins), and the one player tick over them. Shared by the player image
// (player_main.cpp) and the instruction-count benchmark (bench/cortex_m), each one translation
// unit including it once.
#pragma once

#include <cstddef>

#include "kr/firmware/boards/cortex_m/player/device_sink.hpp"
#include "kr/firmware/player/player_core.hpp"
#include "show_tables.hpp"

namespace kr::baremetal::show_player {

namespace tables = ::show_tables;
using V = core::q16_16;

// C++ has no zero-length arrays.
constexpr std::size_t at_least_one(std::size_t n) { return n > 0 ? n : 1; }

inline core::track_cursor g_cursors[at_least_one(tables::track_count)]{};
inline core::channel_sample<V> g_samples[at_least_one(tables::track_count)]{};
inline player::axis_state<V> g_axes[at_least_one(tables::axis_count)]{};
inline player::output_state<V> g_outputs[at_least_one(tables::output_count)]{};
inline player::device_watch g_watch[at_least_one(tables::device_count)]{};
inline core::lookahead_ring<V> g_rings[at_least_one(tables::axis_count + tables::output_count)]{};
inline V g_ring_storage[at_least_one(tables::lookahead_slots)]{};
inline device_sink g_devices[at_least_one(tables::device_count)]{};
inline player::output_sink* g_sinks[at_least_one(tables::device_count)]{};
inline player::triggers g_no_inputs; // no trigger lines on these boards: the show starts by itself

/// The devices wired (each GPIO line to its pin) and the player over the static memory.
inline player::player_core<V> make(const player::rig_tables<V>& rig) {
    for (const auto& o : tables::outputs) {
        if (o.type == player::output_type::line) {
            g_devices[o.device].add_line(o.line_index, o.line);
        }
    }
    for (std::size_t d = 0; d < tables::device_count; ++d) {
        g_sinks[d] = &g_devices[d];
    }
    return player::player_core<V>(tables::view(), tables::show_end, rig,
                                  {{g_cursors, tables::track_count},
                                   {g_samples, tables::track_count},
                                   {g_axes, tables::axis_count},
                                   {g_outputs, tables::output_count},
                                   {g_watch, tables::device_count},
                                   {g_rings, tables::axis_count + tables::output_count},
                                   {g_ring_storage, tables::lookahead_slots}},
                                  {g_sinks, tables::device_count}, g_no_inputs, player::player_options{});
}

} // namespace kr::baremetal::show_player
