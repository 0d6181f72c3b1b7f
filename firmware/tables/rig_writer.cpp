#include "kr/firmware/tables/rig_writer.hpp"

#include <cstdio>

#include "kr/firmware/tables/cpp_text.hpp"

namespace kr::tables {
namespace {

using core::q16_16;
using player::axis_entry;
using player::output_entry;

std::string v16(q16_16 v) { return "V::from_raw(" + std::to_string(v.raw()) + ")"; }
std::string flag(bool b) { return b ? "true" : "false"; }
std::string real(double v) {
    char text[40];
    std::snprintf(text, sizeof text, "%.17g", v);
    return text;
}

const char* type_name(player::output_type t) {
    switch (t) {
    case player::output_type::reg: return "reg";
    case player::output_type::coil: return "coil";
    case player::output_type::line: return "line";
    case player::output_type::rgb: return "rgb";
    case player::output_type::pan_tilt: return "pan_tilt";
    }
    return "reg";
}
const char* estop_name(player::estop_response r) {
    switch (r) {
    case player::estop_response::hold: return "hold";
    case player::estop_response::safe: return "safe";
    case player::estop_response::off: return "off";
    }
    return "hold";
}
const char* format_name(hal::modbus::register_format f) {
    switch (f) {
    case hal::modbus::register_format::u16: return "u16";
    case hal::modbus::register_format::s16: return "s16";
    case hal::modbus::register_format::u32: return "u32";
    case hal::modbus::register_format::s32: return "s32";
    case hal::modbus::register_format::f32: return "f32";
    }
    return "u16";
}

void write_axis(std::ostream& o, const axis_entry<q16_16>& a, const std::string& name) {
    o << "    // " << comment_text(name) << "\n"
      << "    {.output = " << a.output << ", .limits = {" << v16(a.limits.min) << ", " << v16(a.limits.max) << ", "
      << v16(a.limits.max_speed) << ", " << v16(a.limits.max_acceleration) << "}, .has_limits = " << flag(a.has_limits)
      << ", .trimmed_min = " << v16(a.trimmed_min) << ", .trimmed_max = " << v16(a.trimmed_max)
      << ", .has_safe = " << flag(a.has_safe) << ", .safe = " << v16(a.safe) << ", .trim = " << v16(a.trim)
      << ", .reverse = " << flag(a.reverse) << ",\n     .map = {" << v16(a.map.in0) << ", " << v16(a.map.in1) << ", "
      << int64_literal(a.map.out0) << ", " << int64_literal(a.map.out1) << ", " << int64_literal(a.map.slope_q32)
      << "}, .format = ::kr::hal::modbus::register_format::" << format_name(a.format)
      << ", .order = ::kr::hal::modbus::word_order::"
      << (a.order == hal::modbus::word_order::high_first ? "high_first" : "low_first") << ", .unit = " << int{a.unit}
      << ", .address = " << a.address << ", .off_value = " << int64_literal(a.off_value)
      << ", .lookahead = " << a.lookahead << "},\n";
}

void write_output(std::ostream& o, const output_entry<q16_16>& e, const std::string& gamma_table) {
    o << "    {.type = ::kr::player::output_type::" << type_name(e.type)
      << ", .estop = ::kr::player::estop_response::" << estop_name(e.estop) << ", .track = " << e.track
      << ", .device = " << e.device << ", .first_axis = " << e.first_axis << ", .axis_count = " << e.axis_count
      << ", .line_index = " << e.line_index << ", .line = " << e.line << ", .coil_unit = " << int{e.coil_unit}
      << ", .coil = " << e.coil << ",\n     .safe_level = " << flag(e.safe_level)
      << ", .threshold = " << v16(e.threshold) << ", .half_band = " << v16(e.half_band)
      << ", .min_on = " << int64_literal(e.min_on) << ", .min_off = " << int64_literal(e.min_off)
      << ", .pan_axis = " << int{e.pan_axis} << ", .tilt_axis = " << int{e.tilt_axis} << ", .led = " << flag(e.led)
      << ", .gamma = " << real(e.gamma) << ", .gamma_table = " << gamma_table << "},\n";
}

} // namespace

void write_rig(std::ostream& o, const player::rig_table_storage<q16_16>& rig,
               const std::vector<std::string>& device_names) {
    o << "// The rig: the player's tables (::kr::player::rig_tables<V>), Q16.16 channel values, device\n"
      << "// values Q47.16 in 64 bits, map slopes Q32.32.\n"
      << "inline constexpr int rate_hz = " << rig.rate_hz << ";\n";
    o << "inline constexpr const char* device_names[] = {";
    for (std::size_t i = 0; i < device_names.size(); ++i) {
        o << (i ? ", " : "") << string_literal(device_names[i]);
    }
    o << "};\ninline constexpr unsigned device_count = " << device_names.size() << ";\n";
    o << "inline constexpr const char* axis_names[] = {";
    for (std::size_t i = 0; i < rig.axis_names.size(); ++i) {
        o << (i ? ", " : "") << string_literal(rig.axis_names[i]);
    }
    if (rig.axis_names.empty()) {
        o << "\"\"";
    }
    o << "};\ninline constexpr unsigned axis_count = " << rig.axes.size() << ";\n"
      << "inline constexpr unsigned output_count = " << rig.outputs.size() << ";\n"
      << "/// The look-ahead: the longest of any axis (ticks), and the ring entries a player needs.\n"
      << "inline constexpr unsigned horizon = " << rig.horizon << ";\n"
      << "inline constexpr unsigned lookahead_slots = " << ::kr::player::lookahead_slots(rig.view()) << ";\n\n";

    std::vector<std::string> gamma_names(rig.outputs.size(), "nullptr");
    std::size_t tables = 0;
    for (std::size_t i = 0; i < rig.outputs.size(); ++i) {
        const std::int32_t* table = rig.outputs[i].gamma_table;
        if (table == nullptr) {
            continue;
        }
        gamma_names[i] = "gamma_" + std::to_string(tables++);
        o << "/// Output " << i << "'s gamma " << real(rig.outputs[i].gamma) << ": (k/" << player::gamma_segments
          << ")^gamma, raw Q16.16.\ninline constexpr std::int32_t " << gamma_names[i] << "[] = {";
        for (int k = 0; k <= player::gamma_segments; ++k) {
            o << (k % 12 == 0 ? "\n    " : " ") << table[k] << ",";
        }
        o << "\n};\n";
    }
    o << "\ninline constexpr ::kr::player::axis_entry<V> axes[] = {\n";
    for (std::size_t i = 0; i < rig.axes.size(); ++i) {
        write_axis(o, rig.axes[i], rig.axis_names[i]);
    }
    if (rig.axes.empty()) {
        o << "    {},\n";
    }
    o << "};\ninline constexpr ::kr::player::output_entry<V> outputs[] = {\n";
    for (std::size_t i = 0; i < rig.outputs.size(); ++i) {
        write_output(o, rig.outputs[i], gamma_names[i]);
    }
    if (rig.outputs.empty()) {
        o << "    {},\n";
    }
    o << "};\ninline constexpr ::kr::player::device_entry devices[] = {\n";
    for (const player::device_entry& d : rig.devices) {
        o << "    {.on_fault = ::kr::player::device_fault_policy::"
          << (d.on_fault == player::device_fault_policy::stop_all ? "stop_all" : "continue_others")
          << ", .fault_after = " << int64_literal(d.fault_after) << "},\n";
    }
    if (rig.devices.empty()) {
        o << "    {},\n";
    }
    o << "};\n\n/// The rig, ready for ::kr::player::player_core<V>.\n"
      << "inline constexpr ::kr::player::rig_tables<V> rig() {\n"
      << "    return {{outputs, " << rig.outputs.size() << "}, {axes, " << rig.axes.size() << "}, {devices, "
      << rig.devices.size() << "}, rate_hz, horizon};\n}\n\n";
}

} // namespace kr::tables
