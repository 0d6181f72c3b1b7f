#include "kr/formats/rig/rig_loader.hpp"

#include <arpa/inet.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <map>
#include <set>

#include "kr/core/geometry/euler.hpp"
#include "kr/formats/json/json_checker.hpp"
#include "kr/formats/json/name_rules.hpp"
#include "kr/hal/pca9685_timing.hpp"
#include "kr/hal/register_bus.hpp"

namespace kr::rig {
namespace {

bool is_ip_address(const std::string& s) {
    unsigned char buf[sizeof(in6_addr)];
    return inet_pton(AF_INET, s.c_str(), buf) == 1 || inet_pton(AF_INET6, s.c_str(), buf) == 1;
}

/// RFC 1123: dot-separated labels of letters, digits and hyphens (not at a label's ends), each
/// 1…63 characters, 253 in all. Whether it resolves is known only on the show's network.
bool is_host_name(const std::string& s) {
    if (s.empty() || s.size() > 253) {
        return false;
    }
    std::size_t label = 0;
    char previous = '.';
    for (char c : s) {
        if (c == '.') {
            if (label == 0 || previous == '-') {
                return false;
            }
            label = 0;
        } else if (std::isalnum(static_cast<unsigned char>(c)) || c == '-') {
            if ((label == 0 && c == '-') || ++label > 63) {
                return false;
            }
        } else {
            return false;
        }
        previous = c;
    }
    // An all-digit last label is a mistyped IPv4 address (300.1.1.1), not a name.
    const std::size_t last = s.find_last_of('.') == std::string::npos ? 0 : s.find_last_of('.') + 1;
    const bool digits_only = std::all_of(s.begin() + static_cast<std::ptrdiff_t>(last), s.end(),
                                         [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; });
    return previous != '-' && !digits_only;
}

constexpr double deg = 3.14159265358979323846 / 180.0;

using formats::number_text;
using hal::modbus::register_count;
using hal::modbus::register_format;
using hal::modbus::word_order;
using nlohmann::json;

const std::map<std::string_view, device_type> device_types = {{"modbus-tcp", device_type::modbus_tcp},
                                                              {"modbus-rtu", device_type::modbus_rtu},
                                                              {"gpiod", device_type::gpiod},
                                                              {"sim", device_type::sim},
                                                              {"pca9685", device_type::pca9685}};
const std::map<std::string_view, register_format> formats = {{"u16", register_format::u16},
                                                             {"s16", register_format::s16},
                                                             {"u32", register_format::u32},
                                                             {"s32", register_format::s32},
                                                             {"f32", register_format::f32}};
const std::map<std::string_view, fault_policy> fault_policies = {{"stop", fault_policy::stop_all},
                                                                 {"continue", fault_policy::continue_others}};
const std::map<std::string_view, estop_action> estop_actions = {
    {"hold", estop_action::hold}, {"safe", estop_action::safe}, {"off", estop_action::off}};
const std::map<std::string_view, word_order> word_orders = {{"high_first", word_order::high_first},
                                                            {"low_first", word_order::low_first}};

bool is_modbus(device_type t) { return t == device_type::modbus_tcp || t == device_type::modbus_rtu; }

class rig_parser : public formats::json_checker {
public:
    using json_checker::json_checker;

    rig_model parse(const json& root) {
        rig_model rig;
        if (!root.is_object()) {
            error("", "a rig must be a JSON object, found " + formats::type_name(root));
            return rig;
        }
        check_fields(
            root, "",
            {"keyrig_rig", "name", "description", "rate_hz", "audio_latency_ms", "devices", "outputs", "inputs"});
        if (!root.contains("keyrig_rig")) {
            error("", "missing \"keyrig_rig\": the rig format version, 1");
        } else if (!root["keyrig_rig"].is_number() || root["keyrig_rig"].get<double>() != 1.0) { // 1 or 1.0
            error("/keyrig_rig", "\"keyrig_rig\" must be 1, found " + root["keyrig_rig"].dump());
        }
        if (root.contains("rate_hz")) {
            if (auto r = number(root["rate_hz"], "/rate_hz", "\"rate_hz\"", 1, 1000)) {
                if (*r != static_cast<int>(*r)) {
                    error("/rate_hz", "\"rate_hz\" must be a whole number of ticks per second");
                }
                rig.rate_hz = static_cast<int>(*r);
            }
        }
        if (root.contains("audio_latency_ms")) {
            if (auto l = number(root["audio_latency_ms"], "/audio_latency_ms", "\"audio_latency_ms\"", 0, 2000)) {
                rig.audio_latency_ms = *l;
            }
        }
        std::map<std::string, std::size_t> device_index;
        if (!root.contains("devices") || !root["devices"].is_array() || root["devices"].empty()) {
            error(root.contains("devices") ? "/devices" : "", "\"devices\" must be a non-empty array of devices");
        } else if (root["devices"].size() > max_devices) {
            error("/devices", "a rig has at most " + std::to_string(max_devices) + " devices, found " +
                                  std::to_string(root["devices"].size()));
            return rig;
        } else {
            for (std::size_t i = 0; i < root["devices"].size(); ++i) {
                const std::string ptr = "/devices/" + std::to_string(i);
                device_model d = parse_device(root["devices"][i], ptr);
                if (!d.name.empty()) {
                    if (!device_index.emplace(d.name, rig.devices.size()).second) {
                        error(ptr + "/name", "duplicate device name \"" + d.name + "\"");
                    }
                }
                rig.devices.push_back(d);
            }
        }
        if (!root.contains("outputs") || !root["outputs"].is_array()) {
            error(root.contains("outputs") ? "/outputs" : "", "\"outputs\" must be an array of outputs");
            return rig;
        }
        if (root["outputs"].size() > max_outputs) {
            error("/outputs", "a rig has at most " + std::to_string(max_outputs) + " outputs, found " +
                                  std::to_string(root["outputs"].size()));
            return rig;
        }
        for (std::size_t i = 0; i < root["outputs"].size(); ++i) {
            const std::string ptr = "/outputs/" + std::to_string(i);
            rig.outputs.push_back(parse_output(root["outputs"][i], ptr, rig, device_index));
        }
        check_overlaps(rig, device_index);
        if (root.contains("inputs")) {
            parse_inputs(root["inputs"], "/inputs", rig, device_index);
        }
        return rig;
    }

private:
    std::optional<std::string> string_field(const json& j, const std::string& ptr, const char* name, bool required) {
        if (!j.contains(name)) {
            if (required) {
                error(ptr, std::string("missing \"") + name + "\"");
            }
            return std::nullopt;
        }
        if (!j[name].is_string() || j[name].get<std::string>().empty()) {
            error(ptr + "/" + name, std::string("\"") + name + "\" must be a non-empty string");
            return std::nullopt;
        }
        return j[name].get<std::string>();
    }

