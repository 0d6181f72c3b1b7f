// Finding the segment for a time: O(1) amortised for forward playback through a per-track
// cursor, O(log n) binary search for a seek; backwards and random access are always correct.
#pragma once

#include <cstdint>

#include "kr/core/time.hpp"

namespace kr::core {

/// Per-track playback state, 8 bytes: the segment used last and, for a scalar track that may
/// take sample_clip's fast path, where that segment's key is in the clip's scalar key array.
///
/// A cursor belongs to one track of one clip: value-initialise the cursors (`track_cursor{}`)
/// when the clip they are used with changes.
struct track_cursor {
    /// Sentinel of fast_offset: no fast path (not yet sampled, or not a track that has one).
    static constexpr std::uint32_t no_fast_path = UINT32_MAX;
    std::uint32_t segment = 0;
    /// The key's byte offset in the clip's scalar key array (an offset, not an index, to save
    /// the multiplication). Set only by the sampler's general path, after it checked the track
    /// (scalar, not bezier_n, constant extrapolation, prepared as one range); the fast path
    /// itself checks the offset against the array and the time against the key's span.
    std::uint32_t fast_offset = no_fast_path;
};

/// The index i of the key that starts the segment containing t: t_i ≤ t < t_{i+1}; 0 before
/// the first key and count − 1 at or after the last. `time_of(i)` returns key i's time; keys
/// are strictly increasing in time; count ≥ 1.
template <typename TimeOf>
[[nodiscard]] constexpr std::uint32_t find_segment(std::uint32_t count, micros t, track_cursor& cursor,
                                                   TimeOf time_of) noexcept {
    const std::uint32_t last = count - 1;
    std::uint32_t i = cursor.segment < count ? cursor.segment : 0;
    // The common cases: still in the same segment, or moved on to the next one.
    if (time_of(i) <= t) {
        if (i == last || t < time_of(i + 1)) {
            return cursor.segment = i;
        }
        if (i + 1 == last || t < time_of(i + 2)) {
            return cursor.segment = i + 1;
        }
    }
    if (t < time_of(0)) {
        return cursor.segment = 0;
    }
    if (t >= time_of(last)) {
        return cursor.segment = last;
    }
    // Binary search for the last key with time ≤ t, in [0, last): a fixed number of halvings
    // with a conditional move instead of a branch, so a random seek costs no mispredictions.
    std::uint32_t lo = 0;
    std::uint32_t n = last;
#if !(defined(KR_CORE_COMPACT) && KR_CORE_COMPACT)
    // First, one guess in proportion to time: keys spread evenly land on their segment at once
    // (a seek then costs two key reads, not log₂ n dependent ones); a miss narrows the search.
    // Not on small microcontrollers, where the division is a software routine.
    {
        // float: a guess needs no more digits, and its division is the quicker.
        const float f = static_cast<float>(t - time_of(0)) / static_cast<float>(time_of(last) - time_of(0));
        std::uint32_t g = static_cast<std::uint32_t>(f * static_cast<float>(last));
        g = g < last ? g : last - 1;
        if (time_of(g) <= t && t < time_of(g + 1)) {
            return cursor.segment = g;
        }
        if (time_of(g) <= t) {
            lo = g + 1; // time_of(g + 1) ≤ t: the answer is in [g + 1, last)
            n = last - lo;
        } else {
            n = g; // the answer is in [0, g)
        }
    }
#endif
    while (n > 1) {
        const std::uint32_t half = n / 2;
        lo = time_of(lo + half) <= t ? lo + half : lo;
        n -= half;
    }
    return cursor.segment = lo;
}

} // namespace kr::core
