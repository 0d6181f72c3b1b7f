#include "alsa_pcm_setup.hpp"

namespace kr::hal::alsa {
namespace {
void quiet(const char*, int, const char*, int, const char*, ...) {}
} // namespace

int configure_pcm(snd_pcm_t* pcm, const pcm_shape& shape, snd_pcm_uframes_t& buffer, snd_pcm_uframes_t& period) {
    snd_pcm_hw_params_t* hw = nullptr;
    snd_pcm_hw_params_alloca(&hw);
    unsigned buffer_us = shape.buffer_us, period_us = shape.period_us;
    int rc = 0;
    if ((rc = snd_pcm_hw_params_any(pcm, hw)) < 0 ||
        (rc = snd_pcm_hw_params_set_access(pcm, hw, SND_PCM_ACCESS_RW_INTERLEAVED)) < 0 ||
        (rc = snd_pcm_hw_params_set_format(pcm, hw, SND_PCM_FORMAT_S16_LE)) < 0 ||
        (rc = snd_pcm_hw_params_set_channels(pcm, hw, shape.channels)) < 0 ||
        (rc = snd_pcm_hw_params_set_rate(pcm, hw, shape.rate, 0)) < 0 ||
        (rc = snd_pcm_hw_params_set_buffer_time_near(pcm, hw, &buffer_us, nullptr)) < 0 ||
        (rc = snd_pcm_hw_params_set_period_time_near(pcm, hw, &period_us, nullptr)) < 0 ||
        (rc = snd_pcm_hw_params(pcm, hw)) < 0) {
        return rc;
    }
    snd_pcm_hw_params_get_buffer_size(hw, &buffer);
    snd_pcm_hw_params_get_period_size(hw, &period, nullptr);
    return 0;
}

int configure_timestamps(snd_pcm_t* pcm, snd_pcm_uframes_t start_threshold, snd_pcm_uframes_t avail_min) {
    snd_pcm_sw_params_t* sw = nullptr;
    snd_pcm_sw_params_alloca(&sw);
    int rc = 0;
    if ((rc = snd_pcm_sw_params_current(pcm, sw)) < 0 ||
        (rc = snd_pcm_sw_params_set_tstamp_mode(pcm, sw, SND_PCM_TSTAMP_ENABLE)) < 0 ||
        (rc = snd_pcm_sw_params_set_tstamp_type(pcm, sw, SND_PCM_TSTAMP_TYPE_MONOTONIC)) < 0 ||
        (start_threshold > 0 && (rc = snd_pcm_sw_params_set_start_threshold(pcm, sw, start_threshold)) < 0) ||
        (avail_min > 0 && (rc = snd_pcm_sw_params_set_avail_min(pcm, sw, avail_min)) < 0) ||
        (rc = snd_pcm_sw_params(pcm, sw)) < 0) {
        return rc;
    }
    return 0;
}

void quiet_alsa() noexcept { snd_lib_error_set_handler(quiet); }

} // namespace kr::hal::alsa