    std::optional<int> int_field(const json& j, const std::string& ptr, const char* name, double lo, double hi,
                                 bool required) {
        if (!j.contains(name)) {
            if (required) {
                error(ptr, std::string("missing \"") + name + "\"");
            }
            return std::nullopt;
        }
        auto v = number(j[name], ptr + "/" + name, std::string("\"") + name + "\"", lo, hi);
        if (v && *v != static_cast<int>(*v)) {
            error(ptr + "/" + name, std::string("\"") + name + "\" must be a whole number");
            return std::nullopt;
        }
        return v ? std::optional<int>(static_cast<int>(*v)) : std::nullopt;
    }

    device_model parse_device(const json& j, const std::string& ptr) {
        device_model d;
        d.pointer = ptr;
        if (!j.is_object()) {
            error(ptr, "a device must be an object, found " + formats::type_name(j));
            return d;
        }
        d.name = string_field(j, ptr, "name", true).value_or("");
        if (const auto why = formats::name_problem(d.name); why && !d.name.empty()) {
            error(ptr + "/name", *why);
        }
        if (!j.contains("type")) {
            error(ptr, "missing \"type\": modbus-tcp, modbus-rtu, gpiod, pca9685 or sim");
            return d;
        }
        const auto type = name_in(j["type"], ptr + "/type", "device type", device_types,
                                  {"modbus-tcp", "modbus-rtu", "gpiod", "pca9685", "sim"});
        if (!type) {
            return d;
        }
        d.type = *type;
        switch (d.type) {
        case device_type::modbus_tcp:
            check_fields(j, ptr,
                         {"name", "type", "host", "port", "unit", "timeout_ms", "on_fault", "fault_after_ms", "sim"});
            d.host = string_field(j, ptr, "host", true).value_or("");
            if (!d.host.empty() && !is_ip_address(d.host) && !is_host_name(d.host)) {
                error(ptr + "/host", "\"host\" must be an IP address (192.0.2.10, fd00::10) or a host name "
                                     "(plc-1.local: letters, digits, hyphens and dots); found \"" +
                                         d.host + "\"");
            }
            d.port = int_field(j, ptr, "port", 1, 65535, false).value_or(502);
            d.unit = int_field(j, ptr, "unit", 0, 255, false).value_or(1);
            d.timeout_ms = int_field(j, ptr, "timeout_ms", 1, 10000, false).value_or(50);
            break;
        case device_type::modbus_rtu: {
            check_fields(j, ptr,
                         {"name", "type", "port", "baud", "parity", "data_bits", "stop_bits", "frame_gap_us", "unit",
                          "timeout_ms", "on_fault", "fault_after_ms", "sim"});
            d.serial_port = string_field(j, ptr, "port", true).value_or("");
            d.baud = int_field(j, ptr, "baud", 1200, 4000000, false).value_or(115200);
            static const int standard[] = {1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600};
            if (std::find(std::begin(standard), std::end(standard), d.baud) == std::end(standard)) {
                error(ptr + "/baud", "\"baud\" " + std::to_string(d.baud) + " is not a standard rate (9600 … 921600)");
            }
            if (j.contains("parity")) {
                const json& p = j["parity"];
                if (!p.is_string() || (p != "N" && p != "E" && p != "O")) {
                    error(ptr + "/parity", "\"parity\" must be \"N\", \"E\" or \"O\"");
                } else {
                    d.parity = p.get<std::string>()[0];
                }
            }
            d.data_bits = int_field(j, ptr, "data_bits", 7, 8, false).value_or(8);
            d.stop_bits = int_field(j, ptr, "stop_bits", 1, 2, false).value_or(1);
            d.frame_gap_us = int_field(j, ptr, "frame_gap_us", 0, 100000, false).value_or(0);
            d.unit = int_field(j, ptr, "unit", 1, 247, false).value_or(1);
            d.timeout_ms = int_field(j, ptr, "timeout_ms", 1, 10000, false).value_or(50);
            break;
        }
        case device_type::gpiod:
            check_fields(j, ptr, {"name", "type", "chip", "on_fault", "fault_after_ms"});
            d.chip = string_field(j, ptr, "chip", true).value_or("");
            break;
        case device_type::sim: check_fields(j, ptr, {"name", "type", "on_fault", "fault_after_ms"}); break;
        case device_type::pca9685: parse_pca9685(j, ptr, d); break;
        }
        if (j.contains("on_fault")) {
            if (auto p =
                    name_in(j["on_fault"], ptr + "/on_fault", "fault policy", fault_policies, {"stop", "continue"})) {
                d.on_fault = *p;
            }
        }
        d.fault_after_ms = int_field(j, ptr, "fault_after_ms", 1, 600000, false).value_or(1000);
        if (j.contains("sim") && (d.type == device_type::modbus_tcp || d.type == device_type::modbus_rtu)) {
            d.sim = parse_bus_simulation(j["sim"], ptr + "/sim");
        }
        return d;
    }

    // A PCA9685 PWM board on a Linux I2C bus (docs/rig-format.md, "PCA9685 boards").
    void parse_pca9685(const json& j, const std::string& ptr, device_model& d) {
        check_fields(
            j, ptr,
            {"name", "type", "bus", "address", "pwm_hz", "oscillator_hz", "all_call", "on_fault", "fault_after_ms"});
        d.i2c_bus = string_field(j, ptr, "bus", true).value_or("");
        bool all_call = false;
        if (j.contains("all_call")) {
            if (!j["all_call"].is_boolean()) {
                error(ptr + "/all_call", "\"all_call\" must be true or false");
            } else {
                all_call = j["all_call"].get<bool>();
            }
        }
        if (j.contains("address")) {
            const std::string ap = ptr + "/address";
            const json& a = j["address"];
            std::optional<int> address;
            if (a.is_string()) { // "0x40", as the board's silkscreen and i2cdetect write it
                const std::string text = a.get<std::string>();
                char* end = nullptr;
                const long v = std::strtol(text.c_str(), &end, 0);
                if (text.empty() || *end != '\0' || v < 0 || v > 0x7f) {
                    error(ap, "\"address\" must be a 7-bit I2C address, 0x40 … 0x7f (a number, or a string like "
                              "\"0x40\"), found \"" +
                                  text + "\"");
                } else {
                    address = static_cast<int>(v);
                }
            } else {
                address = int_field(j, ptr, "address", 0, 127, false);
            }
            if (address) {
                if (*address == 0x70 && !all_call) {
                    error(ap, "0x70 is the PCA9685's LED All Call address: every board on the bus answers it; give "
                              "\"all_call\": true to drive them all as one");
                } else if (*address < 0x40) {
                    error(ap, "a PCA9685 answers at 0x40 … 0x7f (its address is 1 A5 A4 A3 A2 A1 A0), found " +
                                  std::to_string(*address));
                } else {
                    d.i2c_address = *address;
                }
            }
        }
        if (j.contains("pwm_hz")) {
            d.pwm_hz =
                number(j["pwm_hz"], ptr + "/pwm_hz", "\"pwm_hz\"", hal::pca9685::min_pwm_hz, hal::pca9685::max_pwm_hz)
                    .value_or(d.pwm_hz);
        }
        if (j.contains("oscillator_hz")) {
            d.oscillator_hz = number(j["oscillator_hz"], ptr + "/oscillator_hz",
                                     "\"oscillator_hz\" (the internal one is nominally 25000000)", 1e6, 50e6)
                                  .value_or(d.oscillator_hz);
        }
        if (const auto p = hal::pca9685::prescale_for(d.oscillator_hz, d.pwm_hz)) {
            d.prescale = *p;
        } else {
            error(ptr + "/pwm_hz", "\"pwm_hz\" " + number_text(d.pwm_hz) + " at an oscillator of " +
                                       number_text(d.oscillator_hz) +
                                       " Hz needs a PRE_SCALE outside the chip's 3 … 255");
        }
    }

