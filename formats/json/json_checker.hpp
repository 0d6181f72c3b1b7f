// Shared machinery for validating JSON documents (show files, rig files): positioned
// diagnostics, unknown-field checks with a did-you-mean, and typed field readers that report
// what is wrong and where. Host side only (nlohmann-nlohmann::json).
#pragma once

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "kr/formats/json/diagnostic.hpp"
#include "kr/formats/json/json_positions.hpp"

namespace kr::formats {

inline std::size_t edit_distance(std::string_view a, std::string_view b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) {
        row[j] = j;
    }
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diagonal = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t above = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
            diagonal = above;
        }
    }
    return row[b.size()];
}

/// " (did you mean "x"?)" when one candidate is close, else "".
inline std::string did_you_mean(std::string_view word, const std::vector<std::string_view>& candidates) {
    std::string_view best;
    std::size_t best_distance = 3;
    for (std::string_view c : candidates) {
        const std::size_t d = edit_distance(word, c);
        if (d < best_distance) {
            best_distance = d;
            best = c;
        }
    }
    return best.empty() ? "" : " (did you mean \"" + std::string(best) + "\"?)";
}

inline std::string list_of(const std::vector<std::string_view>& names) {
    std::string out;
    for (std::size_t i = 0; i < names.size(); ++i) {
        out += (i == 0 ? "" : ", ") + std::string(names[i]);
    }
    return out;
}

inline std::string type_name(const nlohmann::json& j) {
    switch (j.type()) {
    case nlohmann::json::value_t::null: return "null";
    case nlohmann::json::value_t::boolean: return "a boolean";
    case nlohmann::json::value_t::string: return "a string";
    case nlohmann::json::value_t::array: return "an array";
    case nlohmann::json::value_t::object: return "an object";
    case nlohmann::json::value_t::binary: return "binary data";
    case nlohmann::json::value_t::discarded: return "nothing";
    default: return "a number";
    }
}

inline std::string number_text(double v) {
    std::ostringstream s;
    s.precision(10);
    s << v;
    return s.str();
}

