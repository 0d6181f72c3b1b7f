// Sound coming in through ALSA (libasound, directly): an I/O thread reads the capture device a
// period at a time and hands each block to a handler on that thread, with the newest position
// reading — the frame being captured at a driver timestamp on CLOCK_MONOTONIC (frames read +
// the frames still queued, from snd_pcm_status()) — so the handler can tell when each sample
// arrived without trusting when the thread woke. An overrun (the thread was starved) is counted
// and the device restarted; the frame count goes on, so positions stay truthful.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <variant>

#include "kr/hal/audio_output.hpp"

namespace kr::hal::alsa {

struct capture_options {
    std::string device = "default";
    std::uint32_t sample_rate = 48000;
    core::micros period_us = 10'000;
    core::micros buffer_us = 200'000;
};

class alsa_capture {
public:
    /// Called on the capture thread with `count` mono samples (−1…1) from stream frame `first`,
    /// and the newest position reading (its frame may be past the block's end).
    using block_handler =
        std::function<void(const float* samples, std::uint32_t count, std::int64_t first, const audio_position& at)>;

    /// Opens the device (one channel of 16-bit samples at the rate asked) and starts capturing;
    /// the reason in words when it cannot.
    static std::variant<std::unique_ptr<alsa_capture>, std::string> open(const capture_options& options,
                                                                         block_handler handler);
    ~alsa_capture();
    alsa_capture(const alsa_capture&) = delete;
    alsa_capture& operator=(const alsa_capture&) = delete;

    [[nodiscard]] std::uint64_t overruns() const noexcept { return m_overruns.load(std::memory_order_relaxed); }
    [[nodiscard]] const std::string& description() const noexcept { return m_description; }

private:
    struct pcm;
    alsa_capture(std::unique_ptr<pcm> p, block_handler handler, std::string description);
    void run() noexcept;

    std::unique_ptr<pcm> m_pcm;
    block_handler m_handler;
    std::string m_description;
    std::atomic<bool> m_quit{false};
    std::atomic<std::uint64_t> m_overruns{0};
    std::thread m_thread;
};

} // namespace kr::hal::alsa
