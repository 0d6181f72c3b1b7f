// Instructions per sample of every interpolation kind, and per tick of the example show, on a
// Cortex-M target in its own number types — counted, not timed (instruction_counter.hpp: run
// under qemu-system-arm -icount shift=0). One line per figure, for tests/firmware/boards/
// cortex_m/check_insns.py to hold against its budgets:
//
//   insns KIND NUMERIC TARGET N
//
// N is the worst, over the kind's variants (ease types, Bézier handle shapes, …), of the
// average over one forward sweep of 61 sample times through its keys, taken on 8 tracks at once
// through sample_clip as the player does (the call's own overhead, measured on an empty clip,
// taken off). `tick` is the example show's whole player tick (sample, envelope, map and device
// images for every output), its worst tick in any state (each state's mean and worst are printed
// as variants). Each variant's own figure is printed too, as `variant KIND NUMERIC TARGET NAME
// N`, and `part ...` lines say what a tick is made of (informative: no budget holds them).
#include <cstdint>
#include <new>

#include "instruction_counter.hpp"
#include "kr/core/geometry/euler.hpp"
#include "kr/core/geometry/rotation_matrix.hpp"
#include "kr/core/tracks/clip.hpp"
#include "kr/firmware/boards/cortex_m/player/show_player.hpp"
#include "kr/firmware/boards/cortex_m/player/text_line.hpp"
#include "kr/firmware/boards/cortex_m/semihosting.hpp"

namespace {

using namespace kr::core;
using kr::baremetal::instruction_counter;
using kr::baremetal::text_line;

#if defined(KR_BOARD_MICROBIT)
constexpr const char* target_name = "cortex-m0";
#else
constexpr const char* target_name = "cortex-m4f";
#endif

constexpr unsigned key_count = 8;
constexpr unsigned tracks_per_clip = 8;
constexpr int sweep_steps = 61;
// Key times (s) deliberately uneven (1:3 neighbouring intervals) and values of a servo's range.
constexpr double key_seconds[key_count] = {0.0, 0.4, 1.0, 1.3, 2.2, 2.6, 3.5, 4.0};
constexpr double key_values[key_count] = {0, 35, -20, 40, 10, 60, -30, 5};

extern "C" std::uint32_t _ebss, _estack;
constexpr std::uint32_t stack_paint = 0x5AC0FFEEu;

// Fills the unused stack (between the end of .bss and a little below the current frame) with
// a pattern; stack_used() then finds the deepest word overwritten since.
[[gnu::noinline]] void paint_stack() {
    std::uint32_t here = 0;
    asm volatile("mov %0, sp" : "=r"(here));
    for (auto* p = &_ebss; reinterpret_cast<std::uintptr_t>(p) < here - 64; ++p) {
        *p = stack_paint;
    }
}
std::uint32_t stack_used() {
    const auto* p = &_ebss;
    while (p < &_estack && *p == stack_paint) {
        ++p;
    }
    return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&_estack) - reinterpret_cast<std::uintptr_t>(p));
}
// The stack came within 64 bytes of .bss: the figures (and the counter, kept in .bss) cannot be
// trusted. Stops the image with a failure.
void check_stack() {
    const auto room = static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&_estack) -
                                                 reinterpret_cast<std::uintptr_t>(&_ebss));
    if (stack_used() + 64 > room) {
        kr::baremetal::semihost_write("FAIL: the stack reached .bss: the figures are void\n");
        kr::baremetal::semihost_exit(3);
    }
}

// One line buffer for the whole image, not one per frame: the stack is what the M0's 16 KiB
// leave after the tables, and the deepest sample path needs most of it.
text_line g_line;
text_line& new_line() {
    g_line = text_line{};
    return g_line;
}

void write(text_line& line) {
    line.put("\n");
    kr::baremetal::semihost_write(line.text());
}

