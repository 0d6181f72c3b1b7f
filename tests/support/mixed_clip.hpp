// A small clip with every channel type and interpolation mode, built directly in core key
// arrays (no loader), for sampler tests on the host and on the targets. Fixed capacity: no heap.
#pragma once

#include <cstdint>

#include "kr/core/tracks/clip.hpp"

namespace kr::test {

template <typename V>
struct mixed_clip {
    using U = core::unit_t<V>;
    static constexpr unsigned scalar_count = 14;
    static constexpr unsigned vec3_count = 6;
    static constexpr unsigned quat_count = 6;
    static constexpr unsigned track_count = 5;

    core::scalar_key<V> scalars[scalar_count];
    core::scalar_shape<V> shapes[scalar_count];
    core::vec3_key<V> vec3s[vec3_count];
    core::quat_key<U> quats[quat_count];
    core::track_desc tracks[track_count];
    core::bezier_inverse_table<U> bezier_tables[2]; ///< track 0's two Bézier segments
    core::quat_fit<U> quat_fits[quat_count];        ///< the Catmull–Rom segments'

    mixed_clip(const mixed_clip&) = delete; // its segments point into bezier_tables and quat_fits
    mixed_clip& operator=(const mixed_clip&) = delete;

    mixed_clip() {
        using core::from_double;
        using core::interp;
        const core::interp scalar_modes[] = {interp::linear, interp::bezier,  interp::step,   interp::catmull_rom,
                                             interp::ease,   interp::nearest, interp::bezier, interp::linear};
        // Track 0: 8 scalar keys with mixed segment modes; track 1: 6 keys as one bezier_n curve.
        const double t0[] = {0.0, 0.4, 0.7, 1.5, 2.0, 2.6, 3.1, 4.0};
        const double v0[] = {0, 25, -10, 40, 5, 30, -20, 10};
        for (unsigned i = 0; i < 8; ++i) {
            auto& k = scalars[i];
            k.t = core::micros_from_seconds(t0[i]);
            k.v = from_double<V>(v0[i]);
            k.mode = scalar_modes[i];
            auto& sh = shapes[i];
            sh.in_dt = -core::micros_from_seconds(0.1);
            sh.in_dv = from_double<V>(i % 2 ? 3.0 : -3.0);
            sh.out_dt = core::micros_from_seconds(0.15);
            sh.out_dv = from_double<V>(i % 2 ? -4.0 : 4.0);
            sh.ease.type = i % 2 ? core::ease_type::elastic : core::ease_type::back;
        }
        for (unsigned i = 0; i < 6; ++i) {
            auto& k = scalars[8 + i];
            k.t = core::micros_from_seconds(0.5 + 0.6 * i);
            k.v = from_double<V>(i % 2 ? 12.0 : -7.0);
        }
        const core::interp vec_modes[] = {interp::catmull_rom, interp::linear,      interp::ease,
                                          interp::step,        interp::catmull_rom, interp::linear};
        for (unsigned i = 0; i < vec3_count; ++i) {
            auto& k = vec3s[i];
            k.t = core::micros_from_seconds(0.3 * i * i);
            k.v = {from_double<V>(0.1 * i), from_double<V>(1.0 - 0.15 * i), from_double<V>(i % 2 ? 0.9 : 0.2)};
            k.mode = vec_modes[i];
            k.ease.type = core::ease_type::cubic;
        }
        const core::interp quat_modes[] = {interp::slerp,       interp::catmull_rom, interp::nlerp,
                                           interp::catmull_rom, interp::step,        interp::slerp};
        const double axes[][4] = {{1, 0, 0, 0},          {0.9, 0.1, 0.3, -0.2}, {0.2, 0.9, -0.1, 0.3},
                                  {-0.5, 0.5, 0.5, 0.5}, {0.7, 0, 0.7, 0.1},    {0.95, -0.3, 0, 0}};
        for (unsigned i = 0; i < quat_count; ++i) {
            auto& k = quats[i];
            k.t = core::micros_from_seconds(0.7 * i);
            k.q = core::normalized(core::quat<U>{from_double<U>(axes[i][0]), from_double<U>(axes[i][1]),
                                                 from_double<U>(axes[i][2]), from_double<U>(axes[i][3])});
            k.mode = quat_modes[i];
        }
        core::prepare_scalar_keys(scalars, shapes, 8, bezier_tables, 2);
        core::prepare_scalar_keys(scalars + 8, shapes + 8, 6);
        core::prepare_quat_keys(quats, quat_count, quat_fits, quat_count);
        tracks[0] = {core::channel_type::scalar, interp::linear, 0, 8};
        tracks[1] = {core::channel_type::scalar, interp::bezier_n, 8, 6};
        tracks[2] = {core::channel_type::vec3, interp::linear, 0, vec3_count};
        tracks[3] = {core::channel_type::quat, interp::slerp, 0, quat_count};
        tracks[4] = {core::channel_type::scalar, interp::linear, 3, 2}; // a sub-range of keys
    }

    [[nodiscard]] core::clip_view<V> view() const { return {tracks, scalars, shapes, vec3s, quats}; }
};

} // namespace kr::test
