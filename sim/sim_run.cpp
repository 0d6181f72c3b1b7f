#include "kr/sim/sim_run.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "kr/sim/actuator_models.hpp"
#include "kr/hal/posix/posix_clock.hpp"
#include "kr/hal/sim/sim_clock.hpp"
#include "kr/firmware/boards/linux/simulated_device.hpp"

namespace kr::sim {
namespace {

double range_of(const rig::register_target& t) {
    if (t.limits.present && t.limits.max > t.limits.min) {
        return t.limits.max - t.limits.min;
    }
    return std::abs(t.map.in1 - t.map.in0);
}

double show_length(const show::show_model& show) {
    double end = 0;
    for (const auto& ch : show.channels) {
        end = std::max(end, ch.keys.back().t);
    }
    return end;
}

} // namespace

rig::rig_model default_rig(const show::show_model& show) {
    rig::rig_model rig;
    rig.devices.push_back({});
    rig.devices[0].name = "sim";
    int address = 0;
    for (const auto& ch : show.channels) {
        rig::output_model o;
        o.channel = ch.name;
        o.device = "sim";
        auto as_f32 = [&](rig::register_target& t) {
            t.format = hal::modbus::register_format::f32;
            t.address = address;
            address += 2;
        };
        switch (ch.type) {
        case core::channel_type::scalar:
            o.kind = rig::output_kind::reg;
            as_f32(o.target);
            break;
        case core::channel_type::vec3:
            o.kind = rig::output_kind::rgb;
            for (auto& t : o.rgb) {
                as_f32(t);
            }
            break;
        case core::channel_type::quat:
            o.kind = rig::output_kind::pan_tilt;
            as_f32(o.pan);
            as_f32(o.tilt);
            break;
        }
        rig.outputs.push_back(o);
    }
    return rig;
}

sim_result run_sim(const show::show_model& show, const rig::rig_model& rig, const sim_options& options) {
    sim_result r;
    r.rate_hz = options.rate_hz != 0 ? options.rate_hz : rig.rate_hz;
    hal::sim::sim_clock virtual_clock;
    hal::posix::posix_clock wall_clock;
    hal::monotonic_clock& clock = options.realtime ? static_cast<hal::monotonic_clock&>(wall_clock)
                                                   : static_cast<hal::monotonic_clock&>(virtual_clock);

    // Every device simulated: a register bus (all units answer) and its lines.
    std::vector<std::unique_ptr<player::output_sink>> sinks;
    std::vector<player::output_sink*> raw;
    for (const rig::device_model& d : rig.devices) {
        sinks.push_back(player::simulate_device(rig, d.name, clock).sink);
        raw.push_back(sinks.back().get());
    }
    player::triggers no_inputs; // nobody presses buttons in a simulation: it starts at once
    player::player p(show, rig, raw, no_inputs, options.play, r.rate_hz);

    // The traces and the actuator models, one per axis and per digital output.
    std::vector<std::unique_ptr<servo_model>> servos(p.axis_names().size());
    std::vector<bool> start_where_sent(p.axis_names().size(), false); // no safe pose: unknown start
    std::vector<valve_model> valves;
    std::vector<std::size_t> digital_outputs;
    for (std::size_t o = 0; o < rig.outputs.size(); ++o) {
        const rig::output_model& out = rig.outputs[o];
        const auto [first, count] = p.axes_of(o);
        if (out.kind == rig::output_kind::line || out.kind == rig::output_kind::coil) {
            digital_outputs.push_back(o);
            valves.emplace_back(out.valve);
            r.digitals.push_back({out.channel, {}, {}, {}});
            if (resolve_actuator(out, out.target) == rig::actuator_kind::none) {
                valves.back() = valve_model(rig::actuator_model{rig::actuator_kind::none, 0, 0, 0, 0, 0, 0});
            }
            continue;
        }
        for (std::size_t i = 0; i < count; ++i) {
            const std::size_t a = first + i;
            const rig::register_target& t = out.kind == rig::output_kind::reg       ? out.target
                                            : out.kind == rig::output_kind::rgb     ? out.rgb[i]
                                            : i == 0                                ? out.pan
                                                                                    : out.tilt;
            axis_trace tr;
            tr.name = p.axis_names()[a];
            tr.channel = out.channel;
            tr.unit = out.kind == rig::output_kind::pan_tilt ? "deg" : "";
            tr.actuator = resolve_actuator(out, t);
            tr.tracking_threshold = t.actuator.tracking_error > 0 ? t.actuator.tracking_error : 0.01 * range_of(t);
            if (tr.actuator == rig::actuator_kind::servo) {
                servos[a] = std::make_unique<servo_model>(t, t.actuator);
                if (t.has_safe) {
                    servos[a]->reset(t.safe);
                } else {
                    start_where_sent[a] = true;
                }
            }
            r.axes.push_back(std::move(tr));
        }
        if (out.kind == rig::output_kind::pan_tilt) {
            r.pan_tilt.emplace_back(first, first + 1);
        }
    }

    const double dt = 1.0 / r.rate_hz;
    const double expected_s = show_length(show) * std::max(1, options.play.loops) / options.play.speed;
    std::vector<core::limit_counters> before(r.axes.size());
    bool first_tick = true;
    player::tick_loop loop(clock, p, r.rate_hz);
    core::micros start = -1;
    std::int64_t last_progress = -1;
    loop.set_after_tick([&](std::int64_t k, core::micros t) {
        if (start < 0) {
            start = t - loop.period() * k;
        }
        r.time.push_back(static_cast<double>(t - start) * 1e-6);
        r.show_time.push_back(p.show_time());
        r.state.push_back(p.state());
        for (std::size_t a = 0; a < r.axes.size(); ++a) {
            const player::axis_detail d = p.detail(a);
            const core::limit_counters c = p.axis(a).limits;
            axis_trace& tr = r.axes[a];
            tr.target.push_back(d.target);
            tr.position.push_back(d.position);
            tr.device.push_back(d.device_value);
            const bool hit = c.clamped != before[a].clamped || c.speed != before[a].speed ||
                             c.acceleration != before[a].acceleration || c.forced_stop != before[a].forced_stop;
            tr.limit_hit.push_back(hit ? 1 : 0);
            before[a] = c;
            if (servos[a]) {
                if (first_tick && start_where_sent[a]) {
                    servos[a]->reset(d.position); // no safe pose: assume it starts where it is sent
                }
                tr.modelled.push_back(servos[a]->step(d.device_value, dt));
            } else {
                tr.modelled.push_back(d.position);
            }
        }
        for (std::size_t i = 0; i < digital_outputs.size(); ++i) {
            const player::digital_detail d = p.digital(digital_outputs[i]);
            digital_trace& tr = r.digitals[i];
            tr.value.push_back(d.value);
            tr.level.push_back(d.level ? 1 : 0);
            tr.modelled.push_back(valves[i].step(d.level, dt) ? 1 : 0);
        }
        first_tick = false;
        if (options.progress && expected_s > 0) {
            const auto tenth = static_cast<std::int64_t>(r.time.back() * 10);
            if (tenth != last_progress) {
                last_progress = tenth;
                options.progress(std::min(1.0, r.time.back() / expected_s));
            }
        }
    });
    std::atomic<bool> never{false};
    loop.run(never, static_cast<core::micros>(options.max_seconds * 1e6), {});
    p.release_devices();

    r.loop = loop.stats();
    for (std::size_t a = 0; a < r.axes.size(); ++a) {
        r.axis_final.push_back(p.axis(a));
    }
    r.device_names = p.device_names();
    for (std::size_t d = 0; d < r.device_names.size(); ++d) {
        r.devices.push_back(p.device(d));
    }
    r.final_state = p.state();
    r.reason = p.reason();
    if (options.progress) {
        options.progress(1.0);
    }
    return r;
}

} // namespace kr::sim
