#include "kr/cli/sample_schedule.hpp"

#include <charconv>
#include <cmath>

namespace kr::cli {
namespace {

std::vector<std::string> split_times(const std::string& s) {
    std::vector<std::string> out(1);
    for (char c : s) {
        if (c == ',') {
            out.emplace_back();
        } else if (c != ' ') {
            out.back() += c;
        }
    }
    return out;
}

} // namespace

std::optional<double> parse_seconds(const std::string& text) {
    double v = 0;
    const char* end = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(text.data(), end, v);
    if (text.empty() || ec != std::errc{} || ptr != end || !std::isfinite(v) || std::fabs(v) > 1e9) {
        return std::nullopt;
    }
    return v;
}

std::string seconds_text(core::micros t) {
    const bool negative = t < 0;
    const auto mag = negative ? 0ull - static_cast<unsigned long long>(t) : static_cast<unsigned long long>(t);
    std::string s = std::to_string(mag / 1000000);
    if (const unsigned long long frac = mag % 1000000; frac != 0) {
        std::string digits = std::to_string(frac);
        digits.insert(0, 6 - digits.size(), '0');
        while (digits.back() == '0') {
            digits.pop_back();
        }
        s += "." + digits;
    }
    return negative ? "-" + s : s;
}

sample_schedule::parsed sample_schedule::parse(const std::string& at, const std::string& from, const std::string& to,
                                               const std::string& step) {
    const bool have_range = !from.empty() || !to.empty() || !step.empty();
    if (at.empty() == !have_range) {
        return {std::nullopt, "give either --at T1,T2,… or all of --from, --to and --step"};
    }
    sample_schedule s;
    if (!at.empty()) {
        for (std::string& token : split_times(at)) {
            const auto seconds = parse_seconds(token);
            if (!seconds) {
                return {std::nullopt, "--at: \"" + token + "\" is not a time in seconds"};
            }
            if (s.m_list.size() == max_rows) {
                return {std::nullopt, "--at: more than " + std::to_string(max_rows) + " times"};
            }
            s.m_list.push_back({core::micros_from_seconds(*seconds), std::move(token)});
        }
        return {std::move(s), {}};
    }
    if (from.empty() || to.empty() || step.empty()) {
        return {std::nullopt, "--from, --to and --step go together"};
    }
    const auto a = parse_seconds(from), b = parse_seconds(to), d = parse_seconds(step);
    if (!a || !b || !d) {
        return {std::nullopt, "--from, --to and --step must be times in seconds"};
    }
    const core::micros first = core::micros_from_seconds(*a), last = core::micros_from_seconds(*b),
                       every = core::micros_from_seconds(*d);
    if (every <= 0) {
        return {std::nullopt, "--step must be at least 1 µs (0.000001)"};
    }
    if (last < first) {
        return {std::nullopt, "--to must not be before --from"};
    }
    const auto rows = static_cast<std::size_t>((last - first) / every) + 1;
    if (rows > max_rows) {
        return {std::nullopt, "that is " + std::to_string(rows) + " rows, more than " + std::to_string(max_rows) +
                                  "; use a larger --step"};
    }
    s.m_from = first;
    s.m_step = every;
    s.m_count = rows;
    return {std::move(s), {}};
}

sample_time sample_schedule::row(std::size_t i) const {
    if (!m_list.empty()) {
        return m_list[i];
    }
    const core::micros t = m_from + static_cast<core::micros>(i) * m_step;
    return {t, seconds_text(t)};
}

} // namespace kr::cli
