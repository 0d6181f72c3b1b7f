#include "kr/firmware/boards/linux/ltc_input.hpp"

#include <cmath>

namespace kr::player {

namespace {
timecode_options chase_options(const ltc_input_options& o) {
    timecode_options t;
    t.tick_rate_hz = o.tick_rate_hz;
    t.frames_per_second = o.rate.frames_per_second();
    t.tc_start_s = o.tc_start_s;
    t.freewheel_us = o.freewheel_us;
    return t;
}
} // namespace

ltc_input::ltc_input(const ltc_input_options& options)
    : m_options(options), m_reader(48000, options.rate), m_capture_line(2'000'000, 1000, 50'000),
      m_chase(chase_options(options)) {}

ltc_input::~ltc_input() { m_capture.reset(); } // the capture thread stops before the rest goes

std::variant<std::unique_ptr<ltc_input>, std::string> ltc_input::open(const ltc_input_options& options) {
    std::unique_ptr<ltc_input> in(new ltc_input(options));
    hal::alsa::capture_options co;
    co.device = options.device;
    co.sample_rate = 48000;
    ltc_input* self = in.get();
    auto opened =
        hal::alsa::alsa_capture::open(co, [self](const float* s, std::uint32_t n, std::int64_t first,
                                                 const hal::audio_position& at) { self->on_block(s, n, first, at); });
    if (auto* why = std::get_if<std::string>(&opened)) {
        return *why;
    }
    in->m_capture = std::move(std::get<std::unique_ptr<hal::alsa::alsa_capture>>(opened));
    return in;
}

void ltc_input::on_block(const float* samples, std::uint32_t count, std::int64_t first, const hal::audio_position& at) {
    auto frame_us = [](std::int64_t frame) {
        return static_cast<core::micros>(std::llround(static_cast<double>(frame) * 1e6 / 48000));
    };
    if (at.sequence != 0) {
        (void)m_capture_line.add(frame_us(at.frame), static_cast<double>(at.at));
    }
    for (const formats::ltc_frame& f : m_reader.read(std::span(samples, count), first)) {
        double when = 0;
        if (f.reverse || !m_capture_line.at(frame_us(f.first_sample), when)) {
            continue; // played backwards, or no timing yet: not a frame the show can follow
        }
        const std::uint32_t head = m_head.load(std::memory_order_relaxed);
        if (head - m_tail.load(std::memory_order_acquire) >= ring_size) {
            m_lost.fetch_add(1, std::memory_order_relaxed); // the tick has not taken them: full
            continue;
        }
        m_ring[head % ring_size] = {static_cast<core::micros>(std::llround(when)), f.seconds};
        m_head.store(head + 1, std::memory_order_release);
    }
}

void ltc_input::on_tick(std::int64_t j, core::micros now) noexcept {
    std::uint32_t tail = m_tail.load(std::memory_order_relaxed);
    const std::uint32_t head = m_head.load(std::memory_order_acquire);
    for (; tail != head; ++tail) {
        const timed_frame& f = m_ring[tail % ring_size];
        m_chase.add_frame(f.at, f.seconds);
    }
    m_tail.store(tail, std::memory_order_release);
    m_chase.on_tick(j, now);
}

} // namespace kr::player
