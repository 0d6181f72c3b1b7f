// SMPTE LTC from a sound input (a show controller's timecode on a line input): ALSA capture
// (hal/alsa/alsa_capture.hpp), libltc decoding on the capture thread (formats/audio/ltc_reader),
// each frame's start sample mapped to the monotonic clock by the capture's own position readings
// (a reference_line of frames against driver timestamps), and the frames handed to the tick
// through a wait-free ring, where timecode_chase follows them.
#pragma once

#include <array>
#include <atomic>
#include <memory>
#include <string>
#include <variant>

#include "kr/firmware/player/outside_clock.hpp"
#include "kr/firmware/player/reference_line.hpp"
#include "kr/firmware/player/timecode_chase.hpp"
#include "kr/formats/audio/ltc_reader.hpp"
#include "kr/hal/alsa/alsa_capture.hpp"

namespace kr::player {

struct ltc_input_options {
    std::string device = "default";
    formats::timecode_rate rate{25, false};
    double tc_start_s = 0;
    core::micros freewheel_us = 1'000'000;
    int tick_rate_hz = 100;
};

class ltc_input final : public outside_clock {
public:
    static std::variant<std::unique_ptr<ltc_input>, std::string> open(const ltc_input_options& options);
    ~ltc_input() override;

    void on_tick(std::int64_t j, core::micros now) noexcept override;
    [[nodiscard]] const play_timebase& timebase() const noexcept override { return m_chase; }
    [[nodiscard]] bool ended() const noexcept override { return m_chase.state() == chase_state::stopped; }
    [[nodiscard]] const timecode_chase& chase() const noexcept { return m_chase; }
    [[nodiscard]] std::uint64_t overruns() const noexcept { return m_capture ? m_capture->overruns() : 0; }
    [[nodiscard]] std::uint64_t lost_frames() const noexcept { return m_lost.load(std::memory_order_relaxed); }

private:
    explicit ltc_input(const ltc_input_options& options);
    void on_block(const float* samples, std::uint32_t count, std::int64_t first, const hal::audio_position& at);

    struct timed_frame {
        core::micros at;
        double seconds;
    };
    ltc_input_options m_options;
    formats::ltc_reader m_reader;
    reference_line m_capture_line; // capture thread: stream frame (as µs) → monotonic µs
    timecode_chase m_chase;        // tick thread
    static constexpr std::uint32_t ring_size = 128;
    std::array<timed_frame, ring_size> m_ring{};
    std::atomic<std::uint32_t> m_head{0}, m_tail{0};
    std::atomic<std::uint64_t> m_lost{0};
    std::unique_ptr<hal::alsa::alsa_capture> m_capture;
};

} // namespace kr::player
