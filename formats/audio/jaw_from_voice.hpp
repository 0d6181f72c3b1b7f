// A jaw track from a voice recording, as audio-driven jaws do it (VSA, Bottango): the voice band
// (a 300–3000 Hz band-pass), its envelope (a peak follower with separate attack and release),
// in decibels below the recording's loud parts (so a soft syllable opens the jaw too and the
// noise floor does not), then reduced to a few keys per syllable — where each opening and each
// closing is reached — rather than one key per sample. The keys are Bézier keys with automatic (clamped) handles:
// smooth, and never past their neighbours.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace kr::formats {

struct jaw_options {
    double attack_ms = 15;               ///< how fast the envelope follows a rise
    double release_ms = 80;              ///< how fast it falls back
    double low_hz = 300, high_hz = 3000; ///< the voice band
    double range_db = 24;                ///< from closed to open: this many dB up to the loud level
    double turn = 0.15;                  ///< a turn of the opening smaller than this (of the range) is no key
    double hold_open_ms = 200;           ///< an opening held longer gets a key at both its ends
    double hold_closed_ms = 100;         ///< a closing (a pause) held longer likewise: it stays closed
    double frame_ms = 10;                ///< the envelope's resolution
};

struct jaw_key {
    double t = 0;    ///< seconds from the recording's start
    double open = 0; ///< 0 closed … 1 fully open
};

/// The jaw's keys for a mono recording at `sample_rate`.
[[nodiscard]] std::vector<jaw_key> jaw_from_voice(std::span<const float> mono, double sample_rate,
                                                  const jaw_options& options = {});

/// The envelope behind the keys (0…1 per frame), for plots and tests.
[[nodiscard]] std::vector<double> voice_envelope(std::span<const float> mono, double sample_rate,
                                                 const jaw_options& options = {});

} // namespace kr::formats
