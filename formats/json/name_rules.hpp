// What a name in a show or rig file (a channel, a device) may be. Names travel: into CSV
// headers (`keyrig sample`), file names of plots (`keyrig sim`), C++ string literals
// (`keyrig compile`, which escapes them too), status lines and MQTT payloads. So a name is
// printable text of at most max_name_bytes bytes: no control characters (NUL, tab, line breaks,
// terminal escape sequences) and no comma or double quote (CSV). Anything else is carried
// safely: plot files take a sanitised copy of the name, the generated C++ escapes it.
#pragma once

#include <cstddef>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>

namespace kr::formats {

inline constexpr std::size_t max_name_bytes = 64;

/// Why `name` is not a valid name, or nothing when it is (the caller has checked it is a
/// non-empty string; the JSON parser has checked it is UTF-8).
[[nodiscard]] inline std::optional<std::string> name_problem(std::string_view name) {
    if (name.size() > max_name_bytes) {
        return "a name is at most " + std::to_string(max_name_bytes) + " bytes; this one is " +
               std::to_string(name.size());
    }
    for (std::size_t i = 0; i < name.size(); ++i) {
        const auto c = static_cast<unsigned char>(name[i]);
        if (c < 0x20 || c == 0x7F) {
            char code[8];
            std::snprintf(code, sizeof code, "U+%04X", c);
            return "a name may not contain control characters; character " + std::to_string(i + 1) + " is " + code;
        }
        if (c == ',' || c == '"') {
            return std::string("a name may not contain a comma or quote (it becomes a CSV column): character ") +
                   std::to_string(i + 1) + " is '" + static_cast<char>(c) + "'";
        }
    }
    return std::nullopt;
}

} // namespace kr::formats
