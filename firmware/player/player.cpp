#include "kr/firmware/player/player.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "kr/core/assert.hpp"

namespace kr::player {
namespace {

constexpr double unlimited = 1e15;

core::motion_limits<double> limits_of(const rig::register_target& t, bool unit_range) {
    core::motion_limits<double> l;
    l.min = t.limits.present ? t.limits.min : -unlimited;
    l.max = t.limits.present ? t.limits.max : unlimited;
    if (unit_range) { // RGB components live in [0, 1]
        l.min = std::max(l.min, 0.0);
        l.max = std::min(l.max, 1.0);
    }
    l.max_speed = t.max_speed;
    l.max_acceleration = t.max_acceleration;
    return l;
}

} // namespace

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

std::vector<unsigned> player::line_offsets(const rig::rig_model& rig, const std::string& device) {
    std::vector<unsigned> offsets;
    for (const rig::output_model& o : rig.outputs) {
        if (o.kind == rig::output_kind::line && o.device == device) {
            offsets.push_back(static_cast<unsigned>(o.line));
        }
    }
    return offsets;
}

player::player(const show::show_model& show, const rig::rig_model& rig, std::vector<output_sink*> sinks,
               triggers& inputs, const player_options& options, int rate_hz)
    : m_clip(show::build_clip<double>(show)), m_sinks(std::move(sinks)), m_inputs(inputs), m_options(options),
      m_rate_hz(rate_hz > 0 ? rate_hz : core::default_rate_hz), m_dt(1.0 / static_cast<double>(m_rate_hz)) {
    m_view = m_clip.view();
    m_cursors.resize(m_clip.tracks.size());
    m_samples.resize(m_clip.tracks.size());
    m_end_us = show::show_end(show);
    m_from_us = std::clamp<core::micros>(core::micros_from_seconds(options.from_s), 0, m_end_us);
    m_options.speed = options.speed > 0 ? options.speed : 1.0;

    for (const rig::device_model& d : rig.devices) {
        m_device_names.push_back(d.name);
        device_watch w;
        w.tolerance = static_cast<core::micros>(d.fault_after_ms) * 1000;
        w.policy = d.on_fault;
        m_watch.push_back(w);
    }
    m_sinks.resize(rig.devices.size(), nullptr);

    // Count first so that the bindings never move (axis_binding holds its limiter).
    for (const rig::output_model& o : rig.outputs) {
        output_binding b{&o, 0, 0, m_axes.size(), 0, 0, digital_output_state(o), 0, false};
        const auto name = std::find(m_clip.names.begin(), m_clip.names.end(), o.channel);
        // check_rig_against_show reports a missing channel to the user; reaching here with one
        // is a caller's bug, a programming error.
        KR_ASSERT(name != m_clip.names.end());
        b.track = static_cast<std::size_t>(name - m_clip.names.begin());
        const auto dev = std::find_if(rig.devices.begin(), rig.devices.end(),
                                      [&](const rig::device_model& d) { return d.name == o.device; });
        b.sink = static_cast<std::size_t>(dev - rig.devices.begin());
        auto add_axis = [&](const rig::register_target& t, const std::string& name_of_axis, bool unit_range) {
            axis_binding a;
            a.output = m_outputs.size();
            a.target = &t;
            a.limiter = core::motion_limiter<double>(limits_of(t, unit_range), t.has_safe ? t.safe : 0.0);
            a.known = t.has_safe;
            a.target_value = a.limiter.position();
            m_axes.push_back(a);
            m_axis_names.push_back(name_of_axis);
            ++b.axis_count;
        };
        switch (o.kind) {
        case rig::output_kind::reg: add_axis(o.target, o.channel, false); break;
        case rig::output_kind::rgb:
            add_axis(o.rgb[0], o.channel + ".r", true);
            add_axis(o.rgb[1], o.channel + ".g", true);
            add_axis(o.rgb[2], o.channel + ".b", true);
            break;
        case rig::output_kind::pan_tilt:
            add_axis(o.pan, o.channel + ".pan", false);
            add_axis(o.tilt, o.channel + ".tilt", false);
            break;
        case rig::output_kind::line: {
            const std::vector<unsigned> lines = line_offsets(rig, o.device);
            b.line_index = static_cast<std::size_t>(
                std::find(lines.begin(), lines.end(), static_cast<unsigned>(o.line)) - lines.begin());
            break;
        }
        case rig::output_kind::coil: break;
        }
        b.level = o.safe_level;
        m_outputs.push_back(b);
    }
}

core::micros player::tick_offset(std::int64_t ticks) const noexcept { return core::tick_time(ticks, m_rate_hz); }

void player::tick(std::int64_t k, core::micros now) noexcept {
    handle_inputs(k, now);
    watch_devices(now);
    switch (m_state) {
    case player_state::idle:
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
        if (axes_settled()) {
            m_state = player_state::playing;
            m_play_k0 = k + 1; // the next tick shows the first frame, where homing ended
        }
        return;
    case player_state::playing: {
        const double elapsed = m_options.speed * static_cast<double>(tick_offset(k - m_play_k0));
        const auto e = static_cast<core::micros>(std::llround(elapsed));
        const core::micros length = m_end_us - m_from_us;
        bool ended = false;
        if (length <= 0) {
            m_show_us = m_from_us;
            ended = true;
            m_plays = 1;
        } else {
            const core::micros play = e / length;
            if (m_options.loops != 0 && play >= m_options.loops) {
                m_show_us = m_end_us; // the last frame, exactly
                ended = true;
                m_plays = static_cast<std::uint32_t>(m_options.loops);
            } else {
                m_show_us = m_from_us + e % length;
                m_plays = static_cast<std::uint32_t>(play);
            }
        }
        sample_at(m_show_us);
        targets_from_samples();
        move_axes();
        write_outputs(now, false);
        publish_all();
        if (ended && !m_options.hold_at_end) {
            enter_stopping(stop_reason::show_end);
        }
        return;
    }
    case player_state::stopping:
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

void player::handle_inputs(std::int64_t k, core::micros now) noexcept {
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
    if (m_state == player_state::idle) {
        const bool automatic = !m_inputs.bound(trigger_role::start) && !m_started_once;
        if (ev.start || m_start_requested || automatic) {
            enter_homing(k, now);
        }
        m_start_requested = false;
    }
}

void player::watch_devices(core::micros now) noexcept {
    for (std::size_t i = 0; i < m_sinks.size(); ++i) {
        if (m_sinks[i] == nullptr) {
            continue;
        }
        device_watch& w = m_watch[i];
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
        if (!w.lost && now - w.last_progress > w.tolerance) {
            w.lost = true;
            ++w.losses;
            if (w.policy == rig::fault_policy::stop_all &&
                (m_state == player_state::homing || m_state == player_state::playing)) {
                enter_stopping(stop_reason::fault);
            } else if (w.policy == rig::fault_policy::stop_all && m_state == player_state::stopping) {
                m_reason = stop_reason::fault;
            }
        }
    }
}

void player::enter_homing(std::int64_t, core::micros now) noexcept {
    m_started_once = true;
    m_reason = stop_reason::none;
    m_show_us = m_from_us;
    m_plays = 0;
    sample_at(m_from_us);
    targets_from_samples();
    for (axis_binding& a : m_axes) {
        if (!a.known) {
            // Where an axis is at power-up is unknown without a safe pose: it starts at the
            // first frame (docs/player.md says to give "safe" to get a homing ramp).
            a.limiter.reset(a.target_value);
            a.known = true;
        }
    }
    for (device_watch& w : m_watch) {
        w.last_progress = now; // a fresh tolerance for every device
        w.lost = false;
    }
    m_state = player_state::homing;
}

void player::enter_stopping(stop_reason why) noexcept {
    m_reason = why;
    targets_safe();
    m_state = player_state::stopping;
}

void player::enter_estop() noexcept {
    ++m_estop_trips;
    m_reason = stop_reason::estop;
    m_state = player_state::estop;
    for (axis_binding& a : m_axes) {
        if (m_outputs[a.output].model->estop == rig::estop_action::safe && a.target->has_safe) {
            a.limiter.reset(a.target->safe); // at once: an e-stop does not ramp
            a.target_value = a.target->safe;
        } else {
            a.limiter.reset(a.limiter.position()); // hold (or off): stopped where it is
            a.target_value = a.limiter.position();
        }
    }
}

void player::sample_at(core::micros show_us) noexcept {
    core::sample_clip<double>(m_view, show_us, std::span<core::track_cursor>(m_cursors),
                              std::span<core::channel_sample<double>>(m_samples));
}

void player::targets_from_samples() noexcept {
    for (output_binding& o : m_outputs) {
        const core::channel_sample<double>& s = m_samples[o.track];
        switch (o.model->kind) {
        case rig::output_kind::reg: m_axes[o.first_axis].target_value = s.scalar; break;
        case rig::output_kind::rgb:
            m_axes[o.first_axis].target_value = s.vec.x;
            m_axes[o.first_axis + 1].target_value = s.vec.y;
            m_axes[o.first_axis + 2].target_value = s.vec.z;
            break;
        case rig::output_kind::pan_tilt: {
            // Continuous relative to where the pan is, so the head never swings the long way.
            axis_binding& pan = m_axes[o.first_axis];
            const pan_tilt_degrees a = pan_tilt_targets(*o.model, s.rot, pan.limiter.position());
            pan.target_value = a.pan;
            m_axes[o.first_axis + 1].target_value = a.tilt;
            break;
        }
        case rig::output_kind::coil:
        case rig::output_kind::line: o.digital_value = s.scalar; break;
        }
    }
}

void player::targets_safe() noexcept {
    for (axis_binding& a : m_axes) {
        a.target_value = a.target->has_safe ? a.target->safe : a.limiter.position();
    }
}

void player::move_axes() noexcept {
    for (axis_binding& a : m_axes) {
        (void)a.limiter.step(a.target_value, m_dt);
    }
}

bool player::axes_settled() const noexcept {
    for (const axis_binding& a : m_axes) {
        const auto& l = a.limiter.limits();
        const double target = std::clamp(a.target_value, l.min, l.max);
        if (a.limiter.position() != target || a.limiter.velocity() != 0.0) {
            return false;
        }
    }
    return true;
}

void player::begin_frames() noexcept {
    for (output_sink* s : m_sinks) {
        if (s != nullptr) {
            s->begin_frame();
        }
    }
}

void player::put_level(output_sink& sink, const output_binding& o) noexcept {
    if (o.model->kind == rig::output_kind::coil) {
        sink.set_coil(static_cast<std::uint8_t>(o.model->target.unit), static_cast<std::uint16_t>(o.model->coil),
                      o.level);
    } else {
        sink.set_line(o.line_index, o.level);
    }
}

void player::put_words(output_sink& sink, const axis_binding& a) noexcept {
    const auto unit = static_cast<std::uint8_t>(a.target->unit);
    const auto address = static_cast<std::uint16_t>(a.target->address);
    sink.set_register(unit, address, a.written.words.word[0]);
    if (a.written.words.count == 2) {
        sink.set_register(unit, static_cast<std::uint16_t>(address + 1), a.written.words.word[1]);
    }
}

bool player::is_digital(const output_binding& o) noexcept {
    return o.model->kind == rig::output_kind::coil || o.model->kind == rig::output_kind::line;
}

void player::write_outputs(core::micros now, bool digital_safe) noexcept {
    begin_frames();
    for (axis_binding& a : m_axes) {
        a.written = map_axis(a);
    }
    for (output_binding& o : m_outputs) {
        output_sink* sink = m_sinks[o.sink];
        if (sink == nullptr) {
            continue;
        }
        if (is_digital(o)) {
            const double big = std::numeric_limits<double>::max();
            const double value = digital_safe ? (o.model->safe_level ? big : -big) : o.digital_value;
            o.level = o.digital.update(value, now);
            put_level(*sink, o);
            continue;
        }
        for (std::size_t i = 0; i < o.axis_count; ++i) {
            put_words(*sink, m_axes[o.first_axis + i]);
        }
    }
}

void player::write_estop_outputs() noexcept {
    begin_frames();
    for (output_binding& o : m_outputs) {
        output_sink* sink = m_sinks[o.sink];
        if (sink == nullptr) {
            continue;
        }
        const rig::estop_action action = o.model->estop;
        if (is_digital(o)) {
            if (action == rig::estop_action::off) {
                o.level = false;
            } else if (action == rig::estop_action::safe) {
                o.level = o.model->safe_level;
            }
            put_level(*sink, o);
            continue;
        }
        for (std::size_t i = 0; i < o.axis_count; ++i) {
            axis_binding& a = m_axes[o.first_axis + i];
            a.written = action == rig::estop_action::off ? off_words(*a.target) : map_axis(a);
            put_words(*sink, a);
        }
    }
}

mapped_register player::map_axis(const axis_binding& a) const noexcept {
    const output_binding& o = m_outputs[a.output];
    if (o.model->kind == rig::output_kind::rgb) {
        const auto component = static_cast<std::size_t>(a.target - o.model->rgb.data());
        return map_rgb_component(*o.model, component, a.limiter.position());
    }
    return map_register(*a.target, a.limiter.position());
}

void player::publish_all() noexcept {
    for (output_sink* s : m_sinks) {
        if (s != nullptr) {
            s->publish();
        }
    }
}

axis_status player::axis(std::size_t i) const noexcept {
    const axis_binding& a = m_axes[i];
    return {a.limiter.position(), a.limiter.velocity(), a.limiter.counters()};
}

axis_detail player::detail(std::size_t i) const noexcept {
    const axis_binding& a = m_axes[i];
    return {a.target_value, a.limiter.position(),
            hal::modbus::decode(a.written.words, a.target->format, a.target->order), a.output};
}

digital_detail player::digital(std::size_t output) const noexcept {
    const output_binding& o = m_outputs[output];
    return {o.digital_value, o.level};
}

device_status player::device(std::size_t i) const noexcept {
    device_status d;
    if (i < m_sinks.size() && m_sinks[i] != nullptr) {
        d.frames = m_sinks[i]->counters();
    }
    if (i < m_watch.size()) {
        d.lost = m_watch[i].lost;
        d.losses = m_watch[i].losses;
    }
    return d;
}

void player::release_devices() noexcept {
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

} // namespace kr::player
