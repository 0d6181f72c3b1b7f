#include <cmath>

#include "kr/formats/show/show_model.hpp"

namespace kr::show {
namespace {

// Blender's handle length factor: a handle reaches 1/2.5614 ≈ 0.39 of its interval.
constexpr double handle_fraction = 1.0 / 2.5614;

} // namespace

void compute_auto_handles(channel_model& channel) {
    if (channel.type != core::channel_type::scalar) {
        return;
    }
    auto& keys = channel.keys;
    const std::size_t n = keys.size();
    for (std::size_t i = 0; i < n; ++i) {
        key_model& k = keys[i];
        if (!k.auto_in && !k.auto_out) {
            continue;
        }
        const bool has_prev = i > 0;
        const bool has_next = i + 1 < n;
        // Interval lengths on each side (an end key mirrors its one neighbour).
        const double dx_prev = has_prev ? k.t - keys[i - 1].t : (has_next ? keys[i + 1].t - k.t : 0);
        const double dx_next = has_next ? keys[i + 1].t - k.t : dx_prev;
        const double left_dt = -dx_prev * handle_fraction;
        const double right_dt = dx_next * handle_fraction;
        double left_dv = 0;
        double right_dv = 0;
        if (has_prev && has_next) {
            const double y0 = keys[i - 1].v[0], y1 = k.v[0], y2 = keys[i + 1].v[0];
            const double slope = ((y1 - y0) / dx_prev + (y2 - y1) / dx_next) / 2;
            const bool extreme = (y0 - y1 <= 0 && y2 - y1 <= 0) || (y0 - y1 >= 0 && y2 - y1 >= 0);
            if (!extreme) {
                left_dv = slope * left_dt;
                right_dv = slope * right_dt;
                // Clamp: a handle may not pass its neighbour's value; then keep both aligned.
                bool left_clamped = false;
                if ((y0 < y1 && y1 + left_dv < y0) || (y0 > y1 && y1 + left_dv > y0)) {
                    left_dv = y0 - y1;
                    left_clamped = true;
                }
                bool right_clamped = false;
                if ((y2 > y1 && y1 + right_dv > y2) || (y2 < y1 && y1 + right_dv < y2)) {
                    right_dv = y2 - y1;
                    right_clamped = true;
                }
                if (left_clamped) {
                    right_dv = left_dv / left_dt * right_dt;
                } else if (right_clamped) {
                    left_dv = right_dv / right_dt * left_dt;
                }
            }
        }
        // First and last keys (the value holds beyond them) get flat handles.
        if (k.auto_in) {
            k.in = {left_dt, left_dv};
        }
        if (k.auto_out) {
            k.out = {right_dt, right_dv};
        }
    }
}

} // namespace kr::show
