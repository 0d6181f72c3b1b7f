#include "kr/formats/json/json_positions.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <set>
#include <unordered_map>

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

namespace {

// One walk of a JSON text in document order, keeping the current value's JSON pointer in one
// string (a token appended on the way in, cut off on the way out: no string per value).
// `Visit` is told of each value, member name, number and duplicate name; it may stop the walk.
template <typename Visit>
class json_walk {
public:
    json_walk(std::string_view text, Visit& visit) : m_text(text), m_visit(visit) {}

    void run() {
        skip_whitespace();
        scan_value();
    }

private:
    [[nodiscard]] bool stopped() const { return m_failed || m_visit.done(); }

    void skip_whitespace() {
        while (m_pos < m_text.size() &&
               (m_text[m_pos] == ' ' || m_text[m_pos] == '\t' || m_text[m_pos] == '\n' || m_text[m_pos] == '\r')) {
            ++m_pos;
        }
    }

    void scan_value() {
        if (stopped() || m_pos >= m_text.size()) {
            m_failed = true;
            return;
        }
        m_visit.value(m_pointer, m_pos);
        const char c = m_text[m_pos];
        if ((c == '{' || c == '[') && m_depth == json_positions::max_nesting) {
            // Deeper than any show or rig needs: stop here, before recursion (ours or the JSON
            // parser's) can exhaust the stack, and let the loader refuse the document.
            m_visit.too_deep(m_pointer, m_pos);
            m_failed = true;
            return;
        }
        if (c == '{') {
            ++m_depth;
            scan_object();
            --m_depth;
        } else if (c == '[') {
            ++m_depth;
            scan_array();
            --m_depth;
        } else if (c == '"') {
            if (!scan_string(nullptr)) {
                m_failed = true;
            }
        } else if (c == '-' || (c >= '0' && c <= '9')) {
            const std::size_t start = m_pos;
            while (m_pos < m_text.size()) {
                const char d = m_text[m_pos];
                if (!((d >= '0' && d <= '9') || d == '-' || d == '+' || d == '.' || d == 'e' || d == 'E')) {
                    break;
                }
                ++m_pos;
            }
            m_visit.number(m_pointer, start, m_text.substr(start, m_pos - start));
        } else {
            // true, false, null (or garbage, which the JSON parser reports)
            while (m_pos < m_text.size() && std::isalpha(static_cast<unsigned char>(m_text[m_pos]))) {
                ++m_pos;
            }
        }
    }

    void scan_object() {
        ++m_pos; // {
        // Names seen in this object, only when duplicates are looked for.
        std::set<std::string> seen;
        skip_whitespace();
        if (m_pos < m_text.size() && m_text[m_pos] == '}') {
            ++m_pos;
            return;
        }
        const std::size_t parent_length = m_pointer.size();
        while (!stopped()) {
            skip_whitespace();
            const std::size_t name_at = m_pos;
            std::string name;
            if (m_pos >= m_text.size() || m_text[m_pos] != '"' || !scan_string(&name)) {
                m_failed = true;
                break;
            }
            m_pointer += '/';
            m_pointer += escape_pointer_token(name);
            if (Visit::wants_duplicates && !seen.insert(name).second) {
                m_visit.duplicate(m_pointer, name_at);
            }
            m_visit.name(m_pointer, name_at);
            skip_whitespace();
            if (m_pos >= m_text.size() || m_text[m_pos] != ':') {
                m_failed = true;
                break;
            }
            ++m_pos;
            skip_whitespace();
            scan_value();
            m_pointer.resize(parent_length);
            if (!next_item('}')) {
                break;
            }
        }
        m_pointer.resize(parent_length);
    }

    // After a member or an element: past a comma, true (another follows); past the closing
    // bracket, false; anything else is a syntax error (the JSON parser reports it), false.
    bool next_item(char close) {
        skip_whitespace();
        if (m_pos < m_text.size() && (m_text[m_pos] == ',' || m_text[m_pos] == close)) {
            return m_text[m_pos++] == ',';
        }
        m_failed = true;
        return false;
    }

    void scan_array() {
        ++m_pos; // [
        skip_whitespace();
        if (m_pos < m_text.size() && m_text[m_pos] == ']') {
            ++m_pos;
            return;
        }
        const std::size_t parent_length = m_pointer.size();
        for (std::size_t index = 0; !stopped(); ++index) {
            skip_whitespace();
            m_pointer += '/';
            m_pointer += std::to_string(index);
            scan_value();
            m_pointer.resize(parent_length);
            if (!next_item(']')) {
                break;
            }
        }
        m_pointer.resize(parent_length);
    }