    /// Which of "pwm" and "channel_index" (the same thing) `j` names its channel with.
    const char* pwm_field(const json& j, const std::string& ptr) {
        if (j.contains("pwm") && j.contains("channel_index")) {
            error(ptr + "/channel_index", "give \"pwm\" or \"channel_index\" (the same: the channel), not both");
        }
        return j.contains("channel_index") ? "channel_index" : "pwm";
    }

    /// A register target parsed from a PCA9685 output: its address is a channel; a pulse map
    /// in µs within the PWM period, or a duty 0 … 1 (then scaled to 4095 counts).
    void pca9685_target(const json& j, const std::string& ptr, const char* channel_field, const device_model& d,
                        bool duty, register_target& t) {
        if (channel_field != nullptr && (t.address < 0 || t.address > 15)) {
            error(ptr + "/" + channel_field, std::string("\"") + channel_field +
                                                 "\" must be a channel of the board, 0 … 15, found " +
                                                 std::to_string(t.address));
        }
        t.unit = 0;
        if (duty) {
            t.pwm = pwm_signal::duty;
            if (!j.contains("map")) {
                t.map = {0, 1, 0, 1};
            }
            const double lo = std::max(t.limits.present ? t.limits.min : 0.0, 0.0);
            const double hi = std::min(t.limits.present ? t.limits.max : 1.0, 1.0);
            const double d0 = t.map.apply(lo), d1 = t.map.apply(hi);
            if (std::min(d0, d1) < 0 || std::max(d0, d1) > 1) {
                error(ptr + "/map", "a duty is 0 … 1 of the period; the map gives " + number_text(std::min(d0, d1)) +
                                        " … " + number_text(std::max(d0, d1)));
            }
            t.map.out0 *= 4095; // the word is the OFF count (ON at 0)
            t.map.out1 *= 4095;
            return;
        }
        t.pwm = pwm_signal::pulse_us;
        if (!j.contains("map")) {
            error(ptr, "a servo on a PCA9685 needs \"map\" from its channel's units to the pulse in µs, like "
                       "{\"in\": [0, 180], \"out\": [500, 2500]} (or \"duty\": true for an LED)");
            return;
        }
        const double lo = t.limits.present ? t.limits.min : std::min(t.map.in0, t.map.in1);
        const double hi = t.limits.present ? t.limits.max : std::max(t.map.in0, t.map.in1);
        const double p_lo = std::min(t.map.apply(lo), t.map.apply(hi));
        const double p_hi = std::max(t.map.apply(lo), t.map.apply(hi));
        const double period = hal::pca9685::period_us(d.oscillator_hz, d.prescale);
        if (p_lo <= 0 || p_hi >= period) {
            error(ptr + "/map", std::string("pulses of ") + number_text(p_lo) + " … " + number_text(p_hi) + " µs (" +
                                    (t.limits.present ? "the limits" : "the map's \"in\" ends") +
                                    " mapped) do not fit the PWM period: \"" + d.name + "\" runs at " +
                                    number_text(hal::pca9685::actual_pwm_hz(d.oscillator_hz, d.prescale)) +
                                    " Hz, a period of " + number_text(period) +
                                    " µs; every pulse must be above 0 and below it");
        }
    }

    bus_simulation parse_bus_simulation(const json& j, const std::string& ptr) {
        bus_simulation b;
        if (!j.is_object()) {
            error(ptr, "\"sim\" must be an object like {\"request_ms\": 1, \"faults\": [...]}, found " +
                           formats::type_name(j));
            return b;
        }
        check_fields(j, ptr, {"request_ms", "faults"});
        if (j.contains("request_ms")) {
            b.request_ms =
                number(j["request_ms"], ptr + "/request_ms", "\"request_ms\" (each request's round trip)", 0, 10000)
                    .value_or(0);
        }
        if (!j.contains("faults")) {
            return b;
        }
        const json& faults = j["faults"];
        if (!faults.is_array()) {
            error(ptr + "/faults", "\"faults\" must be an array of {\"from\": s, \"to\": s, \"kind\": …}");
            return b;
        }
        if (faults.size() > max_sim_faults) {
            error(ptr + "/faults", "a device has at most " + std::to_string(max_sim_faults) + " faults, found " +
                                       std::to_string(faults.size()));
            return b;
        }
        static const std::map<std::string_view, bus_fault::kind> kinds = {
            {"timeout", bus_fault::kind::timeout},
            {"disconnected", bus_fault::kind::disconnected},
            {"exception", bus_fault::kind::exception}};
        for (std::size_t i = 0; i < faults.size(); ++i) {
            const std::string fp = ptr + "/faults/" + std::to_string(i);
            const json& f = faults[i];
            if (!f.is_object()) {
                error(fp, "a fault must be an object like {\"from\": 1, \"to\": 1.5, \"kind\": \"timeout\"}");
                continue;
            }
            check_fields(f, fp, {"from", "to", "kind"});
            bus_fault bf;
            bf.pointer = fp;
            if (!f.contains("from") || !f.contains("to")) {
                error(fp, "a fault needs \"from\" and \"to\" (seconds since the start of the run)");
                continue;
            }
            // Plain doubles, not optionals: GCC 12 at -O3 warns (maybe-uninitialized) on the latter.
            const double from = number(f["from"], fp + "/from", "\"from\" (seconds)", 0, 1e7).value_or(-1);
            const double to = number(f["to"], fp + "/to", "\"to\" (seconds)", 0, 1e7).value_or(-1);
            if (from >= 0 && to >= 0 && to <= from) {
                error(fp + "/to", "\"to\" must be later than \"from\"");
            }
            if (!f.contains("kind")) {
                error(fp, "missing \"kind\": timeout, disconnected or exception");
                continue;
            }
            const auto kind =
                name_in(f["kind"], fp + "/kind", "fault kind", kinds, {"timeout", "disconnected", "exception"});
            if (from >= 0 && to > from && kind) {
                bf.from_s = from;
                bf.to_s = to;
                bf.what = *kind;
                b.faults.push_back(bf);
            }
        }
        return b;
    }