template <typename V>
const char* numeric_name() {
    if constexpr (std::is_same_v<V, q16_16>) {
        return "q16_16";
    } else if constexpr (std::is_same_v<V, q3_29>) {
        return "q3_29";
    } else if constexpr (std::is_same_v<V, float>) {
        return "float";
    } else {
        return "double";
    }
}

// One clip of `tracks_per_clip` tracks over the same keys (each its own cursor), and the worst
// figure over the variants measured into it.
template <typename V>
struct bench_clip {
    using U = unit_t<V>;
    scalar_key<V> scalars[key_count]{};
    scalar_shape<V> shapes[key_count]{};
    vec3_key<V> vec3s[key_count]{};
    quat_key<U> quats[key_count]{};
    scalar_fit<V> scalar_fits[key_count]{}; ///< the fitted scalar segments' (scalar_fit.hpp)
    // The quaternion Catmull–Rom fits (the rotation keys point here) and the scalar fits'
    // pieces share their memory: the M0's 16 KiB hold the stack the deepest path needs only so,
    // and no variant uses both.
    static constexpr unsigned piece_room = 150;
    static constexpr std::size_t arena_bytes = sizeof(quat_fit<U>) * key_count > sizeof(scalar_fit_piece) * piece_room
                                                   ? sizeof(quat_fit<U>) * key_count
                                                   : sizeof(scalar_fit_piece) * piece_room;
    alignas(8) unsigned char arena[arena_bytes];
    quat_fit<U>* fits() {
        auto* f = reinterpret_cast<quat_fit<U>*>(arena);
        for (unsigned i = 0; i < key_count; ++i) {
            new (f + i) quat_fit<U>{};
        }
        return f;
    }
    scalar_fit_piece* fit_pieces() {
        auto* p = reinterpret_cast<scalar_fit_piece*>(arena);
        for (unsigned i = 0; i < piece_room; ++i) {
            new (p + i) scalar_fit_piece{};
        }
        return p;
    }
    track_desc tracks[tracks_per_clip]{};
    track_cursor cursors[tracks_per_clip]{};
    channel_sample<V> out[tracks_per_clip]{};
    std::uint64_t worst = 0;

    clip_view<V> view(unsigned track_count) const { return {{tracks, track_count}, scalars, shapes, vec3s, quats}; }

    void use(channel_type type, interp channel_mode) {
        pool = {}; // the scalar fits of the kind before (a variant line reports the pool)
        for (auto& t : tracks) {
            t = {type, channel_mode, 0, key_count};
        }
    }

    // One forward sweep from before the first key to after the last, fresh cursors.
    std::uint64_t sweep(unsigned track_count) {
        for (auto& c : cursors) {
            c = track_cursor{};
        }
        const clip_view<V> clip = view(track_count);
        const micros first = micros_from_seconds(key_seconds[0]);
        const micros last = micros_from_seconds(key_seconds[key_count - 1]);
        return instruction_counter::measure([&] {
            for (int i = 0; i < sweep_steps; ++i) {
                const micros t = first + (last - first) * i / (sweep_steps - 1) + 1'234;
                sample_clip<V>(clip, t, cursors, out);
                asm volatile("" : : "r"(out) : "memory");
            }
        });
    }

    // Instructions per sample of the clip as set up now.
    std::uint64_t per_sample() {
        const std::uint64_t empty = sweep(0);
        const std::uint64_t full = sweep(tracks_per_clip);
        const std::uint64_t samples = std::uint64_t{sweep_steps} * tracks_per_clip;
        return full > empty ? (full - empty + samples / 2) / samples : 0;
    }

