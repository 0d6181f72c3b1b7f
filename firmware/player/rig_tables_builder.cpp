#include "kr/firmware/player/rig_tables_builder.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "kr/core/motion/lookahead_ring.hpp"
#include "kr/core/number/fixed.hpp"
#include "kr/firmware/player/output_mapping.hpp"

namespace kr::player {
namespace {

/// "No limit" for the envelope's clamp: far beyond any position, yet safe to subtract.
template <typename T>
T unlimited() noexcept {
    if constexpr (core::is_fixed_v<T>) {
        return T::max();
    } else {
        return T(1e15);
    }
}

template <typename T>
T lowest() noexcept {
    if constexpr (core::is_fixed_v<T>) {
        return T::lowest();
    } else {
        return -unlimited<T>();
    }
}

/// Collects the rig values a fixed-point tick cannot hold, with where they are.
class range_check {
public:
    explicit range_check(std::vector<table_problem>* problems) : m_problems(problems) {}

    template <typename T>
    T value(double v, const std::string& where) {
        if constexpr (core::is_fixed_v<T>) {
            const double most = T::max().to_double();
            if (!(std::fabs(v) <= most)) {
                add(where, number_text(v) + " is beyond what the fixed-point player holds (Q16.16: ±" +
                               number_text(most) + ")");
            }
        }
        return core::from_double<T>(v);
    }

    /// A device value: double, or for fixed point raw with T's fraction bits in 64 bits.
    template <typename T>
    device_number<T> device(double v, const std::string& where) {
        if constexpr (core::is_fixed_v<T>) {
            const double scaled = v * static_cast<double>(std::int64_t{1} << T::frac_bits);
            if (!(std::fabs(scaled) < 9.0e18)) {
                add(where, number_text(v) + " is beyond the fixed-point player's device values");
                return 0;
            }
            return std::llround(scaled);
        } else {
            return v;
        }
    }

    void add(const std::string& where, const std::string& what) {
        if (m_problems != nullptr) {
            m_problems->push_back({where, what});
        }
    }