    std::optional<linear_map> parse_map(const json& j, const std::string& ptr) {
        if (!j.is_object()) {
            error(ptr, "\"map\" must be an object like {\"in\": [0, 45], \"out\": [1000, 2000]}");
            return std::nullopt;
        }
        check_fields(j, ptr, {"in", "out"});
        if (!j.contains("in") || !j.contains("out")) {
            error(ptr, "a map needs both \"in\" (channel units) and \"out\" (device units)");
            return std::nullopt;
        }
        const auto in = numbers<2>(j["in"], ptr + "/in", "\"in\"", -1e9, 1e9);
        const auto out = numbers<2>(j["out"], ptr + "/out", "\"out\"", -1e12, 1e12);
        if (!in || !out) {
            return std::nullopt;
        }
        if ((*in)[0] == (*in)[1]) {
            error(ptr + "/in",
                  "the two \"in\" ends are equal (" + number_text((*in)[0]) + "): the map would divide by zero");
            return std::nullopt;
        }
        // Ends closer than this make the slope huge (or, near the smallest doubles, infinite):
        // no channel is authored that finely (keys are µs apart; Q16.16 steps by 1.5e-5).
        if (std::fabs((*in)[1] - (*in)[0]) < min_map_input_span) {
            error(ptr + "/in", "the two \"in\" ends are " + number_text(std::fabs((*in)[1] - (*in)[0])) +
                                   " apart; they must be at least " + number_text(min_map_input_span) +
                                   " apart (channel units)");
            return std::nullopt;
        }
        return linear_map{(*in)[0], (*in)[1], (*out)[0], (*out)[1]};
    }

    void parse_register_target(const json& j, const std::string& ptr, const char* address_field, int default_unit,
                               register_target& t, bool unit_range = false) {
        t.unit = int_field(j, ptr, "unit", 0, 255, false).value_or(default_unit);
        if (address_field != nullptr) {
            t.address = int_field(j, ptr, address_field, 0, 65535, true).value_or(0);
        }
        if (j.contains("format")) {
            if (auto f = name_in(j["format"], ptr + "/format", "register format", formats,
                                 {"u16", "s16", "u32", "s32", "f32"})) {
                t.format = *f;
            }
        }
        if (j.contains("word_order")) {
            if (auto w = name_in(j["word_order"], ptr + "/word_order", "word order", word_orders,
                                 {"high_first", "low_first"})) {
                t.order = *w;
            }
        }
        if (address_field != nullptr && t.address + register_count(t.format) - 1 > 65535) {
            error(ptr + "/" + address_field, "a 32-bit value at register " + std::to_string(t.address) +
                                                 " would run past the last register, 65535");
        }
        if (j.contains("map")) {
            if (auto m = parse_map(j["map"], ptr + "/map")) {
                t.map = *m;
            }
        }
        if (j.contains("limits")) {
            const std::string lp = ptr + "/limits";
            const json& l = j["limits"];
            if (!l.is_object()) {
                error(lp, "\"limits\" must be an object like {\"min\": 0, \"max\": 40}");
            } else {
                check_fields(l, lp, {"min", "max"});
                if (!l.contains("min") || !l.contains("max")) {
                    error(lp, "limits need both \"min\" and \"max\"");
                } else {
                    const std::optional<double> lo = number(l["min"], lp + "/min", "\"min\"", -1e9, 1e9);
                    const std::optional<double> hi = number(l["max"], lp + "/max", "\"max\"", -1e9, 1e9);
                    if (lo && hi) {
                        if (lo.value() > hi.value()) {
                            error(lp, "\"min\" " + number_text(lo.value()) + " is above \"max\" " +
                                          number_text(hi.value()));
                        } else {
                            t.limits = {true, lo.value(), hi.value()};
                        }
                    }
                }
            }
        }
        if (j.contains("reverse")) {
            if (!j["reverse"].is_boolean()) {
                error(ptr + "/reverse", "\"reverse\" must be true or false");
            } else {
                t.reverse = j["reverse"].get<bool>();
            }
        }
        if (j.contains("trim")) {
            t.trim = number(j["trim"], ptr + "/trim", "\"trim\"", -1e6, 1e6).value_or(0);
        }
        if (j.contains("max_speed")) {
            t.max_speed =
                number(j["max_speed"], ptr + "/max_speed", "\"max_speed\" (units per second)", 0, 1e9).value_or(0);
        }
        if (j.contains("max_acceleration")) {
            t.max_acceleration = number(j["max_acceleration"], ptr + "/max_acceleration",
                                        "\"max_acceleration\" (units per second²)", 0, 1e12)
                                     .value_or(0);
        }
        if (j.contains("off")) {
            t.off_word =
                number(j["off"], ptr + "/off", "\"off\" (the device value written at e-stop \"off\")", -1e12, 1e12)
                    .value_or(0);
        }
        parse_actuator(j, ptr, t.actuator, false);
        if (address_field != nullptr && j.contains("safe")) {
            if (auto v = number(j["safe"], ptr + "/safe", "\"safe\" (the safe pose, channel units)", -1e9, 1e9)) {
                set_safe(t, *v, ptr + "/safe");
            }
        }
        check_reachable(t, ptr, unit_range);
    }

    /// What the limits let reach the device must fit: a trim smaller than the limits' range
    /// (the limits bound the trimmed value), and the map of the limits within the register
    /// format (docs/rig-format.md, "From channel value to register").
    void check_reachable(const register_target& t, const std::string& ptr, bool unit_range) {
        if (t.limits.present && t.trim != 0 && std::fabs(t.trim) >= t.limits.max - t.limits.min) {
            error(ptr + "/trim", "\"trim\" " + number_text(t.trim) + " is as large as the range of \"limits\" (" +
                                     number_text(t.limits.min) + " … " + number_text(t.limits.max) +
                                     "): no trimmed value could stay within them");
            return;
        }
        double lo = t.limits.present ? t.limits.min : -HUGE_VAL, hi = t.limits.present ? t.limits.max : HUGE_VAL;
        if (unit_range) {
            lo = std::max(lo, 0.0);
            hi = std::min(hi, 1.0);
        }
        if (!std::isfinite(lo) || !std::isfinite(hi) || t.format == hal::modbus::register_format::f32) {
            return; // unbounded values saturate (and are counted); f32 holds any of them
        }
        const double d0 = t.map.apply(lo), d1 = t.map.apply(hi);
        const double d_lo = std::min(d0, d1), d_hi = std::max(d0, d1);
        double f_lo = 0, f_hi = 65535;
        switch (t.format) {
        case hal::modbus::register_format::u16: break;
        case hal::modbus::register_format::s16: f_lo = -32768, f_hi = 32767; break;
        case hal::modbus::register_format::u32: f_hi = 4294967295.0; break;
        case hal::modbus::register_format::s32: f_lo = -2147483648.0, f_hi = 2147483647.0; break;
        case hal::modbus::register_format::f32: break;
        }
        if (d_lo < f_lo - 0.5 || d_hi >= f_hi + 0.5) {
            error(ptr + "/map", "the limits " + number_text(lo) + " … " + number_text(hi) + " map to " +
                                    number_text(d_lo) + " … " + number_text(d_hi) +
                                    ", beyond what the register format holds (" + number_text(f_lo) + " … " +
                                    number_text(f_hi) + ")");
        }
    }

