// How a value becomes Modbus register words: 16-bit (u16, s16) or 32-bit in two registers
// (u32, s32, f32) with a configurable word order. Integer formats round to nearest (ties away
// from zero) and saturate to the format's range; NaN becomes 0. Byte order within a register is
// always big-endian on the wire (libmodbus does that); only the order of the two words varies
// between devices.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

namespace kr::hal::modbus {

enum class register_format : std::uint8_t { u16, s16, u32, s32, f32 };

/// high_first: register n holds the high 16 bits ("big-endian words", the Modbus convention);
/// low_first: register n holds the low 16 bits (many PLCs and drives).
enum class word_order : std::uint8_t { high_first, low_first };

[[nodiscard]] constexpr int register_count(register_format f) noexcept {
    return (f == register_format::u16 || f == register_format::s16) ? 1 : 2;
}

struct encoded_words {
    std::uint16_t word[2]{};
    int count = 1;
    bool saturated = false; ///< the value was outside the format's range and was clamped
};

namespace detail {

inline double round_saturate(double v, double lo, double hi, bool& saturated) noexcept {
    if (std::isnan(v)) {
        return 0;
    }
    const double r = v < 0 ? std::ceil(v - 0.5) : std::floor(v + 0.5);
    if (r < lo) {
        saturated = true;
        return lo;
    }
    if (r > hi) {
        saturated = true;
        return hi;
    }
    return r;
}

} // namespace detail

/// Two words of a 32-bit pattern in the device's word order.
[[nodiscard]] constexpr encoded_words pack32(std::uint32_t bits, word_order order, bool saturated) noexcept {
    const auto high = static_cast<std::uint16_t>(bits >> 16);
    const auto low = static_cast<std::uint16_t>(bits & 0xFFFFu);
    const bool high_first = order == word_order::high_first;
    return {{high_first ? high : low, high_first ? low : high}, 2, saturated};
}

/// An f32 register pair holding `f`.
[[nodiscard]] inline encoded_words encode_float(float f, word_order order, bool saturated) noexcept {
    return pack32(std::bit_cast<std::uint32_t>(f), order, saturated);
}

/// The register words of an integer device value (already rounded), saturated to the format's
/// range: what fixed-point players send, with no floating point (f32 excepted).
[[nodiscard]] inline encoded_words encode_integer(std::int64_t value, register_format format,
                                                  word_order order) noexcept {
    auto clamp = [](std::int64_t v, std::int64_t lo, std::int64_t hi, bool& saturated) {
        saturated = v < lo || v > hi;
        return v < lo ? lo : (v > hi ? hi : v);
    };
    // Each case builds its words whole (a default-built one first is a memset call on the M0,
    // every output every tick).
    bool saturated = false;
    switch (format) {
    case register_format::u16: {
        const auto word = static_cast<std::uint16_t>(clamp(value, 0, 65535, saturated));
        return {{word, 0}, 1, saturated};
    }
    case register_format::s16: {
        const auto word = static_cast<std::uint16_t>(static_cast<std::int16_t>(clamp(value, -32768, 32767, saturated)));
        return {{word, 0}, 1, saturated};
    }
    case register_format::u32:
        return pack32(static_cast<std::uint32_t>(clamp(value, 0, 4294967295LL, saturated)), order, saturated);
    case register_format::s32:
        return pack32(
            static_cast<std::uint32_t>(static_cast<std::int32_t>(clamp(value, -2147483648LL, 2147483647LL, saturated))),
            order, saturated);
    case register_format::f32: return encode_float(static_cast<float>(value), order, false);
    }
    return {};
}

/// The register words of `value` (already in register units).
[[nodiscard]] inline encoded_words encode(double value, register_format format, word_order order) noexcept {
    encoded_words out;
    out.count = register_count(format);
    switch (format) {
    case register_format::u16:
        out.word[0] = static_cast<std::uint16_t>(detail::round_saturate(value, 0, 65535, out.saturated));
        return out;
    case register_format::s16:
        out.word[0] = static_cast<std::uint16_t>(
            static_cast<std::int16_t>(detail::round_saturate(value, -32768, 32767, out.saturated)));
        return out;
    case register_format::u32: {
        const double r = detail::round_saturate(value, 0, 4294967295.0, out.saturated);
        return pack32(static_cast<std::uint32_t>(r), order, out.saturated);
    }
    case register_format::s32: {
        const double r = detail::round_saturate(value, -2147483648.0, 2147483647.0, out.saturated);
        return pack32(static_cast<std::uint32_t>(static_cast<std::int32_t>(r)), order, out.saturated);
    }
    case register_format::f32: {
        const float f = static_cast<float>(value);
        return encode_float(f, order, std::isfinite(value) && !std::isfinite(f));
    }
    }
    return out;
}

/// The value `words` hold (the inverse of encode, for reports and tests).
[[nodiscard]] inline double decode(const encoded_words& w, register_format format, word_order order) noexcept {
    switch (format) {
    case register_format::u16: return w.word[0];
    case register_format::s16: return static_cast<std::int16_t>(w.word[0]);
    default: break;
    }
    const std::uint32_t high = order == word_order::high_first ? w.word[0] : w.word[1];
    const std::uint32_t low = order == word_order::high_first ? w.word[1] : w.word[0];
    const std::uint32_t bits = (high << 16) | low;
    switch (format) {
    case register_format::u32: return bits;
    case register_format::s32: return static_cast<std::int32_t>(bits);
    default: return std::bit_cast<float>(bits);
    }
}

} // namespace kr::hal::modbus
