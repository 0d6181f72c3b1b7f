// The bare-metal player: a show compiled into flash by `keyrig compile` (constant arrays),
// played with the fixed-point core at 100 ticks a second of SysTick. Each tick samples every
// channel at show time k/100 s (from the tick index, never accumulated), passes the jaw through
// its safety envelope (position limits, speed, acceleration: core/motion/motion_limiter.hpp),
// drives the jaw servo's pulse width and the smile valve's line through the board's registers,
// and prints the jaw's envelope output; every 25th tick it prints the tick's samples (raw
// Q16.16 / Q3.29 words, the columns of `keyrig sample --numeric fixed --raw`) and the registers
// read back, and at the end the envelope's counters — all over semihosting.
#include <cstdint>

#include "kr/core/motion/motion_limiter.hpp"
#include "kr/core/tracks/clip.hpp"
#include "kr/firmware/boards/cortex_m/player/board.hpp"
#include "kr/firmware/boards/cortex_m/semihosting.hpp"
#include "show_clip.hpp"

static_assert(show_clip::track_count >= 5,
              "the player expects examples/animatronic-head.json: jaw, brow, eye_rgb, neck, smile, …");

namespace {

using kr::core::q16_16;
namespace board = kr::baremetal::board;

constexpr std::uint32_t rate_hz = 100;
constexpr std::uint32_t print_every = 25;

volatile std::uint32_t g_ticks = 0;

// Text without printf (newlib's would bring the heap).
struct line_buffer {
    char text[256];
    unsigned n = 0;
    void put(const char* s) {
        while (*s != '\0' && n + 1 < sizeof text) {
            text[n++] = *s++;
        }
    }
    void put(long long v) {
        char digits[24];
        unsigned d = 0;
        const bool negative = v < 0;
        unsigned long long m =
            negative ? 0ull - static_cast<unsigned long long>(v) : static_cast<unsigned long long>(v);
        do {
            digits[d++] = static_cast<char>('0' + m % 10);
            m /= 10;
        } while (m != 0);
        if (negative) {
            digits[d++] = '-';
        }
        while (d > 0 && n + 1 < sizeof text) {
            text[n++] = digits[--d];
        }
    }
    void field(long long v) {
        put(",");
        put(v);
    }
    const char* done() {
        text[n] = '\0';
        return text;
    }
};

// The rig's jaw map (examples/animatronic-head.rig.json): 0…45° ↦ 1000…2000 µs, rounded.
std::uint32_t jaw_pulse(q16_16 jaw_deg) {
    const q16_16 us = q16_16(1000) + jaw_deg * q16_16(1000) / q16_16(45);
    return static_cast<std::uint32_t>((us.raw() + (1 << 15)) >> 16);
}

// The rig's jaw envelope (examples/animatronic-head.rig.json): 0…40°, 120 °/s, 2000 °/s²,
// starting at rest in its safe pose, 0°.
kr::core::motion_limits<q16_16> jaw_limits() { return {q16_16(0), q16_16(40), q16_16(120), q16_16(2000)}; }
constexpr int jaw_safe_deg = 0;

// The smile valve: on at ≥ 0.5.
bool smile_on(q16_16 v) { return v >= q16_16::from_double(0.5); }

} // namespace

extern "C" void kr_systick_handler() { g_ticks = g_ticks + 1; }

int main() {
    const auto clip = show_clip::view();
    kr::core::track_cursor cursors[show_clip::track_count]{};
    kr::core::channel_sample<q16_16> samples[show_clip::track_count]{};
    kr::core::micros end = 0;
    for (const auto& k : show_clip::scalar_keys) {
        end = k.t > end ? k.t : end;
    }
    const auto last_tick = static_cast<std::uint32_t>((end + 250'000) * rate_hz / 1'000'000);

    kr::core::motion_limiter<q16_16> jaw(jaw_limits(), q16_16(jaw_safe_deg));
    const q16_16 dt = q16_16::from_double(1.0 / rate_hz); // the tick in seconds, as the envelope steps it

    board::digital_init();
    board::servo_write(jaw_pulse(jaw.position())); // the safe pose before the first tick
    kr::baremetal::semihost_write(
        "t_us,jaw,brow,eye_rgb.x,eye_rgb.y,eye_rgb.z,neck.w,neck.x,neck.y,neck.z,smile,jaw_out,servo_us,line\n");
    board::start_tick(rate_hz);
    std::uint32_t handled = 0;
    for (std::uint32_t k = 0; k <= last_tick; ++k) {
        while (g_ticks == handled) {
            board::wait_for_interrupt();
        }
        handled = handled + 1; // one tick at a time, in order, even if the printing ran long
        const kr::core::micros t = static_cast<kr::core::micros>(k) * 1'000'000 / rate_hz;
        kr::core::sample_clip(clip, t, std::span<kr::core::track_cursor>(cursors),
                              std::span<kr::core::channel_sample<q16_16>>(samples));
        const q16_16 jaw_out = jaw.step(samples[0].scalar, dt);
        board::servo_write(jaw_pulse(jaw_out));
        board::digital_write(smile_on(samples[4].scalar));
        {
            line_buffer out; // every tick: the envelope's output, for the host to check
            out.put("envelope,");
            out.put(static_cast<long long>(t));
            out.field(jaw_out.raw());
            out.put("\n");
            kr::baremetal::semihost_write(out.done());
        }
        if (k % print_every == 0) {
            line_buffer line;
            line.put(static_cast<long long>(t));
            line.field(samples[0].scalar.raw());
            line.field(samples[1].scalar.raw());
            line.field(samples[2].vec.x.raw());
            line.field(samples[2].vec.y.raw());
            line.field(samples[2].vec.z.raw());
            line.field(samples[3].rot.w.raw());
            line.field(samples[3].rot.x.raw());
            line.field(samples[3].rot.y.raw());
            line.field(samples[3].rot.z.raw());
            line.field(samples[4].scalar.raw());
            line.field(jaw_out.raw());
            line.field(board::servo_read_back());
            line.field(board::digital_read_back() ? 1 : 0);
            line.put("\n");
            kr::baremetal::semihost_write(line.done());
        }
    }
    board::stop_tick();
    const kr::core::limit_counters& n = jaw.counters();
    line_buffer counts;
    counts.put("limits,");
    counts.put(static_cast<long long>(n.clamped));
    counts.field(n.speed);
    counts.field(n.acceleration);
    counts.field(n.forced_stop);
    counts.put("\n");
    kr::baremetal::semihost_write(counts.done());
    return 0;
}
