// The rows `keyrig sample` prints: the times of --at T1,T2,… or of --from/--to/--step, parsed
// and checked before any file is read, and produced one at a time, so a range of ten million
// rows costs no more memory than one (the CSV streams; docs/cli.md).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "kr/core/time.hpp"

namespace kr::cli {

/// One row: its time and how the t column prints it (an --at token as given; a range time as
/// exact decimal seconds).
struct sample_time {
    core::micros t = 0;
    std::string text;
};

class sample_schedule {
public:
    /// The most rows one command prints.
    static constexpr std::size_t max_rows = 10'000'000;

    struct parsed;
    /// From the options as given (an empty string: not given). Exactly one of --at or the whole
    /// range must be given; times are decimal seconds within ±1e9, finite.
    [[nodiscard]] static parsed parse(const std::string& at, const std::string& from, const std::string& to,
                                      const std::string& step);

    [[nodiscard]] std::size_t size() const noexcept { return m_list.empty() ? m_count : m_list.size(); }
    [[nodiscard]] sample_time row(std::size_t i) const;

private:
    std::vector<sample_time> m_list; ///< --at
    core::micros m_from = 0, m_step = 1;
    std::size_t m_count = 0; ///< a range's rows
};

struct sample_schedule::parsed {
    std::optional<sample_schedule> schedule;
    std::string error; ///< why not, for "keyrig sample: …"
};

/// Decimal seconds ("1.25", "-0.5", "2e-3"): finite, within ±1e9; nothing else.
[[nodiscard]] std::optional<double> parse_seconds(const std::string& text);

/// Exact decimal seconds of a µs time: 250000 → "0.25", -1 → "-0.000001".
[[nodiscard]] std::string seconds_text(core::micros t);

} // namespace kr::cli