    // "actuator": {"type": "servo", …} on register targets, {"type": "valve", …} on lines and coils.
    void parse_actuator(const json& j, const std::string& ptr, actuator_model& a, bool digital) {
        if (!j.contains("actuator")) {
            return;
        }
        const std::string ap = ptr + "/actuator";
        const json& o = j["actuator"];
        if (!o.is_object()) {
            error(ap, "\"actuator\" must be an object like {\"type\": \"servo\", \"seconds_per_60deg\": 0.1}");
            return;
        }
        static const std::map<std::string_view, actuator_kind> kinds = {
            {"servo", actuator_kind::servo}, {"valve", actuator_kind::valve}, {"none", actuator_kind::none}};
        if (digital) {
            check_fields(o, ap, {"type", "min_on_ms", "min_off_ms"});
        } else {
            check_fields(o, ap, {"type", "seconds_per_60deg", "deadband_us", "resolution_us", "tracking_error"});
        }
        if (o.contains("type")) {
            const std::vector<std::string_view> allowed = digital ? std::vector<std::string_view>{"valve", "none"}
                                                                  : std::vector<std::string_view>{"servo", "none"};
            if (auto k = name_in(o["type"], ap + "/type", "actuator type", kinds, allowed)) {
                a.kind = *k;
            }
        }
        auto num = [&](const char* name, double lo, double hi, double& out) {
            if (o.contains(name)) {
                out = number(o[name], ap + "/" + name, std::string("\"") + name + "\"", lo, hi).value_or(out);
            }
        };
        num("seconds_per_60deg", 0.001, 100, a.seconds_per_60deg);
        num("deadband_us", 0, 1000, a.deadband_us);
        num("resolution_us", 0, 1000, a.resolution_us);
        num("tracking_error", 0, 1e9, a.tracking_error);
        num("min_on_ms", 0, 60000, a.min_on_ms);
        num("min_off_ms", 0, 60000, a.min_off_ms);
    }

    void set_safe(register_target& t, double v, const std::string& where) {
        if (t.limits.present && (v < t.limits.min || v > t.limits.max)) {
            error(where, "the safe pose " + number_text(v) + " is outside the limits [" + number_text(t.limits.min) +
                             ", " + number_text(t.limits.max) + "]");
            return;
        }
        t.has_safe = true;
        t.safe = v;
    }

    void parse_estop(const json& j, const std::string& ptr, output_model& o, bool has_safe) {
        o.estop = has_safe ? estop_action::safe : estop_action::hold;
        if (j.contains("estop")) {
            if (auto a = name_in(j["estop"], ptr + "/estop", "e-stop action", estop_actions, {"hold", "safe", "off"})) {
                if (*a == estop_action::safe && !has_safe) {
                    error(ptr + "/estop", "\"estop\": \"safe\" needs a safe pose (\"safe\")");
                }
                o.estop = *a;
            }
        }
    }

    void parse_input(const json& j, const std::string& ptr, input_model& in, const rig_model& rig,
                     const std::map<std::string, std::size_t>& device_index) {
        in.pointer = ptr;
        if (!j.is_object()) {
            error(ptr, "an input must be an object like {\"device\": \"pins\", \"line\": 5}");
            return;
        }
        check_fields(j, ptr, {"device", "line", "active", "debounce_ms", "description"});
        in.device = string_field(j, ptr, "device", true).value_or("");
        in.line = int_field(j, ptr, "line", 0, 1023, true).value_or(0);
        if (j.contains("active")) {
            const json& a = j["active"];
            if (!a.is_string() || (a != "high" && a != "low")) {
                error(ptr + "/active", "\"active\" must be \"high\" or \"low\"");
            } else {
                in.active_high = a == "high";
            }
        }
        if (j.contains("debounce_ms")) {
            in.debounce_ms = number(j["debounce_ms"], ptr + "/debounce_ms", "\"debounce_ms\"", 0, 10000).value_or(20);
        }
        if (!in.device.empty()) {
            const auto it = device_index.find(in.device);
            if (it == device_index.end()) {
                error(ptr + "/device", "unknown device \"" + in.device + "\"");
                return;
            }
            const device_type t = rig.devices[it->second].type;
            if (t != device_type::gpiod && t != device_type::sim) {
                error(ptr + "/device", "inputs are GPIO lines: \"" + in.device + "\" must be a gpiod (or sim) device");
                return;
            }
        }
        in.present = true;
    }

    void parse_inputs(const json& j, const std::string& ptr, rig_model& rig,
                      const std::map<std::string, std::size_t>& device_index) {
        if (!j.is_object()) {
            error(ptr, "\"inputs\" must be an object with \"start\", \"stop\", \"estop\" and/or \"reset\"");
            return;
        }
        check_fields(j, ptr, {"start", "stop", "estop", "reset"});
        std::pair<const char*, input_model*> roles[] = {{"start", &rig.inputs.start},
                                                        {"stop", &rig.inputs.stop},
                                                        {"estop", &rig.inputs.estop},
                                                        {"reset", &rig.inputs.reset}};
        std::map<std::pair<std::string, int>, std::string> used;
        for (auto& [name, model] : roles) {
            if (!j.contains(name)) {
                continue;
            }
            const std::string p = ptr + "/" + name;
            parse_input(j[name], p, *model, rig, device_index);
            if (model->present) {
                const auto [it, fresh] = used.emplace(std::make_pair(model->device, model->line), p);
                if (!fresh) {
                    error(p + "/line", "line " + std::to_string(model->line) + " of \"" + model->device +
                                           "\" is already the input " + it->second);
                }
                for (const output_model& o : rig.outputs) {
                    if (o.kind == output_kind::line && o.device == model->device && o.line == model->line) {
                        error(p + "/line", "line " + std::to_string(model->line) + " of \"" + model->device +
                                               "\" is an output (" + o.pointer + ")");
                    }
                }
            }
        }
    }

    void parse_digital(const json& j, const std::string& ptr, output_model& o) {
        if (j.contains("threshold")) {
            o.threshold = number(j["threshold"], ptr + "/threshold", "\"threshold\"", -1e9, 1e9).value_or(0.5);
        }
        if (j.contains("hysteresis")) {
            o.hysteresis = number(j["hysteresis"], ptr + "/hysteresis", "\"hysteresis\"", 0, 1e9).value_or(0);
        }
        if (j.contains("min_on_ms")) {
            o.min_on_ms = number(j["min_on_ms"], ptr + "/min_on_ms", "\"min_on_ms\"", 0, 3.6e6).value_or(0);
        }
        if (j.contains("min_off_ms")) {
            o.min_off_ms = number(j["min_off_ms"], ptr + "/min_off_ms", "\"min_off_ms\"", 0, 3.6e6).value_or(0);
        }
        // A digital output always has a safe level (off unless told): its e-stop defaults to it.
        if (j.contains("safe")) {
            if (!j["safe"].is_boolean()) {
                error(ptr + "/safe", "\"safe\" of a line or coil must be true (on) or false (off)");
            } else {
                o.safe_level = j["safe"].get<bool>();
            }
        }
        parse_estop(j, ptr, o, true);
        parse_actuator(j, ptr, o.valve, true);
    }

