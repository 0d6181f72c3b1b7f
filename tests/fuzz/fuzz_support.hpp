// What every fuzz target shares: a check that stops the run with a message (a broken property
// is a crash to libFuzzer, with the input kept), and a reader that turns the fuzzer's bytes into
// typed values, taking zeros once the bytes run out.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

#define KR_FUZZ_CHECK(condition, ...)                                                                     \
    do {                                                                                                  \
        if (!(condition)) {                                                                               \
            std::fprintf(stderr, "fuzz property broken at %s:%d: %s\n", __FILE__, __LINE__, #condition); \
            std::abort();                                                                                 \
        }                                                                                                 \
    } while (0)

namespace kr::fuzz {

class byte_reader {
public:
    byte_reader(const std::uint8_t* data, std::size_t size) : m_data(data), m_size(size) {}

    template <typename T>
    T take() {
        T v{};
        const std::size_t n = m_size - m_at < sizeof v ? m_size - m_at : sizeof v;
        std::memcpy(&v, m_data + m_at, n);
        m_at += n;
        return v;
    }
    /// One of `count` choices (count > 0).
    unsigned choose(unsigned count) { return static_cast<unsigned>(take<std::uint8_t>()) % count; }
    /// A double from a few bytes: often a small integer or a fraction, sometimes any bit pattern
    /// (NaN and the infinities included), so both ordinary and hostile values come often.
    double number() {
        switch (choose(4)) {
        case 0: return static_cast<double>(take<std::int8_t>());
        case 1: return static_cast<double>(take<std::int16_t>()) / 64.0;
        case 2: return static_cast<double>(take<std::int32_t>()) / 1024.0;
        default: return take<double>();
        }
    }
    /// The bytes that are left, as text.
    std::string_view rest() {
        std::string_view s(reinterpret_cast<const char*>(m_data + m_at), m_size - m_at);
        m_at = m_size;
        return s;
    }

private:
    const std::uint8_t* m_data;
    std::size_t m_size;
    std::size_t m_at = 0;
};

} // namespace kr::fuzz
