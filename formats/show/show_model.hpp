// A show as loaded and validated: plain data in double precision and SI units (seconds,
// radians), independent of the number type it will be sampled with. build_clip() turns it
// into the core's key arrays for float, double or fixed point.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "kr/core/curves/easing.hpp"
#include "kr/core/curves/interp.hpp"
#include "kr/core/time.hpp"
#include "kr/formats/json/diagnostic.hpp"

namespace kr::show {

struct ease_model {
    core::ease_type type = core::ease_type::sine;
    core::ease_mode mode = core::ease_mode::in_out;
    double back = 1.70158;
    double amplitude = 1.0;
    double period = 0.3;
    core::elastic_style style = core::elastic_style::penner;
    /// Blender's elastic amplitude in value units ("swing"), when the show gives it so; < 0 when
    /// not. The loader resolves it per segment: ÷ |change| into `amplitude`, or on a segment
    /// without change into style blender_swing with `amplitude` = the swing.
    double swing = -1;
};

struct key_model {
    double t = 0;                             ///< seconds
    std::array<double, 3> v{};                ///< scalar: v[0]; vec3: x, y, z
    std::array<double, 4> q{1, 0, 0, 0};      ///< quat: unit, [w, x, y, z]
    core::interp mode = core::interp::linear; ///< the segment starting at this key
    std::array<double, 2> in{};               ///< Bézier in handle (dt ≤ 0 s, dv), relative
    std::array<double, 2> out{};              ///< Bézier out handle (dt ≥ 0 s, dv), relative
    bool auto_in = true;                      ///< handle computed (auto-clamped), not given
    bool auto_out = true;
    ease_model ease;
};

struct channel_model {
    std::string name;
    core::channel_type type = core::channel_type::scalar;
    core::interp mode = core::interp::linear;                   ///< channel default (bezier_n: channel-wide)
    core::extrapolation extend = core::extrapolation::constant; ///< "extrapolate" (scalar channels)
    bool auto_clamped = true;         ///< "handles": automatic handles auto-clamped (Blender's default) or auto
    std::size_t components_first = 0; ///< mode components: the index of the w channel (x, y, z follow)
    std::vector<key_model> keys;
};

/// The show's soundtrack: motion locked to it (`keyrig play` follows the sound card's clock).
struct audio_model {
    std::string file;             ///< as written in the show
    std::string path;             ///< where it is: relative paths are taken from the show file's folder
    double offset = 0;            ///< show time (s) at which the audio's first sample plays; may be negative
    formats::text_position where; ///< of /audio/file in the show, for problems with the file itself
};

struct show_model {
    std::string name;
    std::vector<channel_model> channels;
    std::optional<audio_model> audio;
};

/// Where the show ends: its latest key, to the µs (the player's end, keyrig compile's show_end_us).
[[nodiscard]] inline core::micros show_end(const show_model& show) noexcept {
    double end = 0;
    for (const channel_model& ch : show.channels) {
        for (const key_model& k : ch.keys) {
            end = k.t > end ? k.t : end;
        }
    }
    return core::micros_from_seconds(end);
}

/// Auto-clamped Bézier handles for every scalar key that was given none (see
/// docs/show-format.md): smooth through the key, flat at local extremes and at the first and
/// last key, never beyond a neighbouring key's value, handle length 1/2.5614 of the
/// neighbouring interval — the rules of Blender's "Auto Clamped" handles.
void compute_auto_handles(channel_model& channel);

} // namespace kr::show