    // A live pan-tilt (docs/rig-format.md, "Live outputs"): where the head is in the room, and
    // how a point from outside takes over from the show and gives it back.
    void parse_live(const json& j, const std::string& ptr, output_model& o) {
        if (j.contains("live")) {
            if (!j["live"].is_boolean()) {
                error(ptr + "/live", "\"live\" must be true or false");
            } else {
                o.live = j["live"].get<bool>();
            }
        }
        if (!o.live) {
            for (const char* m : {"mount", "blend_ms", "ttl_ms"}) {
                if (j.contains(m)) {
                    error(ptr + "/" + m, std::string("\"") + m + "\" is for a live output (\"live\": true)");
                }
            }
            return;
        }
        if (j.contains("blend_ms")) {
            o.blend_ms = number(j["blend_ms"], ptr + "/blend_ms", "\"blend_ms\"", 0, 60000).value_or(o.blend_ms);
        }
        if (j.contains("ttl_ms")) {
            o.ttl_ms = number(j["ttl_ms"], ptr + "/ttl_ms", "\"ttl_ms\"", 10, 3.6e6).value_or(o.ttl_ms);
        }
        if (!j.contains("mount")) {
            return; // at the room's origin, its axes the room's
        }
        const std::string mp = ptr + "/mount";
        const json& m = j["mount"];
        if (!m.is_object()) {
            error(mp, "\"mount\" must be an object like {\"position\": [x, y, z], \"euler\": {\"order\": \"ZYX\", "
                      "\"deg\": [90, 0, 0]}}");
            return;
        }
        check_fields(m, mp, {"position", "euler"});
        if (m.contains("position")) {
            if (auto p = numbers<3>(m["position"], mp + "/position", "\"position\" [x, y, z] in metres", -1e4, 1e4)) {
                o.mount_position = *p;
            }
        }
        if (m.contains("euler")) {
            const std::string ep = mp + "/euler";
            const json& e = m["euler"];
            if (!e.is_object()) {
                error(ep, "\"euler\" must be an object like {\"order\": \"ZYX\", \"deg\": [90, 0, 0]}");
                return;
            }
            check_fields(e, ep, {"order", "deg"});
            core::euler_order order{};
            if (!e.contains("order") || !e["order"].is_string() ||
                !core::parse_euler_order(e["order"].get<std::string>().c_str(), order)) {
                error(ep + (e.contains("order") ? "/order" : ""), "\"order\" must be an Euler order such as \"ZYX\" "
                                                                  "(XYZ XZY YXZ YZX ZXY ZYX XYX XZX YXY YZY ZXZ ZYZ)");
                return;
            }
            if (!e.contains("deg")) {
                error(ep, "missing \"deg\": [a, b, c], the three angles in degrees");
                return;
            }
            if (auto a = numbers<3>(e["deg"], ep + "/deg", "Euler angles", -360, 360)) {
                const core::quat<double> q =
                    core::from_euler(order, core::vec3<double>{(*a)[0] * deg, (*a)[1] * deg, (*a)[2] * deg});
                o.mount_rotation = {q.w, q.x, q.y, q.z};
            }
        }
    }

    /// An output's members beside the ones every output has (channel, device, description).
    void output_fields(const json& j, const std::string& ptr, std::vector<std::string_view> members) {
        members.insert(members.end(), {"channel", "device", "description"});
        check_fields(j, ptr, members);
    }

    /// One servo-like target, of a register (Modbus, sim: `address_field` "register") or of a
    /// PCA9685 channel (`pca`: "pwm" or "channel_index", a pulse in µs) — its own members
    /// checked, then parsed.
    void parse_servo(const json& j, const std::string& ptr, int unit, const device_model* pca,
                     std::vector<std::string_view> more, register_target& t) {
        static const std::vector<std::string_view> servo = {"map",       "limits",           "reverse", "trim",
                                                            "max_speed", "max_acceleration", "safe",    "actuator"};
        more.insert(more.end(), servo.begin(), servo.end());
        if (pca != nullptr) {
            more.insert(more.end(), {"pwm", "channel_index"});
            check_fields(j, ptr, more);
            const char* field = pwm_field(j, ptr);
            parse_register_target(j, ptr, field, 0, t);
            pca9685_target(j, ptr, field, *pca, false, t);
        } else {
            more.insert(more.end(), {"register", "unit", "format", "word_order", "off"});
            check_fields(j, ptr, more);
            parse_register_target(j, ptr, "register", unit, t);
        }
    }

    void parse_pan_tilt(const json& j, const std::string& ptr, int unit, const device_model* pca, output_model& o) {
        o.kind = output_kind::pan_tilt;
        output_fields(j, ptr, {"pan", "tilt", "axes", "estop", "live", "mount", "blend_ms", "ttl_ms"});
        parse_live(j, ptr, o);
        for (const char* axis : {"pan", "tilt"}) {
            const std::string ap = ptr + "/" + axis;
            if (!j.contains(axis) || !j[axis].is_object()) {
                error(j.contains(axis) ? ap : ptr, std::string("a pan-tilt output needs \"") + axis + "\": {\"" +
                                                       (pca != nullptr ? "pwm" : "register") + "\": …, \"map\": …}");
                continue;
            }
            parse_servo(j[axis], ap, unit, pca, {}, axis[0] == 'p' ? o.pan : o.tilt);
        }
        if (j.contains("axes")) {
            const std::string xp = ptr + "/axes";
            const json& a = j["axes"];
            check_fields(a, xp, {"pan", "tilt"});
            auto axis_of = [&](const char* name, char& out) {
                if (a.contains(name)) {
                    const json& v = a[name];
                    if (!v.is_string() || v.get<std::string>().size() != 1 ||
                        std::string("XYZ").find(v.get<std::string>()[0]) == std::string::npos) {
                        error(xp + "/" + name, std::string("\"") + name + "\" must be \"X\", \"Y\" or \"Z\"");
                    } else {
                        out = v.get<std::string>()[0];
                    }
                }
            };
            axis_of("pan", o.pan_axis);
            axis_of("tilt", o.tilt_axis);
            if (o.pan_axis == o.tilt_axis) {
                error(xp, "pan and tilt must turn about different axes");
            }
        }
        if (o.pan.has_safe != o.tilt.has_safe) {
            error(ptr, "give a \"safe\" pose for both pan and tilt, or for neither");
        }
        parse_estop(j, ptr, o, o.pan.has_safe && o.tilt.has_safe);
    }

