#include "kr/formats/json/json_positions.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <set>

namespace kr::formats {

std::string escape_pointer_token(std::string_view token) {
    std::string out;
    for (char c : token) {
        if (c == '~') {
            out += "~0";
        } else if (c == '/') {
            out += "~1";
        } else {
            out += c;
        }
    }
    return out;
}

json_positions::json_positions(std::string_view text) : m_text(text) {
    m_line_starts.push_back(0);
    for (std::size_t i = 0; i < text.size(); ++i) {
        if (text[i] == '\n') {
            m_line_starts.push_back(i + 1);
        }
    }
    skip_whitespace();
    scan_value("");
}

text_position json_positions::at_offset(std::size_t offset) const {
    offset = std::min(offset, m_text.size());
    const auto it = std::upper_bound(m_line_starts.begin(), m_line_starts.end(), offset);
    const std::size_t line_index = static_cast<std::size_t>(it - m_line_starts.begin()) - 1;
    int column = 1;
    for (std::size_t i = m_line_starts[line_index]; i < offset; ++i) {
        // count code points, not bytes: skip UTF-8 continuation bytes
        if ((static_cast<unsigned char>(m_text[i]) & 0xC0) != 0x80) {
            ++column;
        }
    }
    return {static_cast<int>(line_index) + 1, column};
}

text_position json_positions::value(const std::string& pointer) const {
    std::string p = pointer;
    for (;;) {
        const auto it = m_values.find(p);
        if (it != m_values.end()) {
            return at_offset(it->second);
        }
        if (p.empty()) {
            return {1, 1};
        }
        p.erase(p.rfind('/'));
    }
}

text_position json_positions::member_name(const std::string& pointer) const {
    const auto it = m_names.find(pointer);
    return it != m_names.end() ? at_offset(it->second) : value(pointer);
}

void json_positions::skip_whitespace() {
    while (m_pos < m_text.size() &&
           (m_text[m_pos] == ' ' || m_text[m_pos] == '\t' || m_text[m_pos] == '\n' || m_text[m_pos] == '\r')) {
        ++m_pos;
    }
}

void json_positions::scan_value(const std::string& pointer) {
    if (m_failed || m_pos >= m_text.size()) {
        m_failed = true;
        return;
    }
    m_values.emplace(pointer, m_pos);
    const char c = m_text[m_pos];
    if ((c == '{' || c == '[') && m_depth == max_nesting) {
        // Deeper than any show or rig needs: stop here, before recursion (ours or the JSON
        // parser's) can exhaust the stack, and let the loader refuse the document.
        m_too_deep = finding{pointer, at_offset(m_pos)};
        m_failed = true;
        return;
    }
    if (c == '{') {
        ++m_depth;
        scan_object(pointer);
        --m_depth;
    } else if (c == '[') {
        ++m_depth;
        scan_array(pointer);
        --m_depth;
    } else if (c == '"') {
        if (!scan_string(nullptr)) {
            m_failed = true;
        }
    } else if (c == '-' || (c >= '0' && c <= '9')) {
        scan_number(pointer);
    } else {
        // true, false, null (or garbage, which the JSON parser reports)
        while (m_pos < m_text.size() && std::isalpha(static_cast<unsigned char>(m_text[m_pos]))) {
            ++m_pos;
        }
    }
}

void json_positions::scan_object(const std::string& pointer) {
    ++m_pos; // {
    std::set<std::string> seen;
    skip_whitespace();
    if (m_pos < m_text.size() && m_text[m_pos] == '}') {
        ++m_pos;
        return;
    }
    while (!m_failed) {
        skip_whitespace();
        const std::size_t name_at = m_pos;
        std::string name;
        if (m_pos >= m_text.size() || m_text[m_pos] != '"' || !scan_string(&name)) {
            m_failed = true;
            return;
        }
        const std::string child = pointer + "/" + escape_pointer_token(name);
        if (!seen.insert(name).second) {
            m_duplicates.push_back({child, at_offset(name_at)});
        }
        m_names.emplace(child, name_at);
        skip_whitespace();
        if (m_pos >= m_text.size() || m_text[m_pos] != ':') {
            m_failed = true;
            return;
        }
        ++m_pos;
        skip_whitespace();
        scan_value(child);
        skip_whitespace();
        if (m_pos < m_text.size() && m_text[m_pos] == ',') {
            ++m_pos;
            continue;
        }
        if (m_pos < m_text.size() && m_text[m_pos] == '}') {
            ++m_pos;
            return;
        }
        m_failed = true;
    }
}

void json_positions::scan_array(const std::string& pointer) {
    ++m_pos; // [
    skip_whitespace();
    if (m_pos < m_text.size() && m_text[m_pos] == ']') {
        ++m_pos;
        return;
    }
    for (std::size_t index = 0; !m_failed; ++index) {
        skip_whitespace();
        scan_value(pointer + "/" + std::to_string(index));
        skip_whitespace();
        if (m_pos < m_text.size() && m_text[m_pos] == ',') {
            ++m_pos;
            continue;
        }
        if (m_pos < m_text.size() && m_text[m_pos] == ']') {
            ++m_pos;
            return;
        }
        m_failed = true;
    }
}

bool json_positions::scan_string(std::string* out) {
    ++m_pos; // opening quote
    while (m_pos < m_text.size()) {
        const char c = m_text[m_pos++];
        if (c == '"') {
            return true;
        }
        if (c == '\\') {
            if (m_pos >= m_text.size()) {
                return false;
            }
            const char e = m_text[m_pos++];
            if (out != nullptr) {
                switch (e) {
                case 'n': *out += '\n'; break;
                case 't': *out += '\t'; break;
                case 'r': *out += '\r'; break;
                case 'b': *out += '\b'; break;
                case 'f': *out += '\f'; break;
                case 'u': *out += "\\u"; break; // names with \u escapes are kept escaped
                default: *out += e; break;
                }
            }
        } else if (out != nullptr) {
            *out += c;
        }
    }
    return false;
}

void json_positions::scan_number(const std::string& pointer) {
    const std::size_t start = m_pos;
    while (m_pos < m_text.size()) {
        const char c = m_text[m_pos];
        if (!((c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.' || c == 'e' || c == 'E')) {
            break;
        }
        ++m_pos;
    }
    const std::string token(m_text.substr(start, m_pos - start));
    errno = 0;
    const double v = std::strtod(token.c_str(), nullptr);
    if (errno == ERANGE && std::isinf(v)) {
        m_overflows.push_back({pointer, at_offset(start)});
    }
}

} // namespace kr::formats
