#include "kr/cli/play_status.hpp"

#include <algorithm>
#include <cmath>

namespace kr::cli {

void take_snapshot(const player::player& p, const player::loop_stats& loop, status_snapshot& s,
                   const hal::audio_output* card, const timecode_input* tc) noexcept {
    s.state = p.state();
    s.reason = p.reason();
    s.show_time = p.show_time();
    s.plays = p.plays_completed();
    s.loop = loop;
    s.axis_count = std::min(p.axis_names().size(), status_snapshot::max_axes);
    for (std::size_t i = 0; i < s.axis_count; ++i) {
        s.axes[i] = p.axis(i);
    }
    s.device_count = std::min(p.device_names().size(), status_snapshot::max_devices);
    for (std::size_t i = 0; i < s.device_count; ++i) {
        s.devices[i] = p.device(i);
    }
#if defined(KR_HAVE_AUDIO)
    s.timecode = tc != nullptr;
    if (tc != nullptr) {
        s.chase = tc->chase().state();
        s.chase_stats = tc->chase().stats();
        s.capture_overruns = tc->overruns();
    }
#else
    (void)tc;
#endif
    s.audio = card != nullptr && p.audio() != nullptr;
    if (s.audio) {
        s.audio_clock = p.audio()->stats();
        s.audio_card = card->counters();
    }
}

nlohmann::ordered_json to_json(const status_snapshot& s, const player::player& p, const char* type) {
    return to_json(s, p.axis_names(), p.device_names(), type);
}

nlohmann::ordered_json to_json(const status_snapshot& s, const std::vector<std::string>& axis_names,
                               const std::vector<std::string>& device_names, const char* type) {
    nlohmann::ordered_json j;
    j["type"] = type;
    j["state"] = player::to_string(s.state);
    if (s.reason != player::stop_reason::none) {
        j["reason"] = player::to_string(s.reason);
    }
    j["show_time"] = std::round(s.show_time * 1000) / 1000;
    j["plays"] = s.plays;
    j["ticks"] = s.loop.ticks;
    j["late_ticks"] = s.loop.late;
    j["missed_ticks"] = s.loop.missed;
    j["max_lateness_us"] = s.loop.max_lateness;
    auto& h = j["lateness_us"];
    for (std::size_t b = 0; b < s.loop.histogram.counts.size(); ++b) {
        // Appended, not "<" + to_string(…): GCC 12 at -O3 warns falsely on that (-Wrestrict).
        const bool below = b < player::lateness_histogram::bounds.size();
        std::string name = below ? "<" : ">=";
        name +=
            std::to_string(below ? player::lateness_histogram::bounds[b] : player::lateness_histogram::bounds.back());
        h[name] = s.loop.histogram.counts[b];
    }
    // Percentiles of the wake-ups' lateness and of the ticks' own work (µs; each the upper edge
    // of a fine bucket, so never below the truth), with the exact maximum.
    j["lateness"] = {{"p50_us", s.loop.lateness.percentile(50)},
                     {"p99_us", s.loop.lateness.percentile(99)},
                     {"max_us", s.loop.lateness.max},
                     {"at_least_1ms", s.loop.lateness.at_least(1000)}};
    j["work"] = {
        {"p50_us", s.loop.work.percentile(50)}, {"p99_us", s.loop.work.percentile(99)}, {"max_us", s.loop.work.max}};
    auto& limits = j["limit_hits"];
    limits = nlohmann::ordered_json::object();
    for (std::size_t i = 0; i < s.axis_count; ++i) {
        const core::limit_counters& c = s.axes[i].limits;
        limits[axis_names[i]] = {{"clamped", c.clamped},
                                 {"speed", c.speed},
                                 {"acceleration", c.acceleration},
                                 {"forced_stop", c.forced_stop}};
    }
    auto& devices = j["devices"];
    devices = nlohmann::ordered_json::object();
    for (std::size_t i = 0; i < s.device_count; ++i) {
        const player::device_status& d = s.devices[i];
        devices[device_names[i]] = {{"written", d.frames.written},
                                    {"dropped", d.frames.dropped},
                                    {"errors", d.frames.errors},
                                    {"lost", d.lost},
                                    {"losses", d.losses}};
    }
    if (s.audio) {
        // The show clock follows the sound card (docs/player.md: clock sources).
        j["clock"] = "audio";
        j["audio"] = {{"locked", s.audio_clock.locked},
                      {"latency_ms", s.audio_latency_ms},
                      {"error_us", s.audio_clock.last_error},
                      {"rate_ppm", std::round((s.audio_clock.rate_ratio - 1) * 1e6 * 10) / 10},
                      {"jumps", s.audio_clock.jumps},
                      {"readings", s.audio_clock.readings},
                      {"rejected", s.audio_clock.rejected},
                      {"underruns", s.audio_card.underruns}};
    } else if (s.timecode) {
        const auto& c = s.chase_stats;
        j["clock"] = "ltc";
        j["timecode"] = {{"state", player::to_string(s.chase)},
                         {"frames", c.frames},
                         {"invalid", c.invalid},
                         {"dropouts", c.dropouts},
                         {"relocations", c.relocations},
                         {"error_us", c.last_error},
                         {"rate_ppm", std::round((c.rate_ratio - 1) * 1e6 * 10) / 10},
                         {"overruns", s.capture_overruns}};
    } else {
        j["clock"] = "ticks";
    }
    return j;
}

} // namespace kr::cli
