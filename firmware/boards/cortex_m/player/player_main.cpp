// The bare-metal player: a show and its rig compiled into flash by `keyrig compile --rig`
// (constant tables), played by the one player tick (firmware/player/player_core.hpp) in Q16.16
// at the rig's rate on SysTick. Every output of the rig goes through its safety envelope and
// its map from those tables — nothing here knows the show or the rig — into its device
// (device_sink.hpp: register images for Modbus devices, the board's pins for GPIO lines).
//
// Over semihosting it prints, for the host to check (tests/firmware/boards/cortex_m):
//   columns,…            what each word column of a tick line is (device/unit/address, line, …)
//   tick,k,state,show_us,words…,positions…   every tick: what each device holds, each axis's
//                        envelope output (raw Q16.16)
//   sample,show_us,raw…  every 250 ms of show time while playing: every track's raw sample
//   limits,axis,clamped,speed,acceleration,forced_stop   at the end, per axis
//   end,state,reason,ticks
#include <cstddef>
#include <cstdint>
#include <new>

#include "kr/firmware/boards/cortex_m/player/board.hpp"
#include "kr/firmware/boards/cortex_m/player/show_player.hpp"
#include "kr/firmware/boards/cortex_m/player/text_line.hpp"
#include "kr/firmware/boards/cortex_m/semihosting.hpp"

namespace {

namespace tables = show_tables;
using V = kr::core::q16_16;
using kr::baremetal::text_line;
using kr::baremetal::show_player::g_devices;
using kr::baremetal::show_player::g_samples;

volatile std::uint32_t g_ticks = 0;

void write(text_line& line) {
    line.put("\n");
    kr::baremetal::semihost_write(line.text());
}

/// The word columns: each axis's registers, each line and coil.
void print_columns() {
    text_line line;
    line.put("columns");
    for (const auto& a : tables::axes) {
        const auto& o = tables::outputs[a.output];
        const int words = kr::hal::modbus::register_count(a.format);
        for (int w = 0; w < words; ++w) {
            line.put(",").put(tables::device_names[o.device]).put("/").put(static_cast<long long>(a.unit));
            line.put("/").put(static_cast<long long>(a.address + w));
        }
    }
    for (const auto& o : tables::outputs) {
        if (o.type == kr::player::output_type::line) {
            line.put(",line/").put(tables::device_names[o.device]).put("/").put(static_cast<long long>(o.line));
        } else if (o.type == kr::player::output_type::coil) {
            line.put(",coil/").put(tables::device_names[o.device]).put("/").put(static_cast<long long>(o.coil_unit));
            line.put("/").put(static_cast<long long>(o.coil));
        }
    }
    for (std::size_t i = 0; i < tables::axis_count; ++i) {
        line.put(",position/").put(tables::axis_names[i]);
    }
    write(line);
}

void print_tick(std::int64_t k, const kr::player::player_core<V>& player) {
    text_line line;
    line.put("tick").field(k).field(kr::player::to_string(player.state())).field(player.show_us());
    for (const auto& a : tables::axes) {
        const auto& o = tables::outputs[a.output];
        const int words = kr::hal::modbus::register_count(a.format);
        for (int w = 0; w < words; ++w) {
            std::uint16_t word = 0;
            const bool held = g_devices[o.device].word(a.unit, static_cast<std::uint16_t>(a.address + w), word);
            line.field(held ? static_cast<long long>(word) : -1);
        }
    }
    for (const auto& o : tables::outputs) {
        if (o.type == kr::player::output_type::line) {
            line.field(g_devices[o.device].level(o.line_index) ? 1 : 0);
        } else if (o.type == kr::player::output_type::coil) {
            line.field(-1); // coils: the register image holds them, not printed as words
        }
    }
    for (std::size_t i = 0; i < tables::axis_count; ++i) {
        line.field(player.axis(i).limiter.position().raw());
    }
    if (!line.complete()) {
        kr::baremetal::semihost_write("FAIL: a tick line did not fit the buffer\n");
    }
    write(line);
}

/// Every track's sample as `keyrig sample --numeric fixed --raw` prints it (Q16.16 / Q3.29 words).
void print_samples(kr::core::micros show_us) {
    text_line line;
    line.put("sample").field(show_us);
    for (std::size_t i = 0; i < tables::track_count; ++i) {
        const auto& s = g_samples[i];
        switch (tables::tracks[i].type) {
        case kr::core::channel_type::scalar: line.field(s.scalar.raw()); break;
        case kr::core::channel_type::vec3: line.field(s.vec.x.raw()).field(s.vec.y.raw()).field(s.vec.z.raw()); break;
        case kr::core::channel_type::quat:
            line.field(s.rot.w.raw()).field(s.rot.x.raw()).field(s.rot.y.raw()).field(s.rot.z.raw());
            break;
        }
    }
    write(line);
}

} // namespace

// The devices are static and never deleted; a delete would be a bug (there is no heap).
void operator delete(void*) noexcept { kr::baremetal::semihost_exit(3); }
void operator delete(void*, std::size_t) noexcept { kr::baremetal::semihost_exit(3); }

extern "C" void kr_systick_handler() { g_ticks = g_ticks + 1; }

int main() {
    constexpr kr::player::rig_tables<V> rig = tables::rig();
    kr::player::player_core<V> player = kr::baremetal::show_player::make(rig);

    text_line hello;
    hello.put("keyrig bare-metal player on ").put(kr::baremetal::board::name).put(": ");
    hello.put(static_cast<long long>(tables::output_count)).put(" outputs, ");
    hello.put(static_cast<long long>(tables::axis_count)).put(" axes, ");
    hello.put(static_cast<long long>(rig.rate_hz)).put(" Hz");
    write(hello);
    print_columns();

    // Homing, the show, and the stop ramp: a bound far beyond them all.
    const std::int64_t max_ticks = (tables::show_end / 1'000'000 + 120) * rig.rate_hz;
    kr::baremetal::board::start_tick(static_cast<std::uint32_t>(rig.rate_hz));
    std::uint32_t handled = 0;
    std::int64_t k = 0;
    kr::core::micros last_printed = -1;
    for (; k < max_ticks && !player.finished(); ++k) {
        while (g_ticks == handled) {
            kr::baremetal::board::wait_for_interrupt();
        }
        handled = handled + 1; // one tick at a time, in order, even if the printing ran long
        player.tick(k, kr::core::tick_time(k, rig.rate_hz));
        print_tick(k, player);
        // The samples the tick took (the look-ahead's newest tick while playing), each 250 ms.
        if (player.state() == kr::player::player_state::playing && player.sampled_us() % 250'000 == 0 &&
            player.sampled_us() != last_printed) {
            last_printed = player.sampled_us();
            print_samples(player.sampled_us());
        }
    }
    kr::baremetal::board::stop_tick();
    for (std::size_t i = 0; i < tables::axis_count; ++i) {
        const kr::core::limit_counters& n = player.axis(i).limiter.counters();
        text_line counts;
        counts.put("limits,").put(tables::axis_names[i]).field(n.clamped).field(n.speed);
        counts.field(n.acceleration).field(n.forced_stop);
        write(counts);
    }
    text_line end;
    end.put("end,").put(kr::player::to_string(player.state())).field(kr::player::to_string(player.reason())).field(k);
    write(end);
    return player.state() == kr::player::player_state::done ? 0 : 1;
}