    void variant(const char* kind, const char* numeric, const char* name) {
        const std::uint64_t n = per_sample();
        check_stack();
        worst = n > worst ? n : worst;
        text_line& line = new_line();
        line.put("variant ").put(kind).put(" ").put(numeric).put(" ").put(target_name).put(" ").put(name);
        line.put(" ").put(static_cast<long long>(n)).put(" stack_bytes ").put(static_cast<long long>(stack_used()));
        if constexpr (scalar_fit_traits<V>::enabled) {
            if (pool.fits_used > 0) {
                unsigned exact = 0;
                for (unsigned f = 0; f < pool.fits_used; ++f) {
                    for (const std::uint8_t c : pool.fits[f].cell_piece) {
                        exact += c == scalar_fit<V>::exact_cell ? 1u : 0u;
                    }
                }
                line.put(" fitted_segments ").put(static_cast<long long>(pool.fits_used));
                line.put(" pieces ").put(static_cast<long long>(pool.pieces_used));
                line.put(" exact_cells ").put(static_cast<long long>(exact));
            }
        }
        write(line);
    }

    void report(const char* kind, const char* numeric) {
        text_line& line = new_line();
        line.put("insns ").put(kind).put(" ").put(numeric).put(" ").put(target_name).put(" ");
        line.put(static_cast<long long>(worst));
        write(line);
        worst = 0;
    }

    void scalar_keys(interp mode) {
        for (unsigned i = 0; i < key_count; ++i) {
            scalars[i] = {};
            scalars[i].t = micros_from_seconds(key_seconds[i]);
            scalars[i].v = from_double<V>(key_values[i]);
            scalars[i].mode = mode;
            shapes[i] = {};
        }
        pool = {};
    }
    // Prepared as a loader does: then the Bézier, ease and Catmull–Rom segments fitted. Each
    // variant prints how many pieces its fits took and how many of those are not certified
    // (their samples take the exact path, and count in the figure).
    scalar_fit_pool<V> pool{};
    void prepare_scalars() {
        prepare_scalar_keys(scalars, shapes, key_count);
        pool = {scalar_fits, key_count, fit_pieces(), piece_room};
        fit_scalar_keys(scalars, shapes, key_count, pool);
    }

    // A bezier_n channel of the first `count` keys, prepared and fitted as the loader does.
    void prepare_bezier_n(unsigned count) {
        prepare_scalar_keys(scalars, shapes, count);
        pool = {scalar_fits, key_count, fit_pieces(), piece_room};
        fit_bezier_n_keys(scalars, count, pool);
    }

    void vec3_keys(interp mode) {
        for (unsigned i = 0; i < key_count; ++i) {
            vec3s[i] = {};
            vec3s[i].t = micros_from_seconds(key_seconds[i]);
            vec3s[i].v = {from_double<V>(key_values[i] * 0.01), from_double<V>(0.5 - key_values[i] * 0.005),
                          from_double<V>(key_values[(i + 3) % key_count] * 0.01)};
            vec3s[i].mode = mode;
        }
        // Three fits a segment: they and their pieces share the arena too.
        constexpr unsigned vec3_pieces = 32, vec3_fits = 3 * key_count;
        static_assert(sizeof(scalar_fit_piece) * vec3_pieces + sizeof(scalar_fit<V>) * vec3_fits <= arena_bytes);
        scalar_fit_piece* pieces = fit_pieces();
        auto* fits = reinterpret_cast<scalar_fit<V>*>(arena + sizeof(scalar_fit_piece) * vec3_pieces);
        for (unsigned i = 0; i < vec3_fits; ++i) {
            new (fits + i) scalar_fit<V>{};
        }
        pool = {fits, vec3_fits, pieces, vec3_pieces};
        fit_vec3_keys(vec3s, key_count, pool);
    }

