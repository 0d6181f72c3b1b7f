// The set-up both ALSA ends share (alsa_output.cpp, alsa_capture.cpp): interleaved 16-bit
// samples at the given shape, and the driver's timestamps on CLOCK_MONOTONIC — the player's
// clock, which the readings of either end are compared on. Private to hal/alsa.
#pragma once

#include <alsa/asoundlib.h>

namespace kr::hal::alsa {

struct pcm_shape {
    unsigned channels = 1;
    unsigned rate = 48000;
    unsigned buffer_us = 0; ///< asked for; the driver picks the nearest it can
    unsigned period_us = 0;
};

/// Hardware parameters for `shape`; `buffer` and `period` get the sizes the driver chose
/// (frames). 0, or the ALSA error.
int configure_pcm(snd_pcm_t* pcm, const pcm_shape& shape, snd_pcm_uframes_t& buffer, snd_pcm_uframes_t& period);

/// Software parameters: timestamps on CLOCK_MONOTONIC, and (playback: non-zero) when to start
/// and to wake. 0, or the ALSA error.
int configure_timestamps(snd_pcm_t* pcm, snd_pcm_uframes_t start_threshold, snd_pcm_uframes_t avail_min);

/// libasound prints its own complaints to stderr (a missing card: eight lines of configuration
/// evaluation); keyrig says what went wrong itself, once.
void quiet_alsa() noexcept;

} // namespace kr::hal::alsa
