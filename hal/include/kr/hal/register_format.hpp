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

/// The register words of `value` (already in register units).
[[nodiscard]] inline encoded_words encode(double value, register_format format, word_order order) noexcept {
    encoded_words out;
    out.count = register_count(format);
    std::uint32_t bits = 0;
    switch (format) {
    case register_format::u16:
        out.word[0] = static_cast<std::uint16_t>(detail::round_saturate(value, 0, 65535, out.saturated));
        return out;
    case register_format::s16:
        out.word[0] = static_cast<std::uint16_t>(
            static_cast<std::int16_t>(detail::round_saturate(value, -32768, 32767, out.saturated)));
        return out;
    case register_format::u32:
        bits = static_cast<std::uint32_t>(detail::round_saturate(value, 0, 4294967295.0, out.saturated));
        break;
    case register_format::s32:
        bits = static_cast<std::uint32_t>(
            static_cast<std::int32_t>(detail::round_saturate(value, -2147483648.0, 2147483647.0, out.saturated)));
        break;
    case register_format::f32: {
        const float f = static_cast<float>(value);
        out.saturated = std::isfinite(value) && !std::isfinite(f);
        bits = std::bit_cast<std::uint32_t>(f);
        break;
    }
    }
    const auto high = static_cast<std::uint16_t>(bits >> 16);
    const auto low = static_cast<std::uint16_t>(bits & 0xFFFFu);
    out.word[0] = order == word_order::high_first ? high : low;
    out.word[1] = order == word_order::high_first ? low : high;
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