    // A head looking around: each key turned up to ~50° from the previous one.
    /// `seconds`: the key times (default: key_seconds). Returns how many segments have a fit.
    unsigned quat_keys(interp mode, const double* seconds = key_seconds) {
        const double turns[key_count][4] = {
            {1, 0, 0, 0},           {0.95, 0.1, 0.28, 0},   {0.9, -0.2, 0.35, 0.1}, {0.97, -0.05, -0.2, 0.1},
            {0.85, 0.3, -0.4, 0.1}, {0.92, 0.2, 0.3, -0.1}, {0.88, -0.3, 0.2, 0.3}, {0.99, 0.05, -0.05, 0.1}};
        for (unsigned i = 0; i < key_count; ++i) {
            quats[i] = {};
            quats[i].t = micros_from_seconds(seconds[i]);
            quats[i].q = normalized(quat<U>{from_double<U>(turns[i][0]), from_double<U>(turns[i][1]),
                                            from_double<U>(turns[i][2]), from_double<U>(turns[i][3])});
            quats[i].mode = mode;
        }
        prepare_quat_keys(quats, key_count, fits(), key_count);
        unsigned fitted = 0;
        for (unsigned i = 0; i + 1 < key_count; ++i) {
            fitted += quats[i].fit != nullptr ? 1u : 0u;
        }
        return fitted;
    }
};

template <typename V>
void bench_kinds(bench_clip<V>& b) {
    using U = unit_t<V>;
    const char* values = numeric_name<V>();
    const char* rotations = numeric_name<U>();

    b.use(channel_type::scalar, interp::linear);
    b.scalar_keys(interp::step);
    b.prepare_scalars();
    b.variant("step", values, "step");
    b.scalar_keys(interp::nearest);
    b.prepare_scalars();
    b.variant("step", values, "nearest");
    b.report("step", values);

    b.scalar_keys(interp::linear);
    b.prepare_scalars();
    b.variant("linear", values, "linear");
    b.report("linear", values);

    // Bézier: handles as an animator leaves them (a third of the interval, flat), and the
    // shapes that make the time solve work hardest (handles reaching across the interval).
    struct handles {
        const char* name;
        double out_reach, in_reach, out_slope, in_slope;
    };
    const handles shapes[] = {{"flat_thirds", 1.0 / 3, 1.0 / 3, 0, 0},
                              {"sloped_thirds", 1.0 / 3, 1.0 / 3, 1.5, -1.0},
                              {"long_reach", 0.95, 0.9, 0.2, 0.3},
                              {"short_in_long_out", 0.98, 0.02, 2.0, 0}};
    for (const handles& h : shapes) {
        b.scalar_keys(interp::bezier);
        for (unsigned i = 0; i < key_count; ++i) {
            const double before = i > 0 ? key_seconds[i] - key_seconds[i - 1] : 0.5;
            const double after = i + 1 < key_count ? key_seconds[i + 1] - key_seconds[i] : 0.5;
            b.shapes[i].out_dt = micros_from_seconds(after * h.out_reach);
            b.shapes[i].out_dv = from_double<V>(after * h.out_reach * h.out_slope * 40);
            b.shapes[i].in_dt = -micros_from_seconds(before * h.in_reach);
            b.shapes[i].in_dv = from_double<V>(-before * h.in_reach * h.in_slope * 40);
        }
        b.prepare_scalars();
        b.variant("bezier", values, h.name);
    }
    b.report("bezier", values);

    struct easing {
        const char* name;
        ease_type type;
    };
    const easing eases[] = {
        {"sine", ease_type::sine},   {"quad", ease_type::quad},     {"cubic", ease_type::cubic},
        {"quint", ease_type::quint}, {"expo", ease_type::expo},     {"circ", ease_type::circ},
        {"back", ease_type::back},   {"bounce", ease_type::bounce}, {"elastic", ease_type::elastic}};
    for (const easing& e : eases) {
        b.scalar_keys(interp::ease);
        for (auto& s : b.shapes) {
            s.ease.type = e.type;
            s.ease.mode = ease_mode::in_out;
        }
        b.prepare_scalars();
        b.variant("ease", values, e.name);
    }
    b.report("ease", values);

    b.scalar_keys(interp::catmull_rom);
    b.prepare_scalars();
    b.variant("catmull_rom", values, "catmull_rom");
    b.report("catmull_rom", values);

    b.use(channel_type::vec3, interp::linear);
    b.vec3_keys(interp::catmull_rom);
    b.variant("vec3_catmull_rom", values, "catmull_rom");
    b.report("vec3_catmull_rom", values);

    b.use(channel_type::quat, interp::slerp);
    b.quat_keys(interp::slerp);
    b.variant("slerp", rotations, "slerp");
    b.report("slerp", rotations);

    // Quaternion Catmull–Rom: every segment of these keys has a certified fit (quat_fit.hpp),
    // with even and with uneven (up to 1:2) intervals. A segment without one samples through the
    // SLERP pyramid: its figure is printed apart (insns-unfitted), and docs/performance.md says
    // which segments those are.
    constexpr double even_seconds[key_count] = {0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5};
    constexpr double uneven_seconds[key_count] = {0.0, 0.4, 1.0, 1.5, 2.2, 2.7, 3.3, 4.0};
    if (b.quat_keys(interp::catmull_rom, even_seconds) != key_count - 1 ||
        b.quat_keys(interp::catmull_rom, uneven_seconds) != key_count - 1) {
        kr::baremetal::semihost_write("FAIL: a segment of the benchmark's rotation keys has no fit\n");
        kr::baremetal::semihost_exit(3);
    }
    b.quat_keys(interp::catmull_rom, even_seconds);
    b.variant("quat_catmull_rom", rotations, "even_intervals");
    b.quat_keys(interp::catmull_rom, uneven_seconds);
    b.variant("quat_catmull_rom", rotations, "uneven_intervals");
    b.report("quat_catmull_rom", rotations);
    for (auto& q : b.quats) {
        q.fit = nullptr;
    }
    b.variant("quat_catmull_rom", rotations, "no_fit_pyramid");
    {
        text_line& line = new_line();
        line.put("insns-unfitted quat_catmull_rom ").put(rotations).put(" ").put(target_name).put(" ");
        line.put(static_cast<long long>(b.worst));
        write(line);
        b.worst = 0;
    }

    // One degree-(n − 1) Bézier through a run of n keys: runs of 4 and of all 8.
    // Each segment of the curve fitted, as the loader fits a bezier_n channel.
    b.use(channel_type::scalar, interp::bezier_n);
    b.scalar_keys(interp::linear);
    b.prepare_bezier_n(key_count);
    b.variant("bezier_n", values, "8_keys");
    for (auto& t : b.tracks) {
        t.key_count = 4;
    }
    b.scalar_keys(interp::linear);
    b.prepare_bezier_n(4);
    b.variant("bezier_n", values, "4_keys");
    b.report("bezier_n", values);
}

