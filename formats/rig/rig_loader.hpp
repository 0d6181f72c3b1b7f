// Loading and validating rig files (JSON, docs/rig-format.md), alone and against a show.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "kr/formats/json/diagnostic.hpp"
#include "kr/formats/rig/rig_model.hpp"
#include "kr/formats/show/show_loader.hpp"
#include "kr/formats/show/show_model.hpp"

namespace kr::rig {

struct rig_load_result {
    std::optional<rig_model> rig;
    std::vector<formats::diagnostic> problems;
    std::string text; ///< the document as read (for positions in later checks)
};

inline constexpr std::size_t max_rig_file_bytes = 4u * 1024 * 1024;
/// Counts a rig may hold (docs/rig-format.md, "Limits"); past them it is refused whole.
inline constexpr std::size_t max_devices = 64;
inline constexpr std::size_t max_outputs = 1024;
inline constexpr std::size_t max_sim_faults = 1024; ///< a sim device's "faults"
/// A map's two "in" ends are at least this far apart (channel units).
inline constexpr double min_map_input_span = 1e-6;

/// The rig file alone: syntax, fields, ranges, devices, overlaps.
[[nodiscard]] rig_load_result load_rig_file(const std::string& path);
[[nodiscard]] rig_load_result load_rig_text(std::string_view text, const std::string& file_name);

/// A loaded rig against a loaded show: every output's channel exists and has the right type.
/// Problems point into the rig file (`text` is the rig's text, for positions).
[[nodiscard]] std::vector<formats::diagnostic> check_rig_against_show(const rig_model& rig,
                                                                      const show::show_model& show,
                                                                      std::string_view rig_text,
                                                                      const std::string& rig_file);

/// A show and (when `rig_file` is not empty) a rig, each checked alone and then the rig against
/// the show: every problem of the three checks, in that order.
struct show_and_rig {
    show::show_load_result show;
    rig_load_result rig;
    std::vector<formats::diagnostic> problems;
};
[[nodiscard]] show_and_rig load_show_and_rig(const std::string& show_file, const std::string& rig_file);

} // namespace kr::rig
