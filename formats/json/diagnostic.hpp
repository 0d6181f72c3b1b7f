// One problem found in an input file, with where it is.
#pragma once

#include <string>
#include <vector>

#include "kr/formats/json/json_positions.hpp"

namespace kr::formats {

struct diagnostic {
    std::string file;
    text_position where;
    std::string pointer; ///< JSON pointer; empty for the whole document
    std::string message;
    bool has_position = true; ///< false for file-level problems (missing file, too large)

    /// "FILE:LINE:COL: POINTER: message" (or "FILE: message" without a position).
    [[nodiscard]] std::string to_string() const;
};

/// Fills `where` of every diagnostic from its pointer (the value's position), in one walk of
/// the text `positions` indexes.
void resolve_positions(const json_positions& positions, std::vector<diagnostic>& diagnostics);

} // namespace kr::formats
