// The simulated sound card: a playback clock that runs at a chosen rate error against the
// monotonic clock (a cheap USB DAC is often 0.1 % off), reports its position once per period
// with a jittery timestamp (and, if asked, now and then a wild one), like ALSA's period
// interrupts. Nothing is played: only the clock matters to the show. Deterministic: the same
// seed gives the same readings. Runs on any monotonic_clock (the sim_clock in tests).
#pragma once

#include <cstdint>

#include "kr/hal/audio_output.hpp"
#include "kr/hal/monotonic_clock.hpp"

namespace kr::hal::sim {

struct sim_audio_options {
    std::uint32_t sample_rate = 48000;
    double rate_error_ppm = 0;         ///< + runs fast: more frames per second of monotonic time
    std::uint32_t period_frames = 480; ///< one reading per period (10 ms at 48 kHz)
    core::micros jitter_us = 300;      ///< each timestamp off by up to ± this (uniform)
    std::uint32_t outlier_every = 0;   ///< 0: none; else every N-th reading is off by outlier_us
    core::micros outlier_us = 4000;
    /// This fraction of the readings is late by up to late_max_us (uniform): the reading thread
    /// preempted between the position and its timestamp, as on a busy machine — measured on
    /// the loopback card under qemu: 5 % of the readings 1–4 ms late, one in thousands 27 ms.
    double late_fraction = 0;
    core::micros late_max_us = 4000;
    core::micros start_latency_us = 3000; ///< from start() until the first frame plays
    std::uint64_t seed = 1;
};

class sim_audio_output final : public audio_output {
public:
    sim_audio_output(const monotonic_clock& clock, const sim_audio_options& options) noexcept
        : m_clock(clock), m_options(options), m_rng(options.seed == 0 ? 1 : options.seed) {}

    /// The stream frame truly being played at monotonic time t (fractional), what a test
    /// compares the show clock with; 0 before the stream starts (as if it played on after a stop).
    [[nodiscard]] double true_frame_at(core::micros t) const noexcept {
        if (!m_started || t < m_first_frame_at) {
            return 0;
        }
        return static_cast<double>(t - m_first_frame_at) * frames_per_us();
    }

    /// The stream jumps by `frames` (a seek, or a stall when negative): from now on the card
    /// plays that much further on (readings follow at the next period).
    void jump(std::int64_t frames) noexcept {
        m_first_frame_at -= static_cast<core::micros>(static_cast<double>(frames) / frames_per_us());
        const double now_frame = true_frame_at(m_clock.now());
        m_periods = static_cast<std::uint64_t>(now_frame > 0 ? now_frame / m_options.period_frames : 0);
    }

private:
    double frames_per_us() const noexcept {
        return static_cast<double>(m_options.sample_rate) * (1.0 + m_options.rate_error_ppm * 1e-6) / 1e6;
    }
    status do_start() noexcept override {
        m_running = m_started = true;
        m_first_frame_at = m_clock.now() + m_options.start_latency_us;
        m_periods = 0;
        return status::ok;
    }
    void do_stop() noexcept override { m_running = false; }
    audio_position do_position() const noexcept override {
        if (m_running) {
            // Every period boundary passed by now gives a reading (the newest one counts).
            const core::micros now = m_clock.now();
            while (true) {
                const double frame = static_cast<double>((m_periods + 1) * m_options.period_frames);
                const auto at = m_first_frame_at + static_cast<core::micros>(frame / frames_per_us());
                if (at > now) {
                    break;
                }
                ++m_periods;
                ++m_sequence;
                const auto jitter = static_cast<double>(m_options.jitter_us);
                core::micros off = static_cast<core::micros>(uniform() * 2.0 * jitter - jitter);
                if (m_options.outlier_every != 0 && m_sequence % m_options.outlier_every == 0) {
                    off += m_options.outlier_us;
                }
                if (m_options.late_fraction > 0 && uniform() < m_options.late_fraction) {
                    off += static_cast<core::micros>(uniform() * static_cast<double>(m_options.late_max_us));
                }
                m_last = {static_cast<std::int64_t>(frame), at + off, m_sequence};
            }
        }
        return m_last;
    }
    audio_counters do_counters() const noexcept override {
        return {m_sequence, 0, m_periods * m_options.period_frames, m_running};
    }
    std::uint32_t do_sample_rate() const noexcept override { return m_options.sample_rate; }

    double uniform() const noexcept { // xorshift64*, in [0, 1)
        m_rng ^= m_rng >> 12;
        m_rng ^= m_rng << 25;
        m_rng ^= m_rng >> 27;
        return static_cast<double>((m_rng * 2685821657736338717ULL) >> 11) * (1.0 / 9007199254740992.0);
    }

    const monotonic_clock& m_clock;
    sim_audio_options m_options;
    bool m_running = false;
    bool m_started = false; ///< ever started (true_frame_at keeps answering after a stop)
    core::micros m_first_frame_at = 0;
    mutable std::uint64_t m_periods = 0;
    mutable std::uint64_t m_sequence = 0;
    mutable audio_position m_last{};
    mutable std::uint64_t m_rng;
};

} // namespace kr::hal::sim
