// Loading and validating show files (JSON, docs/show-format.md).
//
// Validation collects every problem, not just the first, each with the file, line:column, the
// JSON pointer of the offending value and the rule it breaks. A show with any problem is not
// returned at all: nothing is half-applied.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "kr/formats/json/diagnostic.hpp"
#include "kr/formats/json/json_positions.hpp"
#include "kr/formats/show/show_model.hpp"

namespace kr::show {

struct show_load_result {
    std::optional<show_model> show;
    std::vector<formats::diagnostic> problems;
};

/// Show files larger than this are refused before parsing.
inline constexpr std::size_t max_show_file_bytes = 16u * 1024 * 1024;

/// Limits that keep every show playable by every numeric core (the fixed-point one included).
inline constexpr double max_abs_value = 30000.0;    ///< channel values and handle dv
inline constexpr double max_time_seconds = 86400.0; ///< key times: 0 … 24 h

/// Counts a show may hold (docs/show-format.md, "Limits"); past them it is refused whole.
inline constexpr std::size_t max_channels = 1024;
inline constexpr std::size_t max_keys_per_channel = 1'000'000;

[[nodiscard]] show_load_result load_show_file(const std::string& path);
[[nodiscard]] show_load_result load_show_text(std::string_view text, const std::string& file_name);

} // namespace kr::show