    bool scan_string(std::string* out) {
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

    std::string_view m_text;
    Visit& m_visit;
    std::size_t m_pos = 0;
    bool m_failed = false;
    int m_depth = 0;
    std::string m_pointer;
};

// The first walk: what nlohmann accepts silently, and nesting too deep to parse.
struct findings_visit {
    static constexpr bool wants_duplicates = true;
    const json_positions& positions;
    std::vector<json_positions::finding>& duplicates;
    std::vector<json_positions::finding>& overflows;
    std::optional<json_positions::finding>& deep;

    [[nodiscard]] static bool done() { return false; }
    static void value(const std::string&, std::size_t) {}
    static void name(const std::string&, std::size_t) {}
    void duplicate(const std::string& pointer, std::size_t at) { duplicates.push_back({pointer, positions.at_offset(at)}); }
    void too_deep(const std::string& pointer, std::size_t at) { deep = json_positions::finding{pointer, positions.at_offset(at)}; }
    void number(const std::string& pointer, std::size_t at, std::string_view token) {
        const std::string text(token);
        errno = 0;
        const double v = std::strtod(text.c_str(), nullptr);
        if (errno == ERANGE && std::isinf(v)) {
            overflows.push_back({pointer, positions.at_offset(at)});
        }
    }
};

// A resolve walk: the first offset of each wanted pointer's value and member name. Every
// ancestor of a requested pointer is wanted too (the fallback when the pointer is not there).
struct lookup_visit {
    static constexpr bool wants_duplicates = false;
    struct offsets {
        std::size_t value = std::string::npos;
        std::size_t name = std::string::npos;
    };
    std::unordered_map<std::string, offsets> wanted;
    std::size_t exact_missing = 0; // requested pointers (not ancestors) not yet found
    std::unordered_map<std::string, bool> exact; // pointer → found

    [[nodiscard]] bool done() const { return exact_missing == 0; }
    void value(const std::string& pointer, std::size_t at) {
        const auto it = wanted.find(pointer);
        if (it == wanted.end() || it->second.value != std::string::npos) {
            return; // not wanted, or a later duplicate (the first one is reported)
        }
        it->second.value = at;
        const auto e = exact.find(pointer);
        if (e != exact.end() && !e->second) {
            e->second = true;
            --exact_missing;
        }
    }
    void name(const std::string& pointer, std::size_t at) {
        const auto it = wanted.find(pointer);
        if (it != wanted.end() && it->second.name == std::string::npos) {
            it->second.name = at;
        }
    }
    static void duplicate(const std::string&, std::size_t) {}
    static void too_deep(const std::string&, std::size_t) {}
    static void number(const std::string&, std::size_t, std::string_view) {}
};

// "/a/b" → "/a" → "" (the document).
void to_parent(std::string& pointer) {
    const std::size_t slash = pointer.rfind('/');
    pointer.erase(slash == std::string::npos ? 0 : slash);
}

} // namespace

json_positions::json_positions(std::string_view text) : m_text(text) {
    m_line_starts.push_back(0);
    for (std::size_t i = 0; i < text.size(); ++i) {
        if (text[i] == '\n') {
            m_line_starts.push_back(i + 1);
        }
    }
    findings_visit visit{*this, m_duplicates, m_overflows, m_too_deep};
    json_walk<findings_visit>(text, visit).run();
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

void json_positions::resolve(std::span<const request> requests) const {
    if (requests.empty()) {
        return;
    }
    lookup_visit visit;
    for (const request& r : requests) {
        std::string p(r.pointer);
        if (visit.exact.emplace(p, false).second) {
            ++visit.exact_missing;
        }
        for (;;) {
            visit.wanted.try_emplace(p);
            if (p.empty()) {
                break;
            }
            to_parent(p);
        }
    }
    json_walk<lookup_visit>(m_text, visit).run();
    for (const request& r : requests) {
        std::string p(r.pointer);
        const auto exact = visit.wanted.find(p);
        if (r.name && exact != visit.wanted.end() && exact->second.name != std::string::npos) {
            *r.out = at_offset(exact->second.name);
            continue;
        }
        *r.out = {1, 1};
        for (;;) {
            const auto it = visit.wanted.find(p);
            if (it != visit.wanted.end() && it->second.value != std::string::npos) {
                *r.out = at_offset(it->second.value);
                break;
            }
            if (p.empty()) {
                break;
            }
            to_parent(p);
        }
    }
}

text_position json_positions::value(const std::string& pointer) const {
    text_position where;
    const request r{pointer, false, &where};
    resolve({&r, 1});
    return where;
}

text_position json_positions::member_name(const std::string& pointer) const {
    text_position where;
    const request r{pointer, true, &where};
    resolve({&r, 1});
    return where;
}

} // namespace kr::formats
