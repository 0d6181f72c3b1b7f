#include "kr/sim/sim_run.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "kr/firmware/boards/linux/modbus_sink.hpp"
#include "kr/firmware/boards/linux/simulated_device.hpp"
#include "kr/firmware/player/rig_tables_builder.hpp"
#include "kr/hal/posix/posix_clock.hpp"
#include "kr/hal/sim/sim_audio_output.hpp"
#include "kr/hal/sim/sim_clock.hpp"
#include "kr/sim/actuator_models.hpp"

namespace kr::sim {
namespace {

double range_of(const rig::register_target& t) {
    if (t.limits.present && t.limits.max > t.limits.min) {
        return t.limits.max - t.limits.min;
    }
    return std::abs(t.map.in1 - t.map.in0);
}

bool is_modbus(const rig::device_model& d) {
    return d.type == rig::device_type::modbus_tcp || d.type == rig::device_type::modbus_rtu;
}

/// The Modbus units the rig's outputs on device `d` address (and the device's own), once each.
std::vector<std::uint8_t> units_of(const rig::rig_model& rig, const rig::device_model& d) {
    std::vector<std::uint8_t> units{static_cast<std::uint8_t>(d.unit)};
    auto add = [&](const rig::register_target& t) { units.push_back(static_cast<std::uint8_t>(t.unit)); };
    for (const rig::output_model& o : rig.outputs) {
        if (o.device != d.name) {
            continue;
        }
        switch (o.kind) {
        case rig::output_kind::reg:
        case rig::output_kind::coil: add(o.target); break;
        case rig::output_kind::rgb:
            for (const auto& t : o.rgb) {
                add(t);
            }
            break;
        case rig::output_kind::pan_tilt:
            add(o.pan);
            add(o.tilt);
            break;
        case rig::output_kind::line: break;
        }
    }
    std::sort(units.begin(), units.end());
    units.erase(std::unique(units.begin(), units.end()), units.end());
    return units;
}

/// The simulated slave of a Modbus device: every unit the rig's outputs on it use answers.
std::shared_ptr<hal::sim::sim_register_bus> simulated_slave(const rig::rig_model& rig, const rig::device_model& d,
                                                            const hal::monotonic_clock& clock) {
    auto bus = std::make_shared<hal::sim::sim_register_bus>(clock);
    const std::vector<std::uint8_t> units = units_of(rig, d);
    for (const std::uint8_t u : units) {
        bus->add_unit(u);
    }
    bus->set_timing(core::micros_from_seconds(d.sim.request_ms * 1e-3), static_cast<core::micros>(d.timeout_ms) * 1000);
    return bus;
}

/// The rig's fault windows for device `d`, which count from the first tick at clock time `start`.
void script_faults(hal::sim::sim_register_bus& bus, const rig::rig_model& rig, const rig::device_model& d,
                   core::micros start) {
    const std::vector<std::uint8_t> units = units_of(rig, d);
    for (const rig::bus_fault& f : d.sim.faults) {
        const auto from = start + core::micros_from_seconds(f.from_s);
        const auto to = start + core::micros_from_seconds(f.to_s);
        if (f.what == rig::bus_fault::kind::disconnected) {
            bus.link_faults().add(from, to, hal::status::disconnected);
            continue;
        }
        const hal::status result =
            f.what == rig::bus_fault::kind::timeout ? hal::status::timeout : hal::status::exception_reply;
        for (const std::uint8_t u : units) {
            bus.faults(u).add(from, to, result);
        }
    }
}

/// What a register target's device holds now, in device units.
double held_value(const hal::sim::sim_register_bus& bus, const rig::register_target& t) {
    hal::modbus::encoded_words w;
    w.count = hal::modbus::register_count(t.format);
    for (int i = 0; i < w.count; ++i) {
        w.word[i] = bus.holding_register(static_cast<std::uint8_t>(t.unit), static_cast<std::uint16_t>(t.address + i));
    }
    return hal::modbus::decode(w, t.format, t.order);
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

    // Modbus devices: the real Modbus sink and worker (stepped after each tick) over a simulated
    // slave. Other devices: a simulated device (a register bus where all units answer, lines).
    std::vector<std::unique_ptr<player::output_sink>> sinks;
    std::vector<player::output_sink*> raw;
    std::vector<player::modbus_sink*> modbus(rig.devices.size(), nullptr);
    std::vector<std::shared_ptr<hal::sim::sim_register_bus>> slaves(rig.devices.size());
    core::micros start = -1;       // clock time of tick 0
    std::int64_t current_tick = 0; // the newest published frame is this tick's
    for (std::size_t i = 0; i < rig.devices.size(); ++i) {
        const rig::device_model& d = rig.devices[i];
        if (is_modbus(d)) {
            slaves[i] = simulated_slave(rig, d, clock);
            if (options.bus_write) {
                slaves[i]->observe_writes(
                    [&options, &start, &current_tick, i](const hal::sim::recorded_write& w) {
                        options.bus_write(i, current_tick, static_cast<double>(w.at - start) * 1e-6, w);
                    },
                    false);
            } else {
                slaves[i]->observe_writes({}, false);
            }
            auto sink = std::make_unique<player::modbus_sink>(slaves[i], clock, player::modbus_sink::worker::stepped);
            modbus[i] = sink.get();
            sinks.push_back(std::move(sink));
        } else {
            player::simulated_device sim = player::simulate_device(rig, d.name, clock);
            sim.bus->observe_writes({}, false); // nobody reads them back here: keep memory bounded
            if (sim.lines) {
                sim.lines->keep_frames(false);
            }
            sinks.push_back(std::move(sim.sink));
        }
        raw.push_back(sinks.back().get());
    }
    auto device_index = [&](const std::string& name) {
        return static_cast<std::size_t>(std::find_if(rig.devices.begin(), rig.devices.end(),
                                                     [&](const rig::device_model& d) { return d.name == name; }) -
                                        rig.devices.begin());
    };
    player::triggers no_inputs; // nobody presses buttons in a simulation: it starts at once
    player::player p(show, rig, raw, no_inputs, options.play, r.rate_hz);
    hal::sim::sim_audio_options card_options;
    card_options.sample_rate = options.audio_sample_rate;
    card_options.rate_error_ppm = options.audio_rate_error_ppm;
    hal::sim::sim_audio_output card(clock, card_options);
    if (options.follow_audio) {
        player::audio_clock_options co;
        co.tick_rate_hz = r.rate_hz;
        p.follow_audio(card, co);
    }

    // The traces and the actuator models, one per axis and per digital output.
    std::vector<std::unique_ptr<servo_model>> servos(p.axis_names().size());
    std::vector<bool> start_where_sent(p.axis_names().size(), false); // no safe pose: unknown start
    std::vector<valve_model> valves;
    std::vector<std::size_t> digital_outputs;
    // Per axis: the register target and its simulated slave (null: not a Modbus device).
    std::vector<const rig::register_target*> axis_target(p.axis_names().size(), nullptr);
    std::vector<const hal::sim::sim_register_bus*> axis_slave(p.axis_names().size(), nullptr);
    std::vector<const hal::sim::sim_register_bus*> digital_slave;
    for (std::size_t o = 0; o < rig.outputs.size(); ++o) {
        const rig::output_model& out = rig.outputs[o];
        const auto [first, count] = p.axes_of(o);
        if (out.kind == rig::output_kind::line || out.kind == rig::output_kind::coil) {
            digital_outputs.push_back(o);
            digital_slave.push_back(out.kind == rig::output_kind::coil ? slaves[device_index(out.device)].get()
                                                                       : nullptr);
            valves.emplace_back(out.valve);
            digital_trace d;
            d.name = player::output_name(rig, out);
            r.digitals.push_back(std::move(d));
            if (resolve_actuator(out, out.target) == rig::actuator_kind::none) {
                valves.back() = valve_model(rig::actuator_model{rig::actuator_kind::none, 0, 0, 0, 0, 0, 0});
            }
            continue;
        }
        for (std::size_t i = 0; i < count; ++i) {
            const std::size_t a = first + i;
            const rig::register_target& t = out.kind == rig::output_kind::reg   ? out.target
                                            : out.kind == rig::output_kind::rgb ? out.rgb[i]
                                            : i == 0                            ? out.pan
                                                                                : out.tilt;
            axis_target[a] = &t;
            axis_slave[a] = slaves[device_index(out.device)].get();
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
    const double expected_s =
        core::seconds_from_micros(show::show_end(show)) * std::max(1, options.play.loops) / options.play.speed;
    std::vector<core::limit_counters> before(r.axes.size());
    bool first_tick = true;
    // A decimated trace.csv: about max_trace_points rows per output over the expected run.
    const auto expected_ticks = static_cast<std::int64_t>(expected_s * r.rate_hz);
    const std::int64_t csv_every =
        options.max_trace_points > 0
            ? std::max<std::int64_t>(1, expected_ticks / static_cast<std::int64_t>(options.max_trace_points))
            : 1;
    trace_recorder recorder(r, options.max_trace_points, options.trace_csv, options.trace, csv_every);
    player::tick_loop loop(clock, p, r.rate_hz);
    std::int64_t last_progress = -1;
    loop.set_after_tick([&](std::int64_t k, core::micros t) {
        if (start < 0) {
            start = t - loop.period() * k;
            for (std::size_t i = 0; i < slaves.size(); ++i) {
                if (slaves[i]) {
                    script_faults(*slaves[i], rig, rig.devices[i], start);
                }
            }
        }
        current_tick = k;
        // The Modbus workers' turn: each takes the newest frame when its bus is free.
        for (std::size_t i = 0; i < modbus.size(); ++i) {
            if (modbus[i] != nullptr && slaves[i]->busy_until() <= clock.now()) {
                (void)modbus[i]->service();
            }
        }
        for (std::size_t a = 0; a < r.axes.size(); ++a) {
            const player::axis_detail d = p.detail(a);
            const core::limit_counters c = p.axis(a).limits;
            axis_tick& v = recorder.axes()[a];
            v.target = d.target;
            v.position = d.position;
            // What the device holds: on a Modbus device, what its slave has received so far.
            v.device = axis_slave[a] ? held_value(*axis_slave[a], *axis_target[a]) : d.device_value;
            v.limit_hit = c.clamped != before[a].clamped || c.speed != before[a].speed ||
                          c.acceleration != before[a].acceleration || c.forced_stop != before[a].forced_stop;
            before[a] = c;
            if (servos[a]) {
                if (first_tick && start_where_sent[a]) {
                    servos[a]->reset(d.position); // no safe pose: assume it starts where it is sent
                }
                v.modelled = servos[a]->step(v.device, dt);
            } else {
                v.modelled = d.position;
            }
        }
        for (std::size_t i = 0; i < digital_outputs.size(); ++i) {
            const player::digital_detail d = p.digital(digital_outputs[i]);
            digital_tick& v = recorder.digitals()[i];
            v.value = d.value;
            const rig::output_model& out = rig.outputs[digital_outputs[i]];
            v.level = digital_slave[i] ? digital_slave[i]->coil(static_cast<std::uint8_t>(out.target.unit),
                                                                static_cast<std::uint16_t>(out.coil))
                                       : d.level;
            v.modelled = valves[i].step(v.level, dt);
        }
        const double time_s = static_cast<double>(t - start) * 1e-6;
        recorder.record(k, time_s, p.show_time(), p.state());
        first_tick = false;
        if (options.progress && expected_s > 0) {
            const auto tenth = static_cast<std::int64_t>(time_s * 10);
            if (tenth != last_progress) {
                last_progress = tenth;
                options.progress(std::min(1.0, time_s / expected_s));
            }
        }
    });
    std::atomic<bool> never{false};
    loop.run(never, static_cast<core::micros>(options.max_seconds * 1e6), {});
    recorder.finish();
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
    r.followed_audio = p.audio() != nullptr;
    if (r.followed_audio) {
        r.audio_clock = p.audio()->stats();
    }
    if (options.progress) {
        options.progress(1.0);
    }
    return r;
}

} // namespace kr::sim
