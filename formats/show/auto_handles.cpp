// Automatic Bézier handles, as Blender computes them for F-curves (calchandleNurb_intern and
// BKE_fcurve_handles_recalc, classic smoothing "None"), in keyrig's relative (seconds, value)
// terms. For a key p with neighbours a (before) and b (after) — an end key mirrors its one
// neighbour, a = 2p − b — with intervals dx_a, dx_b and slopes s_a, s_b to them:
//
//   direction  (2, s_a + s_b)      each handle reaches 1/2.5614 of its own interval in time,
//   reach      dx_a' = min(dx_a, 5·dx_b), dx_b' = min(dx_b, 5·dx_a)
//   in         −(dx_a', (s_a + s_b)/2 · dx_a') / 2.5614
//   out        +(dx_b', (s_a + s_b)/2 · dx_b') / 2.5614
//
// auto_clamped (Blender's default) then, for a key with both neighbours: flat handles at a local
// extreme or plateau (both neighbours on one side, or level); otherwise a handle that would pass
// its neighbour's value ends at that value and the other handle turns to stay aligned with it
// (the in handle first). Both styles flatten the first and the last key when the channel holds
// its end values (constant extrapolation); with linear extrapolation they keep their slope.
#include <algorithm>
#include <cmath>

#include "kr/formats/show/show_model.hpp"

namespace kr::show {
namespace {

// Blender's handle length factor: a handle reaches 1/2.5614 ≈ 0.39 of its interval.
constexpr double blender_factor = 2.5614;
// A handle reaches no further than 5 times the other side's interval.
constexpr double reach_ratio = 5.0;

} // namespace

void compute_auto_handles(channel_model& channel) {
    if (channel.type != core::channel_type::scalar) {
        return;
    }
    auto& keys = channel.keys;
    const std::size_t n = keys.size();
    if (n < 2) {
        // Blender keeps a lone key's handles as inserted: level, so the value holds (or, with
        // linear extrapolation, goes on flat).
        for (key_model& k : keys) {
            if (k.auto_in) {
                k.in = {0, 0};
            }
            if (k.auto_out) {
                k.out = {0, 0};
            }
        }
        return;
    }
    const bool hold_ends = channel.extend == core::extrapolation::constant;
    for (std::size_t i = 0; i < n; ++i) {
        key_model& k = keys[i];
        if (!k.auto_in && !k.auto_out) {
            continue;
        }
        const bool has_prev = i > 0;
        const bool has_next = i + 1 < n;
        const double y = k.v[0];
        // The neighbours, an end key's mirrored.
        const double x_a = has_prev ? keys[i - 1].t : 2 * k.t - keys[i + 1].t;
        const double y_a = has_prev ? keys[i - 1].v[0] : 2 * y - keys[i + 1].v[0];
        const double x_b = has_next ? keys[i + 1].t : 2 * k.t - x_a;
        const double y_b = has_next ? keys[i + 1].v[0] : 2 * y - y_a;
        const double dx_a = k.t - x_a, dx_b = x_b - k.t;
        const double direction = (y - y_a) / dx_a + (y_b - y) / dx_b; // tvec's value part; its time part is 2
        const double reach_a = std::min(dx_a, reach_ratio * dx_b);
        const double reach_b = std::min(dx_b, reach_ratio * dx_a);
        const double left_dt = -2 * reach_a / (2 * blender_factor);
        const double right_dt = 2 * reach_b / (2 * blender_factor);
        double left_dv = -direction * reach_a / (2 * blender_factor);
        double right_dv = direction * reach_b / (2 * blender_factor);
        if (channel.auto_clamped && has_prev && has_next) {
            const double ydiff_a = y_a - y, ydiff_b = y_b - y;
            if ((ydiff_a <= 0 && ydiff_b <= 0) || (ydiff_a >= 0 && ydiff_b >= 0)) {
                left_dv = right_dv = 0;
            } else {
                bool left_violates = false, right_violates = false;
                if (ydiff_a <= 0 ? y_a > y + left_dv : y_a < y + left_dv) {
                    left_dv = y_a - y;
                    left_violates = true;
                }
                if (ydiff_a <= 0 ? y_b < y + right_dv : y_b > y + right_dv) {
                    right_dv = y_b - y;
                    right_violates = true;
                }
                if (left_violates) {
                    right_dv = left_dv / left_dt * right_dt;
                } else if (right_violates) {
                    left_dv = right_dv / right_dt * left_dt;
                }
            }
        }
        if (hold_ends && (!has_prev || !has_next)) {
            left_dv = right_dv = 0;
        }
        if (k.auto_in) {
            k.in = {left_dt, left_dv};
        }
        if (k.auto_out) {
            k.out = {right_dt, right_dv};
        }
    }
}

} // namespace kr::show
