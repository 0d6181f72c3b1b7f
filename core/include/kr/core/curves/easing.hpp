// Easing curves between two keys: progress f(s) for s ∈ [0, 1], f(0) = 0, f(1) = 1 (back and
// elastic overshoot in between). Penner's equations:
//   in      the named curve (sine: 1 − cos(sπ/2); quad…quint: s², s³, s⁴, s⁵; expo: 2^(10s − 10);
//           circ: 1 − √(1 − s²); back: s²((c + 1)s − c) with c = overshoot; bounce: 1 − out(1 − s);
//           elastic: −a·2^(10(s − 1))·sin((s − 1 − σ)·2π/p), σ = p/4 if a ≤ 1 else p/(2π)·asin(1/a))
//   out     1 − in(1 − s)
//   in_out  in(2s)/2 below s = ½, 1 − in(2 − 2s)/2 above (back's overshoot × 1.525 here, as
//           Penner and Blender do, so the in_out dip matches the single-sided one)
// expo is (2^(10s − 10) − 2^−10)/(1 − 2^−10): exactly 0 at s = 0 and 1 at s = 1, continuous
// (Penner's formula alone jumps by 2^−10 there), as Blender has it.
// elastic with style `blender` is Blender's own variant (blenlib easing), which a show exported
// from Blender needs: amplitude and period relative to the segment as for Penner's, but an
// amplitude below 1 scales the swing (blended in near the key, Blender's elastic_blend) instead
// of meaning 1, `out` is not the mirror of `in`, `in_out` measures its phase in whole segments,
// and the shape of a falling segment differs from a rising one (Blender keeps the change's sign).
#pragma once

#include <cstdint>

#include "kr/core/number/numeric.hpp"

namespace kr::core {

enum class ease_type : std::uint8_t { sine, quad, cubic, quart, quint, expo, circ, back, bounce, elastic };
enum class ease_mode : std::uint8_t { in, out, in_out };
/// blender_swing: Blender's elastic on a segment without change, which swings about the key
/// with Blender's amplitude in value units: the spec's amplitude is that swing (÷ 2^scale_log2)
/// and the progress is the offset from the key's value (÷ 2^scale_log2), as ease_between adds.
enum class elastic_style : std::uint8_t { penner, blender, blender_swing };

/// An ease's parameters in the unit type U. back is any overshoot (negative too), amplitude any
/// relative amplitude ≥ 0, period any non-zero fraction of the segment (negative too, as
/// Blender allows). Q3.29 holds ±4 only, so in fixed point a spec whose numbers or progress
/// reach further is kept scaled (make_ease_spec chooses the scales): back and amplitude are
/// stored ÷ 2^scale_log2 and so is the progress ease_progress returns (lerp it with
/// lerp_scaled); the period is stored ÷ 2^period_log2. Floating point keeps both at 0.
template <typename U>
struct ease_spec {
    ease_type type = ease_type::sine;
    ease_mode mode = ease_mode::in_out;
    U back = from_double<U>(1.70158);  ///< back: overshoot (1.70158 ≈ 10 % dip), ÷ 2^scale_log2
    U amplitude = from_double<U>(1.0); ///< elastic: peak amplitude over the change (≤ 1 means 1), ÷ 2^scale_log2
    U period = from_double<U>(0.3);    ///< elastic: period as a fraction of the segment, ÷ 2^period_log2
    elastic_style style = elastic_style::penner;
    std::int8_t scale_log2 = 0;  ///< the progress (and back, amplitude) are stored ÷ 2^scale_log2
    std::int8_t period_log2 = 0; ///< the period is stored ÷ 2^period_log2
};

/// The spec for these parameters in U, scaled where U's range needs it (fixed point; floating
/// point is stored as given). Parameters within ±3 are never scaled. At load time only.
template <typename U>
[[nodiscard]] ease_spec<U> make_ease_spec(ease_type type, ease_mode mode, double back, double amplitude, double period,
                                          elastic_style style) noexcept;

/// The same spec in double, unscaled (the fitter's and the checker's exact curve).
template <typename U>
[[nodiscard]] ease_spec<double> ease_spec_in_double(const ease_spec<U>& spec) noexcept;

/// f(s) at s = elapsed/span (span > 0; s is clamped to [0, 1]) for the value family V, divided by
/// 2^spec.scale_log2. Both s and 1 − s are formed from the times, so expo and elastic, which look
/// at s − 1, keep full precision near the end of the segment. float is computed in double
/// (elastic's angle reaches 2π/period and would otherwise lose float's last digits).
/// `falling`: the segment's value decreases (only Blender's elastic looks at it).
template <typename V>
[[nodiscard]] unit_t<V> ease_progress(const ease_spec<unit_t<V>>& spec, micros elapsed, micros span,
                                      bool falling = false) noexcept;

/// The eased value between a and b: lerp by the scaled progress.
template <typename V>
[[nodiscard]] V ease_between(V a, V b, const ease_spec<unit_t<V>>& spec, micros elapsed, micros span,
                             bool falling = false) noexcept {
    const unit_t<V> p = ease_progress<V>(spec, elapsed, span, falling);
    if (spec.style == elastic_style::blender_swing) {
        return add_scaled(a, p, spec.scale_log2);
    }
    return lerp_scaled(a, b, p, spec.scale_log2);
}

} // namespace kr::core
