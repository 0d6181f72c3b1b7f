#include "kr/firmware/tables/cpp_text.hpp"

#include <cctype>

namespace kr::tables {

std::string string_literal(const std::string& text) {
    std::string out = "\"";
    for (const char c : text) {
        const auto b = static_cast<unsigned char>(c);
        if (c == '"' || c == '\\') {
            out += '\\';
            out += c;
        } else if (b < 0x20 || b == 0x7f) {
            const char octal[] = {'\\', static_cast<char>('0' + (b >> 6)), static_cast<char>('0' + ((b >> 3) & 7)),
                                  static_cast<char>('0' + (b & 7)), '\0'};
            out += octal;
        } else {
            out += c;
        }
    }
    return out + "\"";
}

std::string comment_text(const std::string& text) {
    std::string out;
    for (const char c : text) {
        out += static_cast<unsigned char>(c) < 0x20 || c == 0x7f ? '?' : c;
    }
    return out;
}

bool valid_identifier(const std::string& s) {
    if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) {
        return false;
    }
    for (char c : s) {
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) {
            return false;
        }
    }
    return true;
}

std::string int64_literal(std::int64_t v) {
    if (v == INT64_MIN) {
        return "INT64_MIN";
    }
    return std::to_string(v) + "LL";
}

} // namespace kr::tables