// The example show's player, as the player image has it (show_player.hpp).
namespace tables = show_tables;

void bench_tick() {
    constexpr kr::player::rig_tables<q16_16> rig = tables::rig();
    kr::player::player_core<q16_16> player = kr::baremetal::show_player::make(rig);
    const std::int64_t max_ticks = (tables::show_end / 1'000'000 + 120) * rig.rate_hz;
    // Per state the player was in when the tick began: ticks, total, worst and where.
    constexpr int states = 7;
    std::uint64_t count[states]{}, total[states]{}, worst[states]{};
    std::int64_t worst_at[states]{};
    const std::uint64_t empty = instruction_counter::measure([] {});
    for (std::int64_t k = 0; k < max_ticks && !player.finished(); ++k) {
        const auto state = static_cast<int>(player.state());
        const micros now = tick_time(k, rig.rate_hz); // the board's clock, not the tick's work
        const std::uint64_t n = instruction_counter::measure([&] { player.tick(k, now); });
        const std::uint64_t work = n > empty ? n - empty : 0;
        ++count[state];
        total[state] += work;
        if (work > worst[state]) {
            worst[state] = work;
            worst_at[state] = k;
        }
    }
    // The figure is the worst tick of the whole run, whatever the state: a tick that primes the
    // look-ahead or starts homing is as late on the device as any playing tick.
    std::uint64_t overall = 0;
    for (int s = 0; s < states; ++s) {
        if (count[s] == 0) {
            continue;
        }
        const char* name = kr::player::to_string(static_cast<kr::player::player_state>(s));
        text_line& mean = new_line();
        mean.put("variant tick q16_16 ").put(target_name).put(" ").put(name).put("_mean_of_");
        mean.put(static_cast<long long>(count[s])).put("_ticks ").put(static_cast<long long>(total[s] / count[s]));
        write(mean);
        text_line& at = new_line();
        at.put("variant tick q16_16 ").put(target_name).put(" ").put(name).put("_worst_at_tick_");
        at.put(static_cast<long long>(worst_at[s])).put(" ").put(static_cast<long long>(worst[s]));
        write(at);
        overall = worst[s] > overall ? worst[s] : overall;
    }
    text_line& line = new_line();
    line.put("insns tick q16_16 ").put(target_name).put(" ").put(static_cast<long long>(overall));
    write(line);
}

