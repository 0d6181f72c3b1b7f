// Text for generated C++ (the headers `keyrig compile` writes): names as string literals and
// comments that no file content can break out of.
#pragma once

#include <cstdint>
#include <string>

namespace kr::tables {

/// `text` as a C++ string literal: quotes and backslashes escaped, control bytes as three-digit
/// octal (never hex, whose escapes swallow the digits that follow), so a channel name cannot end
/// the literal or inject code into the header.
[[nodiscard]] std::string string_literal(const std::string& text);

/// `text` for a // comment: no line breaks or other control bytes (they would end the comment).
[[nodiscard]] std::string comment_text(const std::string& text);

/// A C++ identifier? (letters, digits, '_'; not starting with a digit)
[[nodiscard]] bool valid_identifier(const std::string& s);

/// A 64-bit integer literal (INT64_MIN has no literal of its own).
[[nodiscard]] std::string int64_literal(std::int64_t v);

} // namespace kr::tables
