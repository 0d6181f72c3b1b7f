#include "kr/hal/alsa/alsa_capture.hpp"

#include "alsa_pcm_setup.hpp"

#include <alsa/asoundlib.h>

#include <algorithm>
#include <cerrno>
#include <vector>

namespace kr::hal::alsa {

struct alsa_capture::pcm {
    snd_pcm_t* handle = nullptr;
    snd_pcm_uframes_t period = 0;
    std::uint32_t rate = 0;
    ~pcm() {
        if (handle != nullptr) {
            snd_pcm_close(handle);
        }
    }
};

std::variant<std::unique_ptr<alsa_capture>, std::string> alsa_capture::open(const capture_options& options,
                                                                            block_handler handler) {
    quiet_alsa();
    auto p = std::make_unique<pcm>();
    int rc = snd_pcm_open(&p->handle, options.device.c_str(), SND_PCM_STREAM_CAPTURE, 0);
    if (rc < 0) {
        p->handle = nullptr;
        return "cannot open the ALSA capture device \"" + options.device + "\": " + snd_strerror(rc);
    }
    snd_pcm_uframes_t buffer = 0;
    if ((rc = configure_pcm(p->handle,
                            {1, options.sample_rate, static_cast<unsigned>(options.buffer_us),
                             static_cast<unsigned>(options.period_us)},
                            buffer, p->period)) < 0) {
        return "the ALSA capture device \"" + options.device + "\" cannot record one channel of 16-bit samples at " +
               std::to_string(options.sample_rate) + " Hz: " + snd_strerror(rc);
    }
    p->rate = options.sample_rate;
    if ((rc = configure_timestamps(p->handle, 0, 0)) < 0) {
        return "the ALSA capture device \"" + options.device + "\" refused timestamps: " + snd_strerror(rc);
    }
    std::string description = options.device + ": " + std::to_string(options.sample_rate) + " Hz, period " +
                              std::to_string(p->period) + " frames";
    return std::unique_ptr<alsa_capture>(new alsa_capture(std::move(p), std::move(handler), std::move(description)));
}

alsa_capture::alsa_capture(std::unique_ptr<pcm> p, block_handler handler, std::string description)
    : m_pcm(std::move(p)), m_handler(std::move(handler)), m_description(std::move(description)) {
    m_thread = std::thread([this] { run(); });
}

alsa_capture::~alsa_capture() {
    m_quit = true;
    if (m_thread.joinable()) {
        m_thread.join();
    }
}

void alsa_capture::run() noexcept {
    snd_pcm_t* h = m_pcm->handle;
    const snd_pcm_uframes_t chunk = std::max<snd_pcm_uframes_t>(m_pcm->period, 64);
    std::vector<std::int16_t> samples(chunk);
    std::vector<float> floats(chunk);
    snd_pcm_status_t* st = nullptr;
    snd_pcm_status_alloca(&st);
    std::int64_t read_total = 0;
    std::uint64_t sequence = 0;
    core::micros last_at = 0;
    snd_pcm_prepare(h);
    snd_pcm_start(h);
    while (!m_quit.load(std::memory_order_relaxed)) {
        const snd_pcm_sframes_t n = snd_pcm_readi(h, samples.data(), chunk); // blocks a period at most
        if (n < 0) {
            if (n == -EPIPE) {
                m_overruns.fetch_add(1, std::memory_order_relaxed);
            }
            snd_pcm_prepare(h);
            snd_pcm_start(h);
            continue;
        }
        for (snd_pcm_sframes_t i = 0; i < n; ++i) {
            floats[static_cast<std::size_t>(i)] = static_cast<float>(samples[static_cast<std::size_t>(i)]) / 32768.0f;
        }
        const std::int64_t first = read_total;
        read_total += n;
        audio_position p{};
        if (snd_pcm_status(h, st) == 0) {
            snd_htimestamp_t ts{};
            snd_pcm_status_get_htstamp(st, &ts);
            const core::micros at = static_cast<core::micros>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
            if (at > last_at) {
                // Captured by then: what was read, and what waits in the queue.
                p = {read_total + static_cast<std::int64_t>(snd_pcm_status_get_avail(st)), at, ++sequence};
                last_at = at;
            }
        }
        m_handler(floats.data(), static_cast<std::uint32_t>(n), first, p);
    }
    snd_pcm_drop(h);
}

} // namespace kr::hal::alsa