    static std::string number_text(double v) {
        char text[32];
        std::snprintf(text, sizeof text, "%.10g", v);
        return text;
    }

private:
    std::vector<table_problem>* m_problems;
};

template <typename T>
axis_entry<T> make_axis(const rig::register_target& t, bool unit_range, range_check& check, const std::string& at,
                        int rate_hz) {
    axis_entry<T> a;
    // The limits bound the value after trim, so the envelope keeps the untrimmed value within
    // them less the trim (docs/rig-format.md: trim → limits → reverse → map).
    a.has_limits = t.limits.present;
    a.limits.min = t.limits.present ? check.value<T>(t.limits.min - t.trim, at + "/limits/min") : lowest<T>();
    a.limits.max = t.limits.present ? check.value<T>(t.limits.max - t.trim, at + "/limits/max") : unlimited<T>();
    a.trimmed_min = t.limits.present ? check.value<T>(t.limits.min, at + "/limits/min") : lowest<T>();
    a.trimmed_max = t.limits.present ? check.value<T>(t.limits.max, at + "/limits/max") : unlimited<T>();
    if (unit_range) { // RGB components live in [0, 1]
        a.limits.min = std::max(a.limits.min, T(0));
        a.limits.max = std::min(a.limits.max, T(1));
    }
    a.limits.max_acceleration = check.value<T>(t.max_acceleration, at + "/max_acceleration");
    // The look-ahead: as far as the axis needs to stop from its top speed. Without max_speed the
    // top speed is what it can stop from within default_lookahead_s; no horizon is longer than
    // max_lookahead_s (the speed is held to what it covers).
    double top_speed = t.max_speed;
    if (t.max_acceleration > 0) {
        const double longest = t.max_acceleration * (t.max_speed > 0 ? max_lookahead_s : default_lookahead_s);
        top_speed = t.max_speed > 0 && t.max_speed < longest ? t.max_speed : longest;
        a.lookahead = static_cast<std::uint16_t>(core::lookahead_ticks(top_speed, t.max_acceleration, rate_hz));
    }
    a.limits.max_speed = check.value<T>(top_speed, at + "/max_speed");
    a.has_safe = t.has_safe;
    a.safe = t.has_safe ? check.value<T>(t.safe, at + "/safe") : T(0);
    a.trim = check.value<T>(t.trim, at + "/trim");
    a.reverse = t.reverse;
    a.map.in0 = check.value<T>(t.map.in0, at + "/map/in/0");
    a.map.in1 = check.value<T>(t.map.in1, at + "/map/in/1");
    a.map.out0 = check.device<T>(t.map.out0, at + "/map/out/0");
    a.map.out1 = check.device<T>(t.map.out1, at + "/map/out/1");
    if constexpr (core::is_fixed_v<T>) {
        // The slope in device units per channel unit, Q32.32, from the rounded ends the tick
        // uses (so in0 ↦ out0 exactly).
        const double slope = (t.map.out1 - t.map.out0) / (a.map.in1.to_double() - a.map.in0.to_double());
        const double q32 = slope * 4294967296.0;
        if (!(std::fabs(q32) < 9.0e18)) {
            check.add(at + "/map", "a slope of " + range_check::number_text(slope) +
                                       " device units per channel unit is beyond the fixed-point player's Q32.32");
        } else {
            a.map.slope_q32 = std::llround(q32);
        }
    }
    a.format = t.format;
    a.order = t.order;
    a.unit = static_cast<std::uint8_t>(t.unit);
    a.address = static_cast<std::uint16_t>(t.address);
    a.off_value = check.device<T>(t.off_word, at + "/off");
    return a;
}

template <typename T>
output_entry<T> make_output(const rig::output_model& o, range_check& check) {
    output_entry<T> e;
    switch (o.kind) {
    case rig::output_kind::reg: e.type = output_type::reg; break;
    case rig::output_kind::coil: e.type = output_type::coil; break;
    case rig::output_kind::line: e.type = output_type::line; break;
    case rig::output_kind::rgb: e.type = output_type::rgb; break;
    case rig::output_kind::pan_tilt: e.type = output_type::pan_tilt; break;
    }
    e.live = o.kind == rig::output_kind::pan_tilt && o.live;
    e.blend = static_cast<core::micros>(std::llround(o.blend_ms * 1000));
    switch (o.estop) {
    case rig::estop_action::hold: e.estop = estop_response::hold; break;
    case rig::estop_action::safe: e.estop = estop_response::safe; break;
    case rig::estop_action::off: e.estop = estop_response::off; break;
    }
    e.coil_unit = static_cast<std::uint8_t>(o.target.unit);
    e.coil = static_cast<std::uint16_t>(o.coil);
    e.line = static_cast<std::uint16_t>(o.line);
    e.safe_level = o.safe_level;
    e.threshold = check.value<T>(o.threshold, o.pointer + "/threshold");
    e.half_band = check.value<T>(o.hysteresis / 2, o.pointer + "/hysteresis");
    e.min_on = core::micros_from_seconds(o.min_on_ms * 1e-3);
    e.min_off = core::micros_from_seconds(o.min_off_ms * 1e-3);
    e.pan_axis = static_cast<std::uint8_t>(axis_index(o.pan_axis));
    e.tilt_axis = static_cast<std::uint8_t>(axis_index(o.tilt_axis));
    e.led =
        o.kind == rig::output_kind::rgb || (o.kind == rig::output_kind::reg && o.target.pwm == rig::pwm_signal::duty);
    e.gamma = o.gamma;
    return e;
}

} // namespace

std::vector<std::int32_t> fixed_gamma_table(double gamma) {
    std::vector<std::int32_t> table(gamma_segments + 1);
    for (int i = 0; i <= gamma_segments; ++i) {
        table[static_cast<std::size_t>(i)] =
            core::q16_16::from_double(std::pow(static_cast<double>(i) / gamma_segments, gamma)).raw();
    }
    return table;
}

template <typename T>
axis_entry<T> axis_entry_from(const rig::register_target& target, bool unit_range, int rate_hz) {
    range_check none(nullptr);
    return make_axis<T>(target, unit_range, none, "", rate_hz);
}

template <typename T>
output_entry<T> output_entry_from(const rig::output_model& output) {
    range_check none(nullptr);
    return make_output<T>(output, none);
}

template <typename T>
rig_table_storage<T> build_rig_tables(const rig::rig_model& rig, std::span<const std::string> channels, int rate_hz) {
    rig_table_storage<T> s;
    s.rate_hz = rate_hz > 0 ? rate_hz : (rig.rate_hz > 0 ? rig.rate_hz : core::default_rate_hz);
    range_check check(&s.problems);
    for (const rig::device_model& d : rig.devices) {
        device_entry e;
        e.on_fault = d.on_fault == rig::fault_policy::stop_all ? device_fault_policy::stop_all
                                                               : device_fault_policy::continue_others;
        e.fault_after = static_cast<core::micros>(d.fault_after_ms) * 1000;
        s.devices.push_back(e);
    }
    // Lines are numbered per device in the order of the rig's outputs (player::line_offsets).
    std::vector<std::uint16_t> lines_so_far(rig.devices.size(), 0);
    for (const rig::output_model& o : rig.outputs) {
        output_entry<T> e = make_output<T>(o, check);
        e.track = static_cast<std::uint16_t>(std::find(channels.begin(), channels.end(), o.channel) - channels.begin());
        const auto device =
            static_cast<std::size_t>(std::find_if(rig.devices.begin(), rig.devices.end(),
                                                  [&](const rig::device_model& d) { return d.name == o.device; }) -
                                     rig.devices.begin());
        e.device = static_cast<std::uint16_t>(device);
        e.first_axis = static_cast<std::uint16_t>(s.axes.size());
        const auto output_index = static_cast<std::uint16_t>(s.outputs.size());
        auto add_axis = [&](const rig::register_target& t, const std::string& name, bool unit_range,
                            const std::string& at) {
            axis_entry<T> a = make_axis<T>(t, unit_range, check, at, s.rate_hz);
            a.output = output_index;
            s.horizon = a.lookahead > s.horizon ? a.lookahead : s.horizon;
            s.axes.push_back(a);
            s.axis_names.push_back(name);
            ++e.axis_count;
        };
        const std::string base = output_name(rig, o);
        switch (o.kind) {
        case rig::output_kind::reg:
            add_axis(o.target, base, e.led, o.pointer);
            if constexpr (core::is_fixed_v<T>) {
                if (e.led && o.gamma != 1.0) {
                    s.gamma_tables.push_back(fixed_gamma_table(o.gamma));
                    e.gamma_table = s.gamma_tables.back().data();
                }
            }
            break;
        case rig::output_kind::rgb:
            add_axis(o.rgb[0], base + ".r", true, o.pointer);
            add_axis(o.rgb[1], base + ".g", true, o.pointer);
            add_axis(o.rgb[2], base + ".b", true, o.pointer);
            if constexpr (core::is_fixed_v<T>) {
                if (o.gamma != 1.0) {
                    s.gamma_tables.push_back(fixed_gamma_table(o.gamma));
                    e.gamma_table = s.gamma_tables.back().data();
                }
            }
            break;
        case rig::output_kind::pan_tilt:
            add_axis(o.pan, base + ".pan", false, o.pointer + "/pan");
            add_axis(o.tilt, base + ".tilt", false, o.pointer + "/tilt");
            break;
        case rig::output_kind::line:
            if (device < lines_so_far.size()) {
                e.line_index = lines_so_far[device]++;
            }
            break;
        case rig::output_kind::coil: break;
        }
        s.outputs.push_back(e);
    }
    return s;
}

std::string output_name(const rig::rig_model& rig, const rig::output_model& output) {
    const auto uses = std::count_if(rig.outputs.begin(), rig.outputs.end(),
                                    [&](const rig::output_model& o) { return o.channel == output.channel; });
    return uses > 1 ? output.channel + "@" + output.device : output.channel;
}

template rig_table_storage<double> build_rig_tables<double>(const rig::rig_model&, std::span<const std::string>, int);
template rig_table_storage<core::q16_16> build_rig_tables<core::q16_16>(const rig::rig_model&,
                                                                        std::span<const std::string>, int);
template axis_entry<double> axis_entry_from<double>(const rig::register_target&, bool, int);
template axis_entry<core::q16_16> axis_entry_from<core::q16_16>(const rig::register_target&, bool, int);
template output_entry<double> output_entry_from<double>(const rig::output_model&);
template output_entry<core::q16_16> output_entry_from<core::q16_16>(const rig::output_model&);

} // namespace kr::player