/// The shortest text that reads back as exactly `v` (86400.000001, not 86400): for a value
/// refused against a bound it would otherwise print as.
inline std::string exact_number_text(double v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

class json_checker {
public:
    json_checker(std::string file, std::string_view text) : m_file(std::move(file)), m_positions(text) {}

    /// The problems found, each with its line:column (found now, in one walk of the text).
    std::vector<diagnostic> take_problems() {
        std::vector<json_positions::request> requests;
        requests.reserve(m_unplaced.size());
        for (const unplaced& u : m_unplaced) {
            requests.push_back({m_problems[u.index].pointer, u.name, &m_problems[u.index].where});
        }
        m_positions.resolve(requests);
        m_unplaced.clear();
        return std::move(m_problems);
    }
    [[nodiscard]] bool ok() const { return m_problems.empty(); }
    const json_positions& positions() const { return m_positions; }

    void error(const std::string& pointer, const std::string& message) { add_problem(pointer, message, false); }
    void error_at_name(const std::string& pointer, const std::string& message) {
        add_problem(pointer, message, true);
    }

    void report_scanner_findings() {
        for (const auto& d : m_positions.duplicate_members()) {
            m_problems.push_back({m_file, d.where, d.pointer, "duplicate member name (each may appear once)"});
        }
    }

    void check_fields(const nlohmann::json& obj, const std::string& ptr, const std::vector<std::string_view>& allowed) {
        for (const auto& [name, value] : obj.items()) {
            if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
                error_at_name(ptr + "/" + escape_pointer_token(name), "unknown field \"" + name + "\"" +
                                                                          did_you_mean(name, allowed) +
                                                                          "; allowed here: " + list_of(allowed));
            }
        }
    }

    std::optional<double> number(const nlohmann::json& j, const std::string& ptr, const std::string& what, double lo,
                                 double hi) {
        if (!j.is_number()) {
            error(ptr, what + " must be a number, found " + type_name(j));
            return std::nullopt;
        }
        const double v = j.get<double>();
        if (!std::isfinite(v)) {
            error(ptr, what + " must be finite");
            return std::nullopt;
        }
        if (v < lo || v > hi) {
            error(ptr,
                  what + " " + exact_number_text(v) + " is out of range [" + number_text(lo) + ", " + number_text(hi) +
                      "]");
            return std::nullopt;
        }
        return v;
    }

    template <std::size_t N>
    std::optional<std::array<double, N>> numbers(const nlohmann::json& j, const std::string& ptr,
                                                 const std::string& what, double lo, double hi) {
        if (!j.is_array() || j.size() != N) {
            error(ptr, what + " must be an array of " + std::to_string(N) + " numbers, found " +
                           (j.is_array() ? "an array of " + std::to_string(j.size()) : type_name(j)));
            return std::nullopt;
        }
        std::array<double, N> out{};
        bool good = true;
        for (std::size_t i = 0; i < N; ++i) {
            const auto v = number(j[i], ptr + "/" + std::to_string(i), what + "[" + std::to_string(i) + "]", lo, hi);
            good = good && v.has_value();
            out[i] = v.value_or(0);
        }
        return good ? std::optional(out) : std::nullopt;
    }

    template <typename Map>
    std::optional<typename Map::mapped_type> name_in(const nlohmann::json& j, const std::string& ptr,
                                                     const std::string& what, const Map& names,
                                                     const std::vector<std::string_view>& allowed) {
        if (!j.is_string()) {
            error(ptr, what + " must be a string, found " + type_name(j));
            return std::nullopt;
        }
        const std::string s = j.get<std::string>();
        const auto it = names.find(s);
        if (it == names.end() || std::find(allowed.begin(), allowed.end(), s) == allowed.end()) {
            error(ptr, "unknown " + what + " \"" + s + "\"" + did_you_mean(s, allowed) + "; expected one of " +
                           list_of(allowed));
            return std::nullopt;
        }
        return it->second;
    }

protected:
    std::string m_file;
    json_positions m_positions;
    std::vector<diagnostic> m_problems;

private:
    // A problem whose position is still to be found (take_problems finds them all at once).
    struct unplaced {
        std::size_t index;
        bool name;
    };
    void add_problem(const std::string& pointer, const std::string& message, bool at_name) {
        m_unplaced.push_back({m_problems.size(), at_name});
        m_problems.push_back({m_file, {}, pointer, message});
    }
    std::vector<unplaced> m_unplaced;
};

/// Parses `text`; on a syntax error, or a number too large for a double, adds the problem (with
/// its line:column) to `problems` and returns nothing.
[[nodiscard]] std::optional<nlohmann::json> parse_json_document(std::string_view text, const std::string& file_name,
                                                                const json_positions& positions,
                                                                std::vector<diagnostic>& problems);

/// Reads a whole file after the checks every document gets: it exists, is not a directory, and
/// is at most `max_bytes`. On failure adds a position-less problem and returns nothing.
[[nodiscard]] std::optional<std::string> read_document_file(const std::string& path, std::size_t max_bytes,
                                                            const char* what, std::vector<diagnostic>& problems);

/// Gives the heap's free pages back to the system (glibc keeps them otherwise): a large document's
/// parsed tree, once freed, then no longer counts in the process's memory.
void release_freed_memory() noexcept;

/// The common path of every document loader: parse (reporting syntax errors with positions),
/// report what only the scanner sees (duplicate names), run `Parser::parse`, and hand out the
/// model only if there was no problem at all.
template <typename Model, typename Parser>
void load_document(std::string_view text, const std::string& file_name, std::optional<Model>& model,
                   std::vector<diagnostic>& problems) {
    Parser parser(file_name, text);
    std::optional<nlohmann::json> root = parse_json_document(text, file_name, parser.positions(), problems);
    if (!root) {
        return;
    }
    parser.report_scanner_findings();
    Model parsed = parser.parse(*root); // may release parts of the tree as it goes
    root.reset();                       // the tree (many times the text's size) before any further work
    release_freed_memory();
    if constexpr (requires { parser.finish(parsed); }) {
        parser.finish(parsed);
    }
    problems = parser.take_problems();
    if (problems.empty()) {
        model = std::move(parsed);
    }
}

} // namespace kr::formats
