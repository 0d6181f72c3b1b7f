// One line of text for semihosting, built without printf (newlib's would bring the heap).
#pragma once

namespace kr::baremetal {

class text_line {
public:
    text_line& put(const char* s) noexcept {
        while (*s != '\0' && m_n + 1 < sizeof m_text) {
            m_text[m_n++] = *s++;
        }
        return *this;
    }
    text_line& put(long long v) noexcept {
        char digits[24];
        unsigned d = 0;
        const bool negative = v < 0;
        unsigned long long m =
            negative ? 0ull - static_cast<unsigned long long>(v) : static_cast<unsigned long long>(v);
        do {
            digits[d++] = static_cast<char>('0' + m % 10);
            m /= 10;
        } while (m != 0);
        if (negative) {
            digits[d++] = '-';
        }
        while (d > 0 && m_n + 1 < sizeof m_text) {
            m_text[m_n++] = digits[--d];
        }
        return *this;
    }
    /// ",v"
    text_line& field(long long v) noexcept { return put(",").put(v); }
    text_line& field(const char* s) noexcept { return put(",").put(s); }
    /// The text so far, NUL-terminated; true if nothing was cut off.
    const char* text() noexcept {
        m_text[m_n] = '\0';
        return m_text;
    }
    [[nodiscard]] bool complete() const noexcept { return m_n + 1 < sizeof m_text; }

private:
    char m_text[768];
    unsigned m_n = 0;
};

} // namespace kr::baremetal
