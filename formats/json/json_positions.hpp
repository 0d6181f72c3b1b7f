// Where each value of a JSON text is (line:column), by JSON pointer, so that validation errors
// can say "show.json:12:17: /channels/0/keys/3/t: …". nlohmann::json (3.11, as in Debian 12)
// keeps no source positions, so this small scanner walks the text beside it. It also reports
// what nlohmann accepts silently: duplicate member names (nlohmann keeps the last one) and
// numbers too large for a double.
//
// It keeps no index of the values (a 13 MB show has millions): only where each line starts.
// A position is found when it is asked for, by walking the text again — once for a whole batch
// of problems (resolve), so reporting stays linear in the file's size however many there are.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace kr::formats {

struct text_position {
    int line = 1;
    int column = 1; ///< 1-based, counted in characters (UTF-8 code points)
};

class json_positions {
public:
    /// Objects and arrays nest at most this deep (a show needs 5); deeper documents are refused
    /// before they are parsed, so that no recursion can run out of stack.
    static constexpr int max_nesting = 64;

    /// Scans `text` (kept as a view: it must outlive this) for duplicate names, numbers beyond a
    /// double and nesting past max_nesting. Stops quietly at the first syntax error (the JSON
    /// parser reports it).
    explicit json_positions(std::string_view text);

    /// Position of the value at `pointer`, or of its nearest ancestor in the text.
    [[nodiscard]] text_position value(const std::string& pointer) const;
    /// Position of the member name at `pointer` (for "unknown field"), else as value().
    [[nodiscard]] text_position member_name(const std::string& pointer) const;
    /// Position of a byte offset.
    [[nodiscard]] text_position at_offset(std::size_t offset) const;

    /// A position to find: the value at `pointer`, or its member name when `name` is set.
    struct request {
        std::string_view pointer;
        bool name = false;
        text_position* out = nullptr;
    };
    /// Fills every request's position in one walk of the text.
    void resolve(std::span<const request> requests) const;

    struct finding {
        std::string pointer;
        text_position where;
    };
    [[nodiscard]] const std::vector<finding>& duplicate_members() const { return m_duplicates; }
    [[nodiscard]] const std::vector<finding>& overflowing_numbers() const { return m_overflows; }
    /// Where the document first nests deeper than max_nesting, if it does.
    [[nodiscard]] const std::optional<finding>& too_deep() const { return m_too_deep; }

private:
    std::string_view m_text;
    std::vector<std::size_t> m_line_starts;
    std::vector<finding> m_duplicates;
    std::vector<finding> m_overflows;
    std::optional<finding> m_too_deep;
};

/// RFC 6901 escaping of one reference token ("~" → "~0", "/" → "~1").
[[nodiscard]] std::string escape_pointer_token(std::string_view token);

} // namespace kr::formats
