#include "kr/formats/show/curve_checks.hpp"

#include <algorithm>
#include <array>

#include "kr/core/tracks/clip.hpp"
#include "kr/formats/show/clip_builder.hpp"

namespace kr::show {

std::vector<curve_overshoot> catmull_rom_overshoots(const show_model& show, double fraction) {
    std::vector<curve_overshoot> found;
    const clip_storage<double> clip = build_clip<double>(show);
    const auto view = clip.view();
    for (std::size_t c = 0; c < show.channels.size() && c < clip.tracks.size(); ++c) {
        const channel_model& ch = show.channels[c];
        if (ch.type == core::channel_type::quat || ch.keys.size() < 3) {
            continue;
        }
        const int dims = ch.type == core::channel_type::vec3 ? 3 : 1;
        double lo = ch.keys[0].v[0], hi = lo;
        for (const key_model& k : ch.keys) {
            for (int d = 0; d < dims; ++d) {
                lo = std::min(lo, k.v[static_cast<std::size_t>(d)]);
                hi = std::max(hi, k.v[static_cast<std::size_t>(d)]);
            }
        }
        const double range = hi - lo;
        if (range <= 0) {
            continue;
        }
        const core::track_desc& d = clip.tracks[c];
        core::track_cursor cursor{};
        for (std::size_t i = 0; i + 1 < ch.keys.size(); ++i) {
            if (ch.keys[i].mode != core::interp::catmull_rom) {
                continue;
            }
            const core::micros t0 = core::micros_from_seconds(ch.keys[i].t);
            const core::micros t1 = core::micros_from_seconds(ch.keys[i + 1].t);
            double worst = 0;
            for (int s = 1; s < 64; ++s) {
                const core::micros t = t0 + (t1 - t0) * s / 64;
                std::array<double, 3> v{};
                if (dims == 1) {
                    v[0] = core::sample_scalar_track(view.scalar_keys.subspan(d.first_key, d.key_count),
                                                     view.scalar_shapes.subspan(d.first_key, d.key_count),
                                                     d.channel_mode, t, cursor, d.extend);
                } else {
                    const auto p = core::sample_vec3_track(view.vec3_keys.subspan(d.first_key, d.key_count),
                                                           d.channel_mode, t, cursor);
                    v = {p.x, p.y, p.z};
                }
                for (int k = 0; k < dims; ++k) {
                    const auto dk = static_cast<std::size_t>(k);
                    const double a = std::min(ch.keys[i].v[dk], ch.keys[i + 1].v[dk]);
                    const double b = std::max(ch.keys[i].v[dk], ch.keys[i + 1].v[dk]);
                    worst = std::max({worst, a - v[dk], v[dk] - b});
                }
            }
            if (worst > fraction * range) {
                found.push_back({c, i, worst, range});
            }
        }
    }
    return found;
}

} // namespace kr::show
