// The sampler on every target: fixed point and float against double on a mixed clip (every
// channel type and interpolation), exact key values at key times, and cursor playback equal to
// a fresh seek. The images link the sampler, so the no-heap checks cover it too.
#include "kr/core/tracks/clip.hpp"
#include "kr_test.hpp"
#include "support/mixed_clip.hpp"

namespace {
using namespace kr::core;
using kr::test::mixed_clip;
constexpr unsigned n_tracks = mixed_clip<double>::track_count;

double rotation_angle(quat<double> a, quat<double> b) {
    const quat<double> d = conjugate(normalized(a)) * normalized(b);
    return 2 * kr::core::atan2(length(d.vec()), d.w < 0 ? -d.w : d.w);
}

template <typename V>
quat<double> as_double(quat<V> q) {
    return {to_double(q.w), to_double(q.x), to_double(q.y), to_double(q.z)};
}

// Range of each scalar track's values (for the "of range" tolerances): keys and handles.
constexpr double scalar_range = 60.0 + 8.0;
constexpr double bezier_n_range = 19.0;

template <typename V>
void compare_with_double(double value_tolerance, double rotation_tolerance) {
    const mixed_clip<double> reference;
    const mixed_clip<V> subject;
    track_cursor c_ref[n_tracks], c_sub[n_tracks];
    channel_sample<double> s_ref[n_tracks];
    channel_sample<V> s_sub[n_tracks];
    double worst_scalar = 0, worst_vec = 0, worst_rot = 0;
    for (micros t = -100000; t <= 4600000; t += 10000) {
        sample_clip(reference.view(), t, std::span<track_cursor>(c_ref), std::span<channel_sample<double>>(s_ref));
        sample_clip(subject.view(), t, std::span<track_cursor>(c_sub), std::span<channel_sample<V>>(s_sub));
        for (unsigned c : {0u, 4u}) {
            const double d = to_double(s_sub[c].scalar) - s_ref[c].scalar;
            worst_scalar =
                (d < 0 ? -d : d) / scalar_range > worst_scalar ? (d < 0 ? -d : d) / scalar_range : worst_scalar;
        }
        const double dn = to_double(s_sub[1].scalar) - s_ref[1].scalar;
        worst_scalar =
            (dn < 0 ? -dn : dn) / bezier_n_range > worst_scalar ? (dn < 0 ? -dn : dn) / bezier_n_range : worst_scalar;
        const double dv[] = {to_double(s_sub[2].vec.x) - s_ref[2].vec.x, to_double(s_sub[2].vec.y) - s_ref[2].vec.y,
                             to_double(s_sub[2].vec.z) - s_ref[2].vec.z};
        for (double d : dv) {
            worst_vec = (d < 0 ? -d : d) > worst_vec ? (d < 0 ? -d : d) : worst_vec;
        }
        const double a = rotation_angle(as_double(s_sub[3].rot), s_ref[3].rot);
        worst_rot = a > worst_rot ? a : worst_rot;
    }
    KR_CHECK_NEAR(worst_scalar, 0, value_tolerance);
    KR_CHECK_NEAR(worst_vec, 0, value_tolerance); // vec3 values span [0, 1]
    KR_CHECK_NEAR(worst_rot, 0, rotation_tolerance);
}

template <typename V>
void exact_at_keys() {
    const mixed_clip<V> clip;
    for (unsigned i = 0; i < 8; ++i) {
        track_cursor c;
        const auto& k = clip.scalars[i];
        KR_CHECK(sample_scalar_track<V>(std::span(clip.scalars, 8), std::span(clip.shapes, 8), interp::linear, k.t,
                                        c) == k.v);
    }
    for (const auto& k : clip.vec3s) {
        track_cursor c;
        KR_CHECK(sample_vec3_track<V>(clip.vec3s, interp::linear, k.t, c) == k.v);
    }
    for (const auto& k : clip.quats) {
        track_cursor c;
        KR_CHECK(sample_quat_track<unit_t<V>>(clip.quats, k.t, c) == k.q);
    }
}

template <typename V>
void playback_equals_seek() {
    const mixed_clip<V> clip;
    track_cursor playing[n_tracks];
    channel_sample<V> a[n_tracks], b[n_tracks];
    bool same = true;
    for (micros t = 0; t <= 4500000; t += 20000) {
        track_cursor fresh[n_tracks];
        sample_clip(clip.view(), t, std::span<track_cursor>(playing), std::span<channel_sample<V>>(a));
        sample_clip(clip.view(), t, std::span<track_cursor>(fresh), std::span<channel_sample<V>>(b));
        for (unsigned c = 0; c < n_tracks; ++c) {
            same = same && a[c].scalar == b[c].scalar && a[c].vec == b[c].vec && a[c].rot == b[c].rot;
        }
    }
    KR_CHECK(same);
}

} // namespace

KR_TEST(sampler_fixed_within_bounds_of_double) { compare_with_double<q16_16>(2e-5, 1e-4); }
KR_TEST(sampler_float_within_bounds_of_double) { compare_with_double<float>(1e-6, 1e-5); }
KR_TEST(sampler_exact_at_keys) {
    exact_at_keys<double>();
    exact_at_keys<float>();
    exact_at_keys<q16_16>();
}
KR_TEST(sampler_playback_equals_seek) {
    playback_equals_seek<float>();
    playback_equals_seek<q16_16>();
}