    /// An RGB LED: three registers ("registers") or three PCA9685 channels ("pwms", duties),
    /// one map, limits and gamma for all three.
    void parse_rgb(const json& j, const std::string& ptr, int unit, const device_model* pca, output_model& o) {
        o.kind = output_kind::rgb;
        const char* field = pca != nullptr ? "pwms" : "registers";
        std::vector<std::string_view> members = {field,  "map",   "limits",  "gamma", "max_speed", "max_acceleration",
                                                 "safe", "estop", "actuator"};
        if (pca == nullptr) {
            members.insert(members.end(), {"unit", "format", "word_order", "off"});
        }
        output_fields(j, ptr, members);
        const auto addresses = numbers<3>(j[field], ptr + "/" + field, std::string("\"") + field + "\" [r, g, b]", 0,
                                          pca != nullptr ? 15 : 65535);
        // One format, map and limits for the three components; an address each.
        parse_register_target(j, ptr, nullptr, unit, o.rgb[0], true);
        if (pca != nullptr) {
            pca9685_target(j, ptr, nullptr, *pca, true, o.rgb[0]);
        }
        o.rgb[1] = o.rgb[2] = o.rgb[0];
        for (std::size_t c = 0; c < 3; ++c) {
            o.rgb[c].address = addresses ? static_cast<int>((*addresses)[c]) : 0;
            if (pca == nullptr && o.rgb[c].address + register_count(o.rgb[c].format) - 1 > 65535) {
                error(ptr + "/registers/" + std::to_string(c), "a 32-bit value there would run past register 65535");
            }
        }
        if (j.contains("gamma")) {
            o.gamma = number(j["gamma"], ptr + "/gamma", "\"gamma\"", 0.1, 5).value_or(1);
        }
        if (j.contains("safe")) {
            if (auto s3 = numbers<3>(j["safe"], ptr + "/safe", "\"safe\" [r, g, b]", 0, 1)) {
                for (std::size_t c = 0; c < 3; ++c) {
                    set_safe(o.rgb[c], (*s3)[c], ptr + "/safe");
                }
            }
        }
        parse_estop(j, ptr, o, o.rgb[0].has_safe);
    }

    // An output on a PCA9685: a servo or an LED duty on "pwm" N, an RGB LED on "pwms" [r, g, b],
    // a pan-tilt whose "pan" and "tilt" each name a "pwm". No units, formats or "off" words: a
    // channel's word is its pulse (or duty), and e-stop "off" is the chip's full-off bit.
    void parse_pca9685_output(const json& j, const std::string& ptr, const device_model& d, output_model& o) {
        if (j.contains("pan") || j.contains("tilt")) {
            parse_pan_tilt(j, ptr, 0, &d, o);
        } else if (j.contains("pwms")) {
            parse_rgb(j, ptr, 0, &d, o);
        } else if (j.contains("pwm") || j.contains("channel_index")) {
            o.kind = output_kind::reg;
            bool duty = false;
            if (j.contains("duty")) {
                if (!j["duty"].is_boolean()) {
                    error(ptr + "/duty", "\"duty\" must be true (an LED: 0 … 1 of the period) or false (a servo)");
                } else {
                    duty = j["duty"].get<bool>();
                }
            }
            if (!duty) {
                parse_servo(j, ptr, 0, &d, {"channel", "device", "description", "duty", "gamma", "estop"}, o.target);
                if (j.contains("gamma")) {
                    error(ptr + "/gamma", "\"gamma\" is for an LED (\"duty\": true)");
                }
            } else {
                output_fields(j, ptr,
                              {"pwm", "channel_index", "duty", "gamma", "map", "limits", "reverse", "trim", "max_speed",
                               "max_acceleration", "safe", "estop", "actuator"});
                const char* field = pwm_field(j, ptr);
                parse_register_target(j, ptr, field, 0, o.target, true);
                pca9685_target(j, ptr, field, d, true, o.target);
                if (j.contains("gamma")) {
                    o.gamma = number(j["gamma"], ptr + "/gamma", "\"gamma\"", 0.1, 5).value_or(1);
                }
            }
            parse_estop(j, ptr, o, o.target.has_safe);
        } else {
            error(ptr, "an output on a PCA9685 needs \"pwm\": its channel, 0 … 15 (or \"pwms\": [r, g, b] for an "
                       "RGB LED, or \"pan\" and \"tilt\" each with a \"pwm\")");
        }
    }

    output_model parse_output(const json& j, const std::string& ptr, const rig_model& rig,
                              const std::map<std::string, std::size_t>& device_index) {
        output_model o;
        o.pointer = ptr;
        if (!j.is_object()) {
            error(ptr, "an output must be an object, found " + formats::type_name(j));
            return o;
        }
        o.channel = string_field(j, ptr, "channel", true).value_or("");
        o.device = string_field(j, ptr, "device", true).value_or("");
        const device_model* dev = nullptr;
        if (!o.device.empty()) {
            const auto it = device_index.find(o.device);
            if (it == device_index.end()) {
                std::vector<std::string_view> names;
                for (const auto& d : rig.devices) {
                    names.push_back(d.name);
                }
                error(ptr + "/device", "unknown device \"" + o.device + "\"" + formats::did_you_mean(o.device, names) +
                                           "; the rig's devices: " + formats::list_of(names));
            } else {
                dev = &rig.devices[it->second];
            }
        }
        const int unit = dev ? dev->unit : 1;
        const bool modbus_ok = !dev || is_modbus(dev->type) || dev->type == device_type::sim;
        if (dev && dev->type == device_type::pca9685) {
            parse_pca9685_output(j, ptr, *dev, o);
            return o;
        }
        if (j.contains("pan") || j.contains("tilt")) {
            parse_pan_tilt(j, ptr, unit, nullptr, o);
        } else if (j.contains("registers")) {
            parse_rgb(j, ptr, unit, nullptr, o);
        } else if (j.contains("register")) {
            o.kind = output_kind::reg;
            parse_servo(j, ptr, unit, nullptr, {"channel", "device", "description", "estop"}, o.target);
            parse_estop(j, ptr, o, o.target.has_safe);
        } else if (j.contains("coil")) {
            o.kind = output_kind::coil;
            output_fields(
                j, ptr,
                {"coil", "unit", "threshold", "hysteresis", "min_on_ms", "min_off_ms", "safe", "estop", "actuator"});
            o.target.unit = int_field(j, ptr, "unit", 0, 255, false).value_or(unit);
            o.coil = int_field(j, ptr, "coil", 0, 65535, true).value_or(0);
            parse_digital(j, ptr, o);
        } else if (j.contains("line")) {
            o.kind = output_kind::line;
            output_fields(j, ptr,
                          {"line", "threshold", "hysteresis", "min_on_ms", "min_off_ms", "safe", "estop", "actuator"});
            o.line = int_field(j, ptr, "line", 0, 1023, true).value_or(0);
            parse_digital(j, ptr, o);
            if (dev && dev->type != device_type::gpiod && dev->type != device_type::sim) {
                error(ptr + "/device",
                      "a \"line\" output needs a gpiod (or sim) device; \"" + dev->name + "\" is Modbus");
            }
            return o;
        } else {
            error(ptr,
                  "an output needs one of \"register\", \"registers\" (RGB), \"coil\", \"line\" or \"pan\"/\"tilt\"");
            return o;
        }
        if (!modbus_ok) {
            error(ptr + "/device",
                  "register and coil outputs need a Modbus (or sim) device; \"" + dev->name + "\" is gpiod");
        }
        return o;
    }

