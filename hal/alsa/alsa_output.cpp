#include "kr/hal/alsa/alsa_output.hpp"

#include "alsa_pcm_setup.hpp"

#include <alsa/asoundlib.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <vector>

namespace kr::hal::alsa {

struct alsa_output::pcm {
    snd_pcm_t* handle = nullptr;
    snd_pcm_uframes_t buffer = 0;
    snd_pcm_uframes_t period = 0;
    ~pcm() {
        if (handle != nullptr) {
            snd_pcm_close(handle);
        }
    }
};

namespace {

std::string alsa_error(const char* what, int rc) { return std::string(what) + ": " + snd_strerror(rc); }

} // namespace

std::variant<std::unique_ptr<alsa_output>, std::string> alsa_output::open(const alsa_options& options,
                                                                          audio_stream& stream) {
    quiet_alsa();
    auto p = std::make_unique<pcm>();
    int rc = snd_pcm_open(&p->handle, options.device.c_str(), SND_PCM_STREAM_PLAYBACK, 0);
    if (rc < 0) {
        p->handle = nullptr;
        return "cannot open the ALSA device \"" + options.device + "\": " + snd_strerror(rc);
    }
    const unsigned rate = stream.sample_rate();
    if ((rc = configure_pcm(p->handle,
                            {stream.channels(), rate, static_cast<unsigned>(options.buffer_us),
                             static_cast<unsigned>(options.period_us)},
                            p->buffer, p->period)) < 0) {
        return "the ALSA device \"" + options.device + "\" cannot play " + std::to_string(stream.channels()) +
               " channel(s) of 16-bit samples at " + std::to_string(rate) + " Hz: " + snd_strerror(rc);
    }
    // Start when the queue is full, so the first frame plays a known queue after the first write.
    if ((rc = configure_timestamps(p->handle, p->buffer, p->period)) < 0) {
        return alsa_error(("the ALSA device \"" + options.device + "\" refused its software parameters").c_str(), rc);
    }
    snd_pcm_info_t* info = nullptr;
    snd_pcm_info_alloca(&info);
    std::string description = options.device;
    if (snd_pcm_info(p->handle, info) >= 0) {
        description += std::string(" (") + snd_pcm_info_get_name(info) + ")";
    }
    description += ": " + std::to_string(rate) + " Hz, " + std::to_string(stream.channels()) + " ch, buffer " +
                   std::to_string(p->buffer) + " frames, period " + std::to_string(p->period);
    return std::unique_ptr<alsa_output>(new alsa_output(std::move(p), stream, std::move(description)));
}

alsa_output::alsa_output(std::unique_ptr<pcm> p, audio_stream& stream, std::string description) noexcept
    : m_pcm(std::move(p)), m_stream(stream), m_description(std::move(description)) {
    m_thread = std::thread([this] { run(); });
}

alsa_output::~alsa_output() {
    m_quit = true;
    if (m_thread.joinable()) {
        m_thread.join();
    }
}

status alsa_output::do_start() noexcept {
    m_run.fetch_add(1, std::memory_order_acq_rel);
    m_playing = true;
    return status::ok;
}

void alsa_output::do_stop() noexcept { m_playing = false; }

audio_position alsa_output::do_position() const noexcept {
    const std::uint32_t run = m_run.load(std::memory_order_acquire);
    if (m_positions.take() && m_positions.front().run == run) {
        m_last = m_positions.front();
    }
    return m_last.run == run ? m_last.position : audio_position{};
}

audio_counters alsa_output::do_counters() const noexcept {
    return {m_readings.load(std::memory_order_relaxed), m_underruns.load(std::memory_order_relaxed),
            m_written.load(std::memory_order_relaxed), m_playing.load(std::memory_order_relaxed)};
}

void alsa_output::run() noexcept {
    snd_pcm_t* h = m_pcm->handle;
    const std::uint32_t channels = m_stream.channels();
    const snd_pcm_uframes_t chunk = std::max<snd_pcm_uframes_t>(m_pcm->period, 64);
    std::vector<float> floats(chunk * channels);
    std::vector<std::int16_t> samples(chunk * channels);
    snd_pcm_status_t* st = nullptr;
    snd_pcm_status_alloca(&st);
    bool was_playing = false;
    std::uint32_t run = 0; // the run being played
    std::int64_t next = 0; // the stream frame written next
    std::uint64_t sequence = 0;
    core::micros last_at = 0; // the newest reading's time (readings only go forward)
    auto recover = [&](long rc) {
        if (rc == -EPIPE) {
            m_underruns.fetch_add(1, std::memory_order_relaxed);
        }
        snd_pcm_prepare(h); // starts again when the queue is full
    };
    while (!m_quit.load(std::memory_order_relaxed)) {
        if (!m_playing.load(std::memory_order_acquire)) {
            if (was_playing) {
                snd_pcm_drop(h);
                was_playing = false;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
            continue;
        }
        if (!was_playing || run != m_run.load(std::memory_order_acquire)) {
            run = m_run.load(std::memory_order_acquire);
            snd_pcm_drop(h);
            snd_pcm_prepare(h);
            next = 0;
            last_at = 0;
            was_playing = true;
        }
        const snd_pcm_sframes_t avail = snd_pcm_avail_update(h);
        if (avail < 0) {
            recover(avail);
            continue;
        }
        if (static_cast<snd_pcm_uframes_t>(avail) < chunk && snd_pcm_state(h) == SND_PCM_STATE_RUNNING) {
            snd_pcm_wait(h, 50);
            continue;
        }
        const auto count = static_cast<std::uint32_t>(
            std::min<snd_pcm_uframes_t>(chunk, std::max<snd_pcm_uframes_t>(static_cast<snd_pcm_uframes_t>(avail), 1)));
        if (!m_stream.fill(next, floats.data(), count)) {
            std::fill(floats.begin(), floats.begin() + count * channels, 0.0f);
        }
        for (std::size_t i = 0; i < static_cast<std::size_t>(count) * channels; ++i) {
            samples[i] = static_cast<std::int16_t>(std::clamp(floats[i], -1.0f, 1.0f) * 32767.0f);
        }
        const snd_pcm_sframes_t n = snd_pcm_writei(h, samples.data(), count);
        if (n < 0) {
            recover(n);
            continue;
        }
        next += n;
        m_written.fetch_add(static_cast<std::uint64_t>(n), std::memory_order_relaxed);
        if (snd_pcm_status(h, st) == 0 && snd_pcm_status_get_state(st) == SND_PCM_STATE_RUNNING) {
            snd_htimestamp_t ts{};
            snd_pcm_status_get_htstamp(st, &ts);
            const core::micros at = static_cast<core::micros>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
            // Right after the start the driver has no timestamp yet (0): not a reading.
            if (at > last_at) {
                run_position& r = m_positions.back();
                r.position.frame = next - snd_pcm_status_get_delay(st);
                r.position.at = at;
                r.position.sequence = ++sequence;
                r.run = run;
                m_positions.publish();
                m_readings.fetch_add(1, std::memory_order_relaxed);
                last_at = at;
            }
        }
    }
    snd_pcm_drop(h);
}

} // namespace kr::hal::alsa
