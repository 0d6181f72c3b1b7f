// The sound card through ALSA (libasound, directly): an I/O thread keeps the card's buffer full
// from an audio_stream and, after every write, reads snd_pcm_status() — the frames still queued
// (delay) and the CLOCK_MONOTONIC timestamp of that reading, taken by the driver — so the frame
// being played out is written − delay at that time. The tick reads the newest of those
// positions from a wait-free mailbox and never waits for the card.
//
// An underrun (the card ran dry: the thread was starved) is counted and the card restarted;
// the stream goes on from where it was, so the show clock sees the stall and follows it.
//
// Every start() is a run of its own: the stream from its frame 0 again, even when the stop
// before it came too soon for the thread to notice, and position() only ever answers with a
// reading of the present run (sequence 0 until there is one) — a play that starts the card
// again (keyrig serve's next play) never sees where the last one was.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <thread>
#include <variant>

#include "kr/hal/audio_output.hpp"
#include "kr/hal/newest_frame_mailbox.hpp"

namespace kr::hal::alsa {

struct alsa_options {
    std::string device = "default";   ///< an ALSA PCM name: default, hw:0,0, plughw:Loopback,0,0, …
    core::micros buffer_us = 500'000; ///< the card's queue (what a starved thread may lose)
    core::micros period_us = 10'000;  ///< how often the card asks for more (and is read)
};

class alsa_output final : public audio_output {
public:
    /// Opens and configures the card for the stream's rate and channels (16-bit samples); the
    /// reason in words when it cannot (no such device, busy, rate refused). Nothing plays
    /// until start().
    static std::variant<std::unique_ptr<alsa_output>, std::string> open(const alsa_options& options,
                                                                        audio_stream& stream);
    ~alsa_output() override;
    alsa_output(const alsa_output&) = delete;
    alsa_output& operator=(const alsa_output&) = delete;

    /// The card's name as ALSA reports it, and its actual buffer and period (frames).
    [[nodiscard]] const std::string& description() const noexcept { return m_description; }

private:
    struct pcm;
    alsa_output(std::unique_ptr<pcm> p, audio_stream& stream, std::string description) noexcept;
    status do_start() noexcept override;
    void do_stop() noexcept override;
    audio_position do_position() const noexcept override;
    audio_counters do_counters() const noexcept override;
    std::uint32_t do_sample_rate() const noexcept override { return m_stream.sample_rate(); }
    void run() noexcept;

    std::unique_ptr<pcm> m_pcm;
    audio_stream& m_stream;
    std::string m_description;
    std::thread m_thread;
    /// A reading and the run it belongs to.
    struct run_position {
        audio_position position;
        std::uint32_t run = 0;
    };
    std::atomic<bool> m_playing{false};
    std::atomic<std::uint32_t> m_run{0}; ///< start()s so far
    std::atomic<bool> m_quit{false};
    std::atomic<std::uint64_t> m_readings{0};
    std::atomic<std::uint64_t> m_underruns{0};
    std::atomic<std::uint64_t> m_written{0};
    mutable newest_frame_mailbox<run_position> m_positions;
    mutable run_position m_last{};
};

} // namespace kr::hal::alsa