// What the example show's tick is made of: each track's sample alone (mean over the play, one
// sample a tick, as the look-ahead takes them), printed as `part sample TRACK N`.
[[maybe_unused]] void bench_tick_parts() {
    const clip_view<q16_16> clip = tables::view();
    const std::int64_t ticks = tables::show_end * tables::rig().rate_hz / 1'000'000;
    static track_cursor cursor[1];
    static channel_sample<q16_16> out[1];
    for (std::size_t i = 0; i < clip.tracks.size(); ++i) {
        clip_view<q16_16> one = clip;
        one.tracks = clip.tracks.subspan(i, 1);
        cursor[0] = track_cursor{};
        std::uint64_t total = 0, worst = 0;
        for (std::int64_t k = 0; k < ticks; ++k) {
            const micros t = tick_time(k, tables::rig().rate_hz);
            const std::uint64_t n = instruction_counter::measure([&] { sample_clip<q16_16>(one, t, cursor, out); });
            total += n;
            worst = n > worst ? n : worst;
        }
        text_line& line = new_line();
        line.put("part sample track_").put(static_cast<long long>(i)).put(" mean ");
        line.put(static_cast<long long>(total / static_cast<std::uint64_t>(ticks)))
            .put(" worst ")
            .put(static_cast<long long>(worst));
        write(line);
    }
    // The envelope of each axis, its target following track 0 (the jaw) scaled into its range.
    constexpr kr::player::rig_tables<q16_16> rig = tables::rig();
    const q16_16 dt = from_double<q16_16>(1.0 / rig.rate_hz);
    for (std::size_t i = 0; i < rig.axes.size(); ++i) {
        const auto& a = rig.axes[i];
        motion_limiter<q16_16> limiter(a.limits, a.limits.min);
        clip_view<q16_16> one = clip;
        one.tracks = clip.tracks.subspan(0, 1);
        cursor[0] = track_cursor{};
        std::uint64_t total = 0, worst = 0, map_total = 0;
        for (std::int64_t k = 0; k < ticks; ++k) {
            sample_clip<q16_16>(one, tick_time(k, rig.rate_hz), cursor, out);
            const q16_16 target = a.limits.min + (a.limits.max - a.limits.min) * (out[0].scalar / q16_16(40));
            const q16_16 floor = target - q16_16(3), ceiling = target + q16_16(3);
            const std::uint64_t n =
                instruction_counter::measure([&] { (void)limiter.step(target, dt, floor, ceiling); });
            total += n;
            worst = n > worst ? n : worst;
            kr::player::mapped_register<q16_16> m{};
            map_total += instruction_counter::measure([&] { m = kr::player::map_register(a, limiter.position()); });
            asm volatile("" : : "r"(&m) : "memory");
        }
        text_line& line = new_line();
        line.put("part envelope axis_").put(static_cast<long long>(i)).put(" mean ");
        line.put(static_cast<long long>(total / static_cast<std::uint64_t>(ticks)))
            .put(" worst ")
            .put(static_cast<long long>(worst));
        line.put(" map mean ").put(static_cast<long long>(map_total / static_cast<std::uint64_t>(ticks)));
        write(line);
    }
    {
        clip_view<q16_16> one = clip;
        one.tracks = clip.tracks.subspan(3, 1);
        cursor[0] = track_cursor{};
        std::uint64_t total = 0;
        q16_16 pan(0);
        for (std::int64_t k = 0; k < ticks; ++k) {
            sample_clip<q16_16>(one, tick_time(k, rig.rate_hz), cursor, out);
            kr::player::pan_tilt_degrees<q16_16> d{};
            total += instruction_counter::measure(
                [&] { d = kr::player::pan_tilt_targets(rig.outputs[3], out[0].rot, pan); });
            pan = d.pan;
        }
        text_line& line = new_line();
        line.put("part pan_tilt_targets mean ").put(static_cast<long long>(total / static_cast<std::uint64_t>(ticks)));
        write(line);
        // Its parts, on the last orientation: the forward vector's two arctangents and its
        // hypotenuse (pan_tilt_from); the rest is its products and the degrees.
        const quat<q3_29> q = out[0].rot;
        q3_29 h{};
        const std::uint64_t hyp = instruction_counter::measure([&] { h = hypot(q.x, q.y); });
        q3_29 a{};
        const std::uint64_t at2 = instruction_counter::measure([&] { a = atan2(q.z, q.w); });
        asm volatile("" : : "r"(&h), "r"(&a) : "memory");
        text_line& parts = new_line();
        parts.put("part pan_tilt: hypot ").put(static_cast<long long>(hyp)).put(", atan2 ");
        parts.put(static_cast<long long>(at2)).put(" (twice)");
        write(parts);
    }
    {
        std::uint64_t total = 0;
        const auto& o = rig.outputs[2];
        for (int i = 0; i < 256; ++i) {
            q16_16 l{};
            total += instruction_counter::measure([&] { l = kr::player::led_level(o, q16_16::from_raw(i * 256)); });
            asm volatile("" : : "r"(&l) : "memory");
        }
        text_line& line = new_line();
        line.put("part led_level mean ").put(static_cast<long long>(total / 256));
        write(line);
    }
    const std::uint64_t empty = instruction_counter::measure([] {});
    text_line& line = new_line();
    line.put("part empty_measure ").put(static_cast<long long>(empty));
    write(line);
}

bench_clip<q16_16> g_fixed;
#if defined(__ARM_FP)
bench_clip<float> g_float;
#endif

} // namespace

void operator delete(void*) noexcept { kr::baremetal::semihost_exit(3); }
void operator delete(void*, std::size_t) noexcept { kr::baremetal::semihost_exit(3); }

int main() {
    paint_stack();
    instruction_counter::start();
    if (!instruction_counter::calibrate(500'000)) {
        text_line& line = new_line();
        line.put("FAIL: SysTick does not count instructions (")
            .put(static_cast<long long>(instruction_counter::milli_instructions_per_count()));
        line.put(" milli-instructions per count): run under qemu-system-arm -icount shift=0");
        write(line);
        return 2;
    }
    text_line& hello = new_line();
    hello.put("calibrated: ").put(static_cast<long long>(instruction_counter::milli_instructions_per_count()));
    hello.put(" milli-instructions per SysTick count on ").put(target_name);
    write(hello);
#if !defined(KR_INSNS_TICK_ONLY) // the profiling image (profile.py) runs the tick alone
    bench_kinds(g_fixed);
#if defined(__ARM_FP)
    bench_kinds(g_float);
#endif
    bench_tick_parts();
#endif
    bench_tick();
    check_stack();
    return 0;
}
