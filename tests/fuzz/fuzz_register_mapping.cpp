// A register output's whole path, from the rig text to the words on the wire, on arbitrary
// settings and channel values. The fuzzer's bytes choose the format, the word order, the map,
// the limits, trim and reverse; they become a rig file that goes through the rig loader like a
// user's. For every rig the loader accepts, and every channel value:
//   - double: the device value is the rig's rule computed here independently in long double —
//     trim, clamp to the limits, mirror within the map's input, the linear map — and the words
//     are that value rounded to nearest (ties away from zero) and saturated to the format;
//   - Q16.16 (what a microcontroller sends): within a count of the double words, unless the
//     value lies where the two number types round differently (stated below);
//   - any two words decode to a value that encodes back to the same words (f32: unless NaN).
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "fuzz/fuzz_support.hpp"
#include "kr/core/number/fixed.hpp"
#include "kr/firmware/player/output_mapping.hpp"
#include "kr/firmware/player/rig_tables_builder.hpp"
#include "kr/formats/rig/rig_loader.hpp"

namespace {

using namespace kr;
using hal::modbus::register_format;

constexpr const char* format_names[] = {"u16", "s16", "u32", "s32", "f32"};

std::string number_text(double v) {
    if (!std::isfinite(v)) {
        return "1e999"; // JSON has no NaN or infinity: an overflowing literal (the loader refuses it)
    }
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

struct settings {
    int format = 0;
    bool low_first = false;
    double in0 = 0, in1 = 1, out0 = 0, out1 = 1;
    bool has_limits = false;
    double lo = 0, hi = 0;
    bool reverse = false;
    double trim = 0;
};

std::string rig_text(const settings& s) {
    std::string o = R"({"channel": "jaw", "device": "d", "register": 0, "format": ")";
    o += format_names[s.format];
    o += R"(", "word_order": ")";
    o += s.low_first ? "low_first" : "high_first";
    o += R"(", "map": {"in": [)" + number_text(s.in0) + ", " + number_text(s.in1) + "], \"out\": [" +
         number_text(s.out0) + ", " + number_text(s.out1) + "]}";
    if (s.has_limits) {
        o += R"(, "limits": {"min": )" + number_text(s.lo) + ", \"max\": " + number_text(s.hi) + "}";
    }
    o += std::string(", \"reverse\": ") + (s.reverse ? "true" : "false") + ", \"trim\": " + number_text(s.trim) + "}";
    return R"({"keyrig_rig": 1, "devices": [{"name": "d", "type": "modbus-tcp", "host": "127.0.0.1", "port": 502}], )"
           R"("outputs": [)" +
           o + "]}";
}

/// The rig's rule, in long double: what the register should hold before rounding.
long double reference_device_value(const settings& s, double x) {
    long double v = static_cast<long double>(x) + s.trim;
    if (s.has_limits) {
        v = v < s.lo ? s.lo : (v > s.hi ? s.hi : v);
    }
    if (s.reverse) {
        v = static_cast<long double>(s.in0) + s.in1 - v;
    }
    return s.out0 + (v - s.in0) * (static_cast<long double>(s.out1) - s.out0) / (static_cast<long double>(s.in1) - s.in0);
}

long double format_min(register_format f) {
    switch (f) {
    case register_format::s16: return -32768.0L;
    case register_format::s32: return -2147483648.0L;
    case register_format::f32: return -std::numeric_limits<float>::max();
    default: return 0;
    }
}
long double format_max(register_format f) {
    switch (f) {
    case register_format::u16: return 65535.0L;
    case register_format::s16: return 32767.0L;
    case register_format::u32: return 4294967295.0L;
    case register_format::s32: return 2147483647.0L;
    default: return std::numeric_limits<float>::max();
    }
}

/// Rounded to nearest, ties away from zero, saturated to the format.
long double reference_word_value(long double v, register_format f) {
    if (f != register_format::f32) {
        v = v < 0 ? std::ceil(v - 0.5L) : std::floor(v + 0.5L);
    }
    return v < format_min(f) ? format_min(f) : (v > format_max(f) ? format_max(f) : v);
}

void words_round_trip(fuzz::byte_reader& in) {
    hal::modbus::encoded_words w;
    w.word[0] = in.take<std::uint16_t>();
    w.word[1] = in.take<std::uint16_t>();
    for (int f = 0; f < 5; ++f) {
        for (auto order : {hal::modbus::word_order::high_first, hal::modbus::word_order::low_first}) {
            const auto format = static_cast<register_format>(f);
            const double v = hal::modbus::decode(w, format, order);
            if (std::isnan(v)) {
                continue;
            }
            const auto back = hal::modbus::encode(v, format, order);
            KR_FUZZ_CHECK(back.count == hal::modbus::register_count(format));
            KR_FUZZ_CHECK(!back.saturated);
            KR_FUZZ_CHECK(back.word[0] == w.word[0]);
            KR_FUZZ_CHECK(back.count == 1 || back.word[1] == w.word[1]);
        }
    }
}

/// What the fuzzer chose, printed before a broken property stops the run.
void print_case(const settings& s, double x, long double got, long double want) {
    std::fprintf(stderr,
                 "format %s %s, map in [%.17g, %.17g] out [%.17g, %.17g], limits %s [%.17g, %.17g], reverse %d, "
                 "trim %.17g; channel value %.17g: got %.17Lg, want %.17Lg\n",
                 format_names[s.format], s.low_first ? "low_first" : "high_first", s.in0, s.in1, s.out0, s.out1,
                 s.has_limits ? "on" : "off", s.lo, s.hi, s.reverse ? 1 : 0, s.trim, x, got, want);
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    fuzz::byte_reader in(data, size);
    words_round_trip(in);

    settings s;
    s.format = static_cast<int>(in.choose(5));
    s.low_first = in.choose(2) == 1;
    s.in0 = in.number(), s.in1 = in.number(), s.out0 = in.number(), s.out1 = in.number();
    s.has_limits = in.choose(2) == 1;
    s.lo = in.number(), s.hi = in.number();
    s.reverse = in.choose(2) == 1;
    s.trim = in.number();
    const std::string text = rig_text(s);
    const rig::rig_load_result r = rig::load_rig_text(text, "fuzz.rig.json");
    if (!r.rig) {
        KR_FUZZ_CHECK(!r.problems.empty());
        return 0;
    }
    const std::string channels[] = {"jaw"};
    const auto d = player::build_rig_tables<double>(*r.rig, channels);
    const auto q = player::build_rig_tables<core::q16_16>(*r.rig, channels);
    KR_FUZZ_CHECK(d.axes.size() == 1 && d.problems.empty());
    const auto format = static_cast<register_format>(s.format);
    const auto order = s.low_first ? hal::modbus::word_order::low_first : hal::modbus::word_order::high_first;

    for (int i = 0; i < 8; ++i) {
        const double x = in.number();
        const auto m = player::map_register(d.axes[0], x);
        KR_FUZZ_CHECK(m.words.count == hal::modbus::register_count(format));
        if (!std::isfinite(x) || std::fabs(x) > 1e12) {
            continue; // no curve of a valid show gets near (values ±30000); only "no crash" is asked
        }
        const long double ref = reference_device_value(s, x);
        // double's rounding, relative to the magnitudes the map combines
        const long double slope =
            std::fabs((static_cast<long double>(s.out1) - s.out0) / (static_cast<long double>(s.in1) - s.in0));
        const long double scale = 1.0L + std::fabs(s.out0) + std::fabs(s.out1) + std::fabs(ref) +
                                  slope * (std::fabs(x) + std::fabs(s.trim) + std::fabs(s.in0) + std::fabs(s.in1));
        if (!(std::fabs(static_cast<long double>(m.device_value) - ref) <= 1e-9L * scale)) {
            print_case(s, x, static_cast<long double>(m.device_value), ref);
        }
        KR_FUZZ_CHECK(std::fabs(static_cast<long double>(m.device_value) - ref) <= 1e-9L * scale);
        const double sent = hal::modbus::decode(m.words, format, order);
        const long double want = reference_word_value(ref, format);
        // Rounding of a value within 1e-9 of a half count may go either way.
        // f32: float's rounding on top of double's (the device value's own error, above).
        const long double tolerance = format == register_format::f32 ? std::fabs(want) * 1e-7L + 1e-9L * scale : 1.0L;
        if (!(std::fabs(static_cast<long double>(sent) - want) <= tolerance)) {
            print_case(s, x, sent, want);
        }
        KR_FUZZ_CHECK(std::fabs(static_cast<long double>(sent) - want) <= tolerance);

        // The same in Q16.16, where the rig and the value fit it (the tables say when not).
        // Q16.16 holds ±32768: compared where every step of the rule stays inside it (beyond,
        // fixed point saturates — docs/show-format.md keeps values within ±30000).
        const long double trimmed = static_cast<long double>(x) + s.trim;
        const long double mirrored = static_cast<long double>(s.in0) + s.in1 - trimmed;
        if (!q.problems.empty() || std::fabs(x) >= 30000.0 || std::fabs(trimmed) >= 30000.0L ||
            (s.reverse && std::fabs(mirrored) >= 30000.0L)) {
            continue;
        }
        const auto fx = core::q16_16::from_double(x);
        const auto mq = player::map_register(q.axes[0], fx);
        const double sent_q = hal::modbus::decode(mq.words, format, order);
        // Q16.16 carries x, trim, the limits and the map's ends to 2^-17; the map's slope
        // magnifies that, and the slope itself, taken through the rounded ends (so that each end
        // maps exactly), is off by up to 2^-16 / |in1 − in0| of itself.
        const long double lsb = 1.0L / 65536.0L;
        const long double from_out0 = std::fabs(static_cast<long double>(ref) - s.out0);
        const long double q_tolerance = slope * 4.0L * lsb + from_out0 * 2.0L * lsb / std::fabs(s.in1 - s.in0) + 1.0L +
                                        (format == register_format::f32 ? std::fabs(want) * 1e-6L : 0);
        if (!(std::fabs(static_cast<long double>(sent_q) - want) <= q_tolerance)) {
            print_case(s, x, sent_q, want);
        }
        KR_FUZZ_CHECK(std::fabs(static_cast<long double>(sent_q) - want) <= q_tolerance);
    }
    return 0;
}