    // Registers of two outputs on one device and unit must not overlap; coils and lines must
    // not repeat.
    void check_overlaps(const rig_model& rig, const std::map<std::string, std::size_t>&) {
        struct span_use {
            int first, last;
            std::string pointer;
        };
        std::map<std::pair<std::string, int>, std::vector<span_use>> registers;
        std::map<std::tuple<std::string, int, int>, std::string> coils;
        std::map<std::pair<std::string, int>, std::string> lines;
        auto use = [&](const output_model& o, const register_target& t, const std::string& where) {
            const int last = t.address + register_count(t.format) - 1;
            auto& list = registers[{o.device, t.unit}];
            for (const span_use& u : list) {
                if (t.address <= u.last && last >= u.first && t.pwm != pwm_signal::none) {
                    error(where, "PWM channel " + std::to_string(t.address) + " of \"" + o.device +
                                     "\" is already driven by " + u.pointer);
                    return;
                }
                if (t.address <= u.last && last >= u.first) {
                    error(where, "registers " + std::to_string(t.address) + "…" + std::to_string(last) + " on unit " +
                                     std::to_string(t.unit) + " of \"" + o.device + "\" overlap those of " + u.pointer);
                    return;
                }
            }
            list.push_back({t.address, last, where});
        };
        for (const output_model& o : rig.outputs) {
            if (o.device.empty()) {
                continue;
            }
            const bool pwm = (o.kind == output_kind::reg && o.target.pwm != pwm_signal::none) ||
                             (o.kind == output_kind::rgb && o.rgb[0].pwm != pwm_signal::none) ||
                             (o.kind == output_kind::pan_tilt && o.pan.pwm != pwm_signal::none);
            switch (o.kind) {
            case output_kind::reg: use(o, o.target, o.pointer + (pwm ? "/pwm" : "/register")); break;
            case output_kind::rgb:
                for (int c = 0; c < 3; ++c) {
                    use(o, o.rgb[static_cast<std::size_t>(c)],
                        o.pointer + (pwm ? "/pwms/" : "/registers/") + std::to_string(c));
                }
                break;
            case output_kind::pan_tilt:
                use(o, o.pan, o.pointer + (pwm ? "/pan/pwm" : "/pan/register"));
                use(o, o.tilt, o.pointer + (pwm ? "/tilt/pwm" : "/tilt/register"));
                break;
            case output_kind::coil: {
                const auto [it, fresh] = coils.emplace(std::make_tuple(o.device, o.target.unit, o.coil), o.pointer);
                if (!fresh) {
                    error(o.pointer + "/coil", "coil " + std::to_string(o.coil) + " of \"" + o.device +
                                                   "\" is already driven by " + it->second);
                }
                break;
            }
            case output_kind::line: {
                const auto [it, fresh] = lines.emplace(std::make_pair(o.device, o.line), o.pointer);
                if (!fresh) {
                    error(o.pointer + "/line", "line " + std::to_string(o.line) + " of \"" + o.device +
                                                   "\" is already driven by " + it->second);
                }
                break;
            }
            }
        }
        // A device's frame holds at most hal::max_frame_registers words and max_frame_coils
        // coils (the sinks preallocate that much): refuse more here rather than drop at run time.
        std::map<std::string, std::size_t> words, coil_count;
        std::map<std::string, std::string> last_pointer;
        for (const auto& [key, spans] : registers) {
            for (const span_use& u : spans) {
                words[key.first] += static_cast<std::size_t>(u.last - u.first + 1);
                last_pointer[key.first] = u.pointer;
            }
        }
        for (const auto& [key, pointer] : coils) {
            ++coil_count[std::get<0>(key)];
        }
        for (const auto& [device, n] : words) {
            if (n > hal::max_frame_registers) {
                error(last_pointer[device], "device \"" + device + "\" has " + std::to_string(n) +
                                                " registers to write each tick; at most " +
                                                std::to_string(hal::max_frame_registers) + " fit in a frame");
            }
        }
        for (const auto& [device, n] : coil_count) {
            if (n > hal::max_frame_coils) {
                error("/outputs", "device \"" + device + "\" has " + std::to_string(n) + " coils; at most " +
                                      std::to_string(hal::max_frame_coils) + " fit in a frame");
            }
        }
    }
};

const char* required_type(output_kind k) {
    switch (k) {
    case output_kind::rgb: return "vec3";
    case output_kind::pan_tilt: return "quat";
    default: return "scalar";
    }
}

const char* type_word(core::channel_type t) {
    switch (t) {
    case core::channel_type::scalar: return "scalar";
    case core::channel_type::vec3: return "vec3";
    case core::channel_type::quat: return "quat";
    }
    return "?";
}

} // namespace

rig_load_result load_rig_text(std::string_view text, const std::string& file_name) {
    rig_load_result result;
    result.text = text;
    formats::load_document<rig_model, rig_parser>(result.text, file_name, result.rig, result.problems);
    return result;
}

rig_load_result load_rig_file(const std::string& path) {
    rig_load_result result;
    const std::optional<std::string> text =
        formats::read_document_file(path, max_rig_file_bytes, "rig", result.problems);
    return text ? load_rig_text(*text, path) : result;
}

std::vector<formats::diagnostic> check_rig_against_show(const rig_model& rig, const show::show_model& show,
                                                        std::string_view rig_text, const std::string& rig_file) {
    formats::json_checker checker(rig_file, rig_text);
    std::vector<std::string_view> names;
    for (const auto& ch : show.channels) {
        names.push_back(ch.name);
    }
    for (const output_model& o : rig.outputs) {
        const auto it = std::find_if(show.channels.begin(), show.channels.end(),
                                     [&](const show::channel_model& ch) { return ch.name == o.channel; });
        if (it == show.channels.end()) {
            checker.error(o.pointer + "/channel", "the show has no channel \"" + o.channel + "\"" +
                                                      formats::did_you_mean(o.channel, names) +
                                                      "; its channels: " + formats::list_of(names));
            continue;
        }
        const std::string want = required_type(o.kind);
        if (want != type_word(it->type)) {
            const char* what = o.kind == output_kind::pan_tilt ? "a pan-tilt output"
                               : o.kind == output_kind::rgb    ? "an RGB output"
                                                               : "this output";
            checker.error(o.pointer + "/channel", std::string(what) + " needs a " + want + " channel; \"" + o.channel +
                                                      "\" is " + type_word(it->type));
        }
    }
    return checker.take_problems();
}

show_and_rig load_show_and_rig(const std::string& show_file, const std::string& rig_file) {
    show_and_rig r;
    r.show = show::load_show_file(show_file);
    r.problems = r.show.problems;
    if (!rig_file.empty()) {
        r.rig = load_rig_file(rig_file);
        r.problems.insert(r.problems.end(), r.rig.problems.begin(), r.rig.problems.end());
        if (r.show.show && r.rig.rig) {
            const auto cross = check_rig_against_show(*r.rig.rig, *r.show.show, r.rig.text, rig_file);
            r.problems.insert(r.problems.end(), cross.begin(), cross.end());
        }
    }
    return r;
}

} // namespace kr::rig
