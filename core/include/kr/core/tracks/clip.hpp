// A clip: a set of typed tracks over caller-owned key arrays, and the sampler that evaluates
// every channel at a time t into a caller buffer. Sampling cannot fail and never allocates;
// the key data must have passed a loader's validation (times strictly increasing, t1 > t0,
// handles on the right side, bezier_n within max_bezier_n keys) and been prepared, each track's
// keys as one range (prepare_scalar_keys, prepare_quat_keys).
//
// Before the first key and after the last, every channel holds its end key's value. At a key's
// exact time the key's own value is returned bit for bit (except inside a bezier_n channel,
// whose curve passes through its first and last key only).
#pragma once

#include <cstdint>
#include <span>

#include "kr/core/tracks/cursor.hpp"
#include "kr/core/tracks/keys.hpp"

namespace kr::core {

/// One channel: its type, its channel-wide mode (only bezier_n is channel-wide; otherwise each
/// key's mode applies) and where its keys start in the clip's array of that type.
///
/// A quat track with channel_mode interp::components is built from four scalar tracks (w, x,
/// y, z) that come before it in the clip: first_key is the w track's index; its own keys (if
/// any) are not sampled.
struct track_desc {
    channel_type type = channel_type::scalar;
    interp channel_mode = interp::linear;
    std::uint32_t first_key = 0;
    std::uint32_t key_count = 0;
    extrapolation extend = extrapolation::constant; ///< scalar tracks: beyond the end keys
};

template <typename V>
struct clip_view {
    std::span<const track_desc> tracks;
    std::span<const scalar_key<V>> scalar_keys;
    std::span<const scalar_shape<V>> scalar_shapes; ///< parallel to scalar_keys
    std::span<const vec3_key<V>> vec3_keys;
    std::span<const quat_key<unit_t<V>>> quat_keys;
};

/// The sampled value of one channel; the member matching its type is set.
template <typename V>
struct channel_sample {
    V scalar{};
    vec3<V> vec{};
    quat<unit_t<V>> rot{};
};

/// Samples every track at time t. cursors and out must have one entry per track.
template <typename V>
void sample_clip(const clip_view<V>& clip, micros t, std::span<track_cursor> cursors,
                 std::span<channel_sample<V>> out) noexcept;

/// One track alone (what sample_clip does per channel).
template <typename V>
[[nodiscard]] V sample_scalar_track(std::span<const scalar_key<V>> keys, std::span<const scalar_shape<V>> shapes,
                                    interp channel_mode, micros t, track_cursor& cursor,
                                    extrapolation extend = extrapolation::constant) noexcept;
template <typename V>
[[nodiscard]] vec3<V> sample_vec3_track(std::span<const vec3_key<V>> keys, interp channel_mode, micros t,
                                        track_cursor& cursor) noexcept;
template <typename U>
[[nodiscard]] quat<U> sample_quat_track(std::span<const quat_key<U>> keys, micros t, track_cursor& cursor) noexcept;

} // namespace kr::core
