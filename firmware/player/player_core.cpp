#include "kr/firmware/player/player_core.hpp"

#include <cmath>
#include <new>

namespace kr::player {

const char* to_string(player_state s) noexcept {
    switch (s) {
    case player_state::idle: return "idle";
    case player_state::homing: return "homing";
    case player_state::playing: return "playing";
    case player_state::stopping: return "stopping";
    case player_state::estop: return "estop";
    case player_state::fault: return "fault";
    case player_state::done: return "done";
    }
    return "?";
}

const char* to_string(stop_reason r) noexcept {
    switch (r) {
    case stop_reason::none: return "none";
    case stop_reason::show_end: return "show end";
    case stop_reason::stop_input: return "stop input";
    case stop_reason::requested: return "stop requested";
    case stop_reason::fault: return "device fault";
    case stop_reason::estop: return "e-stop";
    }
    return "?";
}

template <typename T>
player_core<T>::player_core(core::clip_view<T> clip, core::micros show_end, const rig_tables<T>& rig,
                            player_memory<T> memory, std::span<output_sink* const> sinks, triggers& inputs,
                            const player_options& options) noexcept
    : m_clip(clip), m_rig(rig), m_memory(memory), m_sinks(sinks), m_inputs(inputs), m_options(options),
      m_rate_hz(rig.rate_hz > 0 ? rig.rate_hz : core::default_rate_hz),
      m_dt(core::from_double<T>(1.0 / static_cast<double>(m_rate_hz))),
      m_whole_us_per_tick(1'000'000 % m_rate_hz == 0 ? 1'000'000 / m_rate_hz : 0), m_end_us(show_end) {
    const core::micros from = core::micros_from_seconds(options.from_s);
    m_from_us = from < 0 ? 0 : (from > m_end_us ? m_end_us : from);
    m_options.speed = options.speed > 0 ? options.speed : 1.0;
    m_unit_speed = m_options.speed == 1.0;
    for (std::size_t i = 0; i < m_rig.axes.size(); ++i) {
        const axis_entry<T>& a = m_rig.axes[i];
        axis_state<T>& s = m_memory.axes[i];
        s.limiter = core::motion_limiter<T>(a.limits, a.has_safe ? a.safe : T(0));
        s.known = a.has_safe;
        s.target = s.limiter.position();
    }
    for (std::size_t i = 0; i < m_rig.outputs.size(); ++i) {
        m_memory.outputs[i].digital = digital_output_state<T>(m_rig.outputs[i]);
        m_memory.outputs[i].level = m_rig.outputs[i].safe_level;
    }
    const std::size_t ring = static_cast<std::size_t>(m_rig.horizon) + 1;
    for (std::size_t i = 0; i < m_memory.lookahead.size(); ++i) {
        if ((i + 1) * ring <= m_memory.lookahead_storage.size()) {
            m_memory.lookahead[i] = core::lookahead_ring<T>(m_memory.lookahead_storage.subspan(i * ring, ring));
        }
    }
    hold_targets();
}

template <typename T>
void player_core<T>::hold_targets() noexcept {
    for (axis_state<T>& a : m_memory.axes) {
        a.floor = a.ceiling = a.target;
    }
}

template <typename T>
typename player_core<T>::show_timing player_core<T>::playing_time(std::int64_t j) const noexcept {
    core::micros e = 0;
    if (m_timebase != nullptr) {
        e = m_timebase->elapsed(j - m_play_k0);
    } else {
        // A rate that divides a second (100 Hz, 1 kHz) needs no 64-bit division (a call of
        // hundreds of instructions on a Cortex-M0): the same microseconds, by a product.
        const std::int64_t ticks = j - m_play_k0;
        const core::micros offset =
            m_whole_us_per_tick > 0 ? ticks * m_whole_us_per_tick : core::tick_time(ticks, m_rate_hz);
        // Speed 1 stays in integers (no floating point on a microcontroller's tick, not even
        // the comparison: a soft-float call on a Cortex-M0).
        e = m_unit_speed ? offset
                         : static_cast<core::micros>(std::llround(m_options.speed * static_cast<double>(offset)));
    }
    const core::micros length = m_end_us - m_from_us;
    if (length <= 0) {
        return {m_from_us, e, true, 1};
    }
    if (e >= 0 && e < length) { // the first play: no division
        return {m_from_us + e, e, false, 0};
    }
    const core::micros play = e / length;
    if (m_options.loops != 0 && play >= m_options.loops) {
        return {m_end_us, e, true, static_cast<std::uint32_t>(m_options.loops)}; // the last frame, exactly
    }
    return {m_from_us + e % length, e, false, static_cast<std::uint32_t>(play)};
}

template <typename T>
void player_core<T>::future_targets(std::int64_t j, std::size_t ahead, bool push) noexcept {
    const std::size_t axes = m_memory.axes.size();
    if (m_memory.lookahead.size() < axes + m_rig.outputs.size() || m_memory.lookahead.empty() ||
        m_memory.lookahead[0].size() == 0) {
        return;
    }
    auto ring = [&](std::size_t slot) -> core::lookahead_ring<T>& { return m_memory.lookahead[slot]; };
    auto put = [&](std::size_t slot, T v) {
        if (push) {
            ring(slot).advance(v);
        } else {
            ring(slot).set(ahead, v);
        }
    };
    // What the slot holds for the tick before j (the pan's continuity follows it).
    auto before = [&](std::size_t slot) {
        if (push) {
            return ring(slot).newest();
        }
        return ahead == 0 ? (slot < axes ? m_memory.axes[slot].limiter.position() : T(0)) : ring(slot).at(ahead - 1);
    };
    const show_timing t = playing_time(j);
    if (t.ended && playing_time(j - 1).ended && !m_options.hold_at_end) {
        // After the last frame the stop ramp: to the safe pose, or staying where it is.
        for (std::size_t i = 0; i < axes; ++i) {
            put(i, m_rig.axes[i].has_safe ? m_rig.axes[i].safe : before(i));
        }
        for (std::size_t o = 0; o < m_rig.outputs.size(); ++o) {
            put(axes + o, before(axes + o));
        }
        return;
    }
    sample_at(t.show_us);
    route_samples([&](std::size_t axis, T v) { put(axis, v); }, [&](std::size_t o, T v) { put(axes + o, v); }, before);
}

template <typename T>
void player_core<T>::prime_lookahead(std::int64_t k) noexcept {
    for (std::size_t ahead = 0; ahead <= m_rig.horizon; ++ahead) {
        future_targets(k + static_cast<std::int64_t>(ahead), ahead, false);
    }
    m_primed = true;
}

// The coming play's first look-ahead targets, while homing: a few a tick, so that the first
// playing tick does not sample the whole horizon at once (28 samples of every track in the
// example show — the worst tick on a Cortex-M0 by far). Without a timebase a tick's show time
// depends only on its distance from the play's first tick, so the targets of the play's ticks
// 0 … horizon are known before that first tick is. With a timebase they are not (its clock
// decides), and the first playing tick samples them all as before.
template <typename T>
void player_core<T>::prefill_lookahead() noexcept {
    const std::size_t full = static_cast<std::size_t>(m_rig.horizon) + 1;
    if (m_timebase != nullptr || m_memory.lookahead.empty() || m_memory.lookahead[0].size() == 0) {
        return;
    }
    m_play_k0 = 0; // provisional: only distances from it count (playing_time)
    for (std::size_t n = 0; n < prefill_per_tick && m_prefilled < full; ++n, ++m_prefilled) {
        future_targets(static_cast<std::int64_t>(m_prefilled), m_prefilled, false);
    }
}

template <typename T>
bool player_core<T>::prefill_complete() const noexcept {
    return m_timebase != nullptr || m_memory.lookahead.empty() || m_memory.lookahead[0].size() == 0 ||
           m_prefilled >= static_cast<std::size_t>(m_rig.horizon) + 1;
}

template <typename T>
void player_core<T>::tick(std::int64_t k, core::micros now) noexcept {
    handle_inputs(now);
    watch_devices(now);
    switch (m_state) {
    case player_state::idle:
        if (m_park_pending) {
            m_park_pending = false;
            write_park_outputs();
            publish_all();
        }
        return;
    case player_state::done:
    case player_state::fault: return; // nothing is driven
    case player_state::estop:
        write_estop_outputs();
        publish_all();
        return;
    case player_state::homing:
        move_axes();
        write_outputs(now, true);
        publish_all();
        prefill_lookahead();
        // Uncued, the next tick shows the first frame, where homing ended (and the look-ahead
        // is filled: at most horizon / prefill_per_tick ticks). Cued, the first frame is the
        // cue's tick: homing holds the first frame until the tick before it, and a cue it has
        // not made by then starts the show on time all the same.
        if (m_cued ? k + 1 >= m_cue_k : axes_settled() && prefill_complete()) {
            m_state = player_state::playing;
            m_play_k0 = m_cued ? m_cue_k : k + 1;
            m_cued = false;
            m_primed = false;
            if (m_timebase == nullptr && m_prefilled > 0) {
                // The first entry's pan continued from where the axis was when it was sampled:
                // sampled again from where homing left it, a different turn of the pan would
                // change every entry after it — then the look-ahead is sampled afresh.
                std::size_t same = 0;
                const std::size_t slots = m_memory.lookahead.size();
                T kept[max_prefill_check_slots];
                for (std::size_t i = 0; i < slots && i < max_prefill_check_slots; ++i) {
                    kept[i] = m_memory.lookahead[i].at(0);
                }
                future_targets(m_play_k0, 0, false);
                for (std::size_t i = 0; i < slots && i < max_prefill_check_slots; ++i) {
                    same += kept[i] == m_memory.lookahead[i].at(0) ? 1 : 0;
                }
                if (same == slots && prefill_complete()) {
                    m_primed = true;
                }
            }
            m_prefilled = 0;
        }
        return;
    case player_state::playing: {
        if (m_timebase != nullptr && m_timebase->generation() != m_timebase_generation) {
            m_timebase_generation = m_timebase->generation();
            m_primed = false; // the timebase jumped: the look-ahead's times are no longer the play's
        }
        if (!m_primed) {
            prime_lookahead(k);
            ++m_lookahead_primes;
        }
        const show_timing now_t = playing_time(k);
        m_show_us = now_t.show_us;
        m_elapsed_us = now_t.elapsed;
        m_plays = now_t.plays;
        const std::size_t axes = m_memory.axes.size();
        const bool looking = m_memory.lookahead.size() >= axes + m_rig.outputs.size() && !m_memory.lookahead.empty() &&
                             m_memory.lookahead[0].size() > 0;
        if (looking) {
            for (std::size_t i = 0; i < axes; ++i) {
                axis_state<T>& a = m_memory.axes[i];
                const core::lookahead_ring<T>& ring = m_memory.lookahead[i];
                a.target = ring.now();
                const std::size_t n = m_rig.axes[i].lookahead < ring.size() ? m_rig.axes[i].lookahead : ring.size() - 1;
                ring.bounds(n, a.floor, a.ceiling);
            }
            for (std::size_t o = 0; o < m_rig.outputs.size(); ++o) {
                m_memory.outputs[o].value = m_memory.lookahead[axes + o].now();
            }
        } else { // no look-ahead memory: the present only
            sample_at(m_show_us);
            targets_from_samples();
            hold_targets();
        }
        apply_aims(now);
        move_axes();
        write_outputs(now, false);
        publish_all();
        // The look-ahead moves on: the targets of the tick `horizon` after the next.
        future_targets(k + static_cast<std::int64_t>(m_rig.horizon) + 1, 0, true);
        if (now_t.ended && !m_options.hold_at_end) {
            // The stop ramp starts next tick: this tick's targets (the last frame) stay visible.
            m_state = player_state::stopping;
            m_reason = stop_reason::show_end;
            m_stop_targets_pending = true;
        }
        return;
    }
    case player_state::stopping:
        if (m_stop_targets_pending) {
            m_stop_targets_pending = false;
            targets_safe(m_reason == stop_reason::show_end);
            hold_targets();
        }
        move_axes();
        write_outputs(now, true);
        publish_all();
        if (axes_settled()) {
            if (m_reason == stop_reason::fault) {
                m_state = player_state::fault;
            } else if (m_reason == stop_reason::requested || !m_inputs.bound(trigger_role::start)) {
                m_state = player_state::done;
            } else {
                m_state = player_state::idle; // wait for the next start
            }
        }
        return;
    }
}

template <typename T>
void player_core<T>::handle_inputs(core::micros now) noexcept {
    const trigger_events ev = m_inputs.poll();
    if (finished()) {
        return;
    }
    if (ev.estop && m_state != player_state::estop) {
        enter_estop();
    }
    if (m_state == player_state::estop) {
        if (m_stop_requested) {
            m_state = player_state::done; // e-stop outputs stay as they are; the reason stays e-stop
        } else if (ev.reset && !ev.estop_active) {
            m_state = player_state::idle;
            m_reason = stop_reason::none;
            // Without a start input, a reset is the only way to go on: it starts the show again.
            m_start_requested = !m_inputs.bound(trigger_role::start);
        }
        return;
    }
    if (m_stop_requested) {
        if (m_state == player_state::idle) {
            m_state = player_state::done;
            m_reason = stop_reason::requested;
            return;
        }
        if (m_state == player_state::stopping) {
            if (m_reason != stop_reason::fault) {
                m_reason = stop_reason::requested; // finish the ramp, then end
            }
        } else {
            enter_stopping(stop_reason::requested);
        }
        return;
    }
    if (ev.stop && (m_state == player_state::homing || m_state == player_state::playing)) {
        enter_stopping(stop_reason::stop_input);
        return;
    }
    if (m_state == player_state::idle && !m_parked) {
        const bool automatic = !m_inputs.bound(trigger_role::start) && !m_started_once;
        if (ev.start || m_start_requested || automatic) {
            enter_homing(now);
        }
        m_start_requested = false;
    }
}

template <typename T>
void player_core<T>::watch_devices(core::micros now) noexcept {
    for (std::size_t i = 0; i < m_sinks.size() && i < m_rig.devices.size(); ++i) {
        if (m_sinks[i] == nullptr) {
            continue;
        }
        device_watch& w = m_memory.devices[i];
        const sink_counters c = m_sinks[i]->counters();
        if (c.written != w.written) {
            w.written = c.written;
            w.published = c.published;
            w.last_progress = now;
            w.lost = false;
            continue;
        }
        if (c.published == w.published) {
            continue; // nothing asked of it since it last wrote (idle, or released)
        }
        const device_entry& d = m_rig.devices[i];
        if (!w.lost && now - w.last_progress > d.fault_after) {
            w.lost = true;
            ++w.losses;
            if (d.on_fault == device_fault_policy::stop_all &&
                (m_state == player_state::homing || m_state == player_state::playing)) {
                enter_stopping(stop_reason::fault);
            } else if (d.on_fault == device_fault_policy::stop_all && m_state == player_state::stopping) {
                m_reason = stop_reason::fault;
            }
        }
    }
}

template <typename T>
void player_core<T>::enter_homing(core::micros now) noexcept {
    m_started_once = true;
    m_stop_targets_pending = false;
    m_reason = stop_reason::none;
    m_show_us = m_from_us;
    m_elapsed_us = 0;
    m_plays = 0;
    sample_at(m_from_us);
    targets_from_samples();
    m_primed = false;
    m_prefilled = 0;
    for (axis_state<T>& a : m_memory.axes) {
        if (!a.known) {
            // Where an axis is at power-up is unknown without a safe pose: it starts at the
            // first frame (docs/player.md says to give "safe" to get a homing ramp).
            a.limiter.reset(a.target);
            a.known = true;
        }
    }
    for (device_watch& w : m_memory.devices) {
        w.last_progress = now; // a fresh tolerance for every device
        w.lost = false;
    }
    hold_targets();
    m_state = player_state::homing;
}

template <typename T>
void player_core<T>::enter_stopping(stop_reason why) noexcept {
    m_reason = why;
    m_cued = false; // a cued play stopped before its cue never starts
    m_stop_targets_pending = false;
    targets_safe(why == stop_reason::show_end);
    hold_targets();
    m_state = player_state::stopping;
}

template <typename T>
void player_core<T>::enter_estop() noexcept {
    ++m_estop_trips;
    m_cued = false;
    m_stop_targets_pending = false;
    m_reason = stop_reason::estop;
    m_state = player_state::estop;
    for (std::size_t i = 0; i < m_rig.axes.size(); ++i) {
        const axis_entry<T>& entry = m_rig.axes[i];
        axis_state<T>& a = m_memory.axes[i];
        if (m_rig.outputs[entry.output].estop == estop_response::safe && entry.has_safe) {
            a.limiter.reset(entry.safe); // at once: an e-stop does not ramp
            a.target = entry.safe;
        } else {
            a.limiter.reset(a.limiter.position()); // hold (or off): stopped where it is
            a.target = a.limiter.position();
        }
    }
    hold_targets();
}

template <typename T>
void player_core<T>::sample_at(core::micros show_us) noexcept {
    core::sample_clip<T>(m_clip, show_us, m_memory.cursors, m_memory.samples);
    m_sampled_us = show_us;
}

template <typename T>
template <typename PutAxis, typename PutOutput, typename PanNow>
void player_core<T>::route_samples(PutAxis put_axis, PutOutput put_output, PanNow pan_now) const noexcept {
    for (std::size_t i = 0; i < m_rig.outputs.size(); ++i) {
        const output_entry<T>& o = m_rig.outputs[i];
        const core::channel_sample<T>& s = m_memory.samples[o.track];
        const std::size_t first = o.first_axis;
        T digital = T(0);
        switch (o.type) {
        case output_type::reg: put_axis(first, s.scalar); break;
        case output_type::rgb:
            put_axis(first, s.vec.x);
            put_axis(first + 1, s.vec.y);
            put_axis(first + 2, s.vec.z);
            break;
        case output_type::pan_tilt: {
            // Continuous relative to the pan before it, so the head never swings the long way.
            const pan_tilt_degrees<T> a = pan_tilt_targets(o, s.rot, pan_now(first));
            put_axis(first, a.pan);
            put_axis(first + 1, a.tilt);
            break;
        }
        case output_type::coil:
        case output_type::line: digital = s.scalar; break;
        }
        put_output(i, digital);
    }
}

template <typename T>
void player_core<T>::targets_from_samples() noexcept {
    route_samples([&](std::size_t axis, T v) { m_memory.axes[axis].target = v; },
                  [&](std::size_t o, T v) { m_memory.outputs[o].value = v; },
                  [&](std::size_t axis) { return m_memory.axes[axis].limiter.position(); });
}

template <typename T>
void player_core<T>::targets_safe(bool at_show_end) noexcept {
    for (std::size_t i = 0; i < m_rig.axes.size(); ++i) {
        axis_state<T>& a = m_memory.axes[i];
        if (m_rig.axes[i].has_safe) {
            a.target = m_rig.axes[i].safe;
        } else if (!at_show_end) {
            // No safe pose: it stops where braking at its acceleration limit takes it.
            a.target = a.limiter.stopping_point(m_dt);
        } // at the show's end it settles on the last frame (its target now)
    }
}

// A live pan-tilt's aim, blended with the show's targets: weight = blended ticks / the blend's
// ticks, one tick more each tick while the aim lasts, one less after. While any of it is in,
// the targets are held (floor = ceiling = target): where a point from outside goes next is not
// known ahead, so the envelope brakes for the target itself.
template <typename T>
void player_core<T>::apply_aims(core::micros now) noexcept {
    for (std::size_t o = 0; o < m_rig.outputs.size(); ++o) {
        const output_entry<T>& e = m_rig.outputs[o];
        if (!e.live || e.axis_count < 2) {
            continue;
        }
        output_state<T>& s = m_memory.outputs[o];
        const auto ticks = static_cast<std::int32_t>(e.blend * m_rate_hz / 1'000'000);
        const std::int32_t full = ticks > 0 ? ticks : 1;
        s.blended_ticks += now < s.aim_until ? 1 : -1;
        s.blended_ticks = s.blended_ticks < 0 ? 0 : (s.blended_ticks > full ? full : s.blended_ticks);
        if (s.blended_ticks == 0) {
            continue;
        }
        const T weight = T(s.blended_ticks) / T(full);
        axis_state<T>& pan = m_memory.axes[e.first_axis];
        axis_state<T>& tilt = m_memory.axes[e.first_axis + 1];
        const pan_tilt_degrees<T> live = pan_tilt_targets(e, s.aim, pan.limiter.position());
        pan.target = pan.target + (live.pan - pan.target) * weight;
        tilt.target = tilt.target + (live.tilt - tilt.target) * weight;
        pan.floor = pan.ceiling = pan.target;
        tilt.floor = tilt.ceiling = tilt.target;
    }
}

template <typename T>
void player_core<T>::move_axes() noexcept {
    for (axis_state<T>& a : m_memory.axes) {
        (void)a.limiter.step(a.target, m_dt, a.floor, a.ceiling);
    }
}

template <typename T>
bool player_core<T>::axes_settled() const noexcept {
    for (const axis_state<T>& a : m_memory.axes) {
        const auto& l = a.limiter.limits();
        const T target = a.target < l.min ? l.min : (l.max < a.target ? l.max : a.target);
        if (a.limiter.position() != target || a.limiter.velocity() != T(0)) {
            return false;
        }
    }
    return true;
}

template <typename T>
void player_core<T>::begin_frames() noexcept {
    for (output_sink* s : m_sinks) {
        if (s != nullptr) {
            s->begin_frame();
        }
    }
}

template <typename T>
void player_core<T>::put_level(output_sink& sink, const output_entry<T>& o, bool level) noexcept {
    if (o.type == output_type::coil) {
        sink.set_coil(o.coil_unit, o.coil, level);
    } else {
        sink.set_line(o.line_index, level);
    }
}

template <typename T>
void player_core<T>::put_words(output_sink& sink, const axis_entry<T>& a,
                               const hal::modbus::encoded_words& w) noexcept {
    sink.set_register(a.unit, a.address, w.word[0]);
    if (w.count == 2) {
        sink.set_register(a.unit, static_cast<std::uint16_t>(a.address + 1), w.word[1]);
    }
}

namespace {
constexpr bool is_digital(output_type t) noexcept { return t == output_type::coil || t == output_type::line; }
} // namespace

// One frame to every device: each line or coil at the level `level_of(i, output)` decides, each
// axis whose `axis_words(a)` leaves its words in `written` (false: that axis is left alone).
template <typename T>
template <typename LevelOf, typename AxisWords>
void player_core<T>::write_frame(LevelOf level_of, AxisWords axis_words) noexcept {
    begin_frames();
    for (std::size_t i = 0; i < m_rig.outputs.size(); ++i) {
        const output_entry<T>& o = m_rig.outputs[i];
        output_sink* sink = m_sinks[o.device];
        if (sink == nullptr) {
            continue;
        }
        if (is_digital(o.type)) {
            put_level(*sink, o, level_of(i, o));
            continue;
        }
        for (std::size_t a = o.first_axis; a < static_cast<std::size_t>(o.first_axis + o.axis_count); ++a) {
            if (axis_words(a)) {
                put_words(*sink, m_rig.axes[a], m_memory.axes[a].written.words);
            }
        }
    }
}

template <typename T>
void player_core<T>::write_outputs(core::micros now, bool digital_safe) noexcept {
    for (std::size_t i = 0; i < m_memory.axes.size(); ++i) {
        // Every axis, also one whose device is not open. Built where it is kept (a prvalue
        // initialises the placement directly): an assignment copies it through a memcpy call
        // on the M0, every output every tick. mapped_register is trivially destructible.
        static_assert(std::is_trivially_destructible_v<mapped_register<T>>);
        ::new (&m_memory.axes[i].written) mapped_register<T>(map_axis(i));
    }
    write_frame(
        [&](std::size_t i, const output_entry<T>& o) {
            output_state<T>& s = m_memory.outputs[i];
            s.level = digital_safe ? s.digital.update_level(o.safe_level, now) : s.digital.update(s.value, now);
            return s.level;
        },
        [](std::size_t) { return true; });
}

template <typename T>
void player_core<T>::write_park_outputs() noexcept {
    write_frame([](std::size_t, const output_entry<T>& o) { return o.safe_level; },
                [&](std::size_t a) {
                    if (!m_rig.axes[a].has_safe) {
                        return false; // where one without a safe pose is, nobody knows: left alone
                    }
                    m_memory.axes[a].written = map_axis(a);
                    return true;
                });
}

template <typename T>
void player_core<T>::write_estop_outputs() noexcept {
    write_frame(
        [&](std::size_t i, const output_entry<T>& o) {
            output_state<T>& s = m_memory.outputs[i];
            if (o.estop == estop_response::off) {
                s.level = false;
            } else if (o.estop == estop_response::safe) {
                s.level = o.safe_level;
            }
            return s.level;
        },
        [&](std::size_t a) {
            const estop_response r = m_rig.outputs[m_rig.axes[a].output].estop;
            m_memory.axes[a].written = r == estop_response::off ? off_words(m_rig.axes[a]) : map_axis(a);
            return true;
        });
}

template <typename T>
mapped_register<T> player_core<T>::map_axis(std::size_t i) const noexcept {
    const axis_entry<T>& a = m_rig.axes[i];
    const output_entry<T>& o = m_rig.outputs[a.output];
    const T position = m_memory.axes[i].limiter.position();
    if (o.led) {
        return map_rgb_component(o, a, position);
    }
    return map_register(a, position);
}

template <typename T>
void player_core<T>::publish_all() noexcept {
    for (output_sink* s : m_sinks) {
        if (s != nullptr) {
            s->publish();
        }
    }
}

template <typename T>
void player_core<T>::release_devices() noexcept {
    for (std::size_t i = 0; i < m_sinks.size(); ++i) {
        if (m_sinks[i] == nullptr) {
            continue;
        }
        bool first = true;
        for (std::size_t j = 0; j < i; ++j) {
            first = first && m_sinks[j] != m_sinks[i];
        }
        if (first) {
            m_sinks[i]->release();
        }
    }
}

#if !defined(KR_FIXED_POINT_ONLY)
template class player_core<double>;
#endif
template class player_core<core::q16_16>;

} // namespace kr::player
