// The sampler on every target: fixed point and float against double on a mixed clip (every
// channel type and interpolation), exact key values at key times, and cursor playback equal to
// a fresh seek. The images link the sampler, so the no-heap checks cover it too.
#include "kr/core/tracks/clip.hpp"
#include "kr_test.hpp"
#include "support/mixed_clip.hpp"
#include "support/test_rng.hpp"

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

// Fails the case when any sample differed from its track sampled alone, and says how many.
void expect_no_mismatches(const char* what, std::int64_t mismatches) {
    KR_CHECK(mismatches == 0);
    if (mismatches != 0) {
        kr::test::write_text(what);
        kr::test::write_text(" fast path mismatches: ");
        kr::test::write_integer(mismatches);
        kr::test::write_text("\n");
    }
}

// Scalar tracks placed around the fast path's window of 32-bit times (keys.hpp: [0, 2^31 µs)
// on a 32-bit target): inside it, ending at its last µs, straddling its end, beyond it and
// before 0, in every fast mode. sample_clip (the fast path where it licenses a track) must
// return what each track samples alone, bit for bit, at times inside, before and after the
// window — among them times 2^32 µs and more past a key, which 32-bit differences alias to
// times inside its span, and jumps either way that move the cursors far.
template <typename V>
void fast_path_window_agrees_with_track_sampling() {
    constexpr micros window = micros{1} << 31;
    struct placed {
        micros first, step;
        interp mode;
    };
    const placed placements[] = {
        {0, 400'000, interp::linear},                             // inside, from 0
        {window - 7 * 300'000 - 1, 300'000, interp::linear},      // inside, its last key at the window's last µs
        {window - 4 * 250'000, 250'000, interp::linear},          // straddling the window's end
        {window + 1'000, 500'000, interp::step},                  // beyond it
        {-1'000'000, 300'000, interp::nearest},                   // from before 0
        {123'456, 700'000, interp::nearest},                      // inside
        {window - 3 * 1'000'000, 1'000'000, interp::step},        // straddling
        {(micros{1} << 32) - 2'000'000, 500'000, interp::linear}, // past 2^32: aliases to 0 in 32 bits
    };
    constexpr unsigned tracks = sizeof(placements) / sizeof(placements[0]);
    constexpr unsigned keys_each = 8;
    scalar_key<V> keys[tracks * keys_each]{};
    scalar_shape<V> shapes[tracks * keys_each]{};
    track_desc descs[tracks]{};
    for (unsigned c = 0; c < tracks; ++c) {
        for (unsigned i = 0; i < keys_each; ++i) {
            auto& k = keys[c * keys_each + i];
            k.t = placements[c].first + placements[c].step * i;
            k.v = from_double<V>(((i * 7 + c * 3) % 11) * 9.5 - 40.0);
            k.mode = placements[c].mode;
        }
        prepare_scalar_keys(keys + c * keys_each, shapes + c * keys_each, keys_each);
        descs[c] = {channel_type::scalar, interp::linear, c * keys_each, keys_each};
    }
    const clip_view<V> clip{descs, keys, shapes, {}, {}};
    track_cursor cursors[tracks]{};
    channel_sample<V> out[tracks]{};
    kr::test::test_rng rng(71);
    std::int64_t mismatches = 0;
    auto check_at = [&](micros t) {
        sample_clip(clip, t, std::span<track_cursor>(cursors), std::span<channel_sample<V>>(out));
        for (unsigned c = 0; c < tracks; ++c) {
            track_cursor alone{};
            const V v = sample_scalar_track<V>(std::span(keys + c * keys_each, keys_each),
                                               std::span(shapes + c * keys_each, keys_each), interp::linear, t, alone);
            mismatches += v == out[c].scalar ? 0 : 1;
        }
    };
    // Forward through each placement's keys, as playback does, then seeks to the places that
    // matter and random jumps across the whole range.
    for (const placed& p : placements) {
        for (micros t = p.first - 200'000; t < p.first + p.step * keys_each + 200'000; t += 37'003) {
            check_at(t);
        }
    }
    const micros edges[] = {-1,
                            0,
                            1,
                            window - 1,
                            window,
                            window + 1,
                            (micros{1} << 32),
                            (micros{1} << 32) + 500,
                            (micros{1} << 32) + 400'123,
                            (micros{1} << 33) + 5,
                            -(micros{1} << 32) + 9,
                            INT64_MAX / 2};
    for (const micros t : edges) {
        check_at(t);
        check_at(300'001); // back inside, far from t
    }
    for (int n = 0; n < 400; ++n) {
        const auto r = static_cast<std::int64_t>(rng.next_u64() % (std::uint64_t{6} << 31)) - (std::int64_t{1} << 31);
        check_at(r);
    }
    expect_no_mismatches("scalar", mismatches);
}

// The same for fitted vec3 Catmull–Rom tracks (fixed point: their fast path samples the fits).
void fitted_vec3_window_agrees_with_track_sampling() {
    using V = q16_16;
    constexpr micros window = micros{1} << 31;
    constexpr unsigned tracks = 4, keys_each = 5, fit_room = 3 * (keys_each - 1) * tracks;
    const micros firsts[tracks] = {200'000, window - 5 * 400'000 - 1, window - 2 * 400'000,
                                   (micros{1} << 32) - 900'000};
    // On the stack, not static: the M0's RAM holds the deepest test's frame only once.
    vec3_key<V> keys[tracks * keys_each]{};
    scalar_fit<V> fits[fit_room]{};
    scalar_fit_piece pieces[fit_room]{};
    track_desc descs[tracks]{};
    scalar_fit_pool<V> pool{fits, fit_room, pieces, fit_room};
    for (unsigned c = 0; c < tracks; ++c) {
        for (unsigned i = 0; i < keys_each; ++i) {
            auto& k = keys[c * keys_each + i];
            k = {};
            k.t = firsts[c] + 400'000 * static_cast<micros>(i);
            k.v = {from_double<V>(((i * 5 + c) % 7) * 3.0 - 9.0), from_double<V>(i * 1.5), from_double<V>(c - i * 0.7)};
            k.mode = interp::catmull_rom;
        }
        fit_vec3_keys(keys + c * keys_each, keys_each, pool);
        descs[c] = {channel_type::vec3, interp::linear, c * keys_each, keys_each};
    }
    KR_CHECK(pool.fits_used == fit_room); // every segment fitted: the fast path is taken
    const clip_view<V> clip{descs, {}, {}, keys, {}};
    track_cursor cursors[tracks]{};
    channel_sample<V> out[tracks]{};
    std::int64_t mismatches = 0;
    auto check_at = [&](micros t) {
        sample_clip(clip, t, std::span<track_cursor>(cursors), std::span<channel_sample<V>>(out));
        for (unsigned c = 0; c < tracks; ++c) {
            track_cursor alone{};
            const vec3<V> v =
                sample_vec3_track<V>(std::span(keys + c * keys_each, keys_each), interp::linear, t, alone);
            mismatches += v == out[c].vec ? 0 : 1;
        }
    };
    for (const micros first : firsts) {
        for (micros t = first - 100'000; t < first + 400'000 * keys_each + 100'000; t += 29'011) {
            check_at(t);
        }
    }
    for (const micros t : {micros{-5}, micros{0}, window - 1, window, (micros{1} << 32) + 200'000,
                           (micros{1} << 32) + 700'000, micros{300'000}}) {
        check_at(t);
    }
    expect_no_mismatches("fitted vec3", mismatches);
}

// The same for fitted rotation tracks (fixed point: slerp and Catmull–Rom segments sample their
// fits on the fast path, which steps on from one fitted segment to the next), and for a track
// over a sub-range of another's keys, whose last key has a fit — the fast path must not step
// past it.
void fitted_quat_window_agrees_with_track_sampling() {
    using U = q3_29;
    constexpr micros window = micros{1} << 31;
    constexpr unsigned placed = 3, keys_each = 4, tracks = placed + 1;
    const micros firsts[placed] = {100'000, window - 2 * 500'000, (micros{1} << 32) - 700'000};
    const double turns[keys_each][4] = {
        {1, 0, 0, 0}, {0.95, 0.1, 0.28, 0}, {0.9, -0.2, 0.35, 0.1}, {0.97, -0.05, -0.2, 0.1}};
    // On the stack, not static: the M0's RAM holds the deepest test's frame only once.
    quat_key<U> keys[placed * keys_each]{};
    quat_fit<U> fits[placed * keys_each]{};
    track_desc descs[tracks]{};
    unsigned fitted = 0;
    for (unsigned c = 0; c < placed; ++c) {
        for (unsigned i = 0; i < keys_each; ++i) {
            auto& k = keys[c * keys_each + i];
            k.t = firsts[c] + 500'000 * static_cast<micros>(i);
            k.q = normalized(quat<U>{from_double<U>(turns[i][0]), from_double<U>(turns[i][c % 2 + 1]),
                                     from_double<U>(turns[i][2 - c % 2]), from_double<U>(turns[i][3])});
            k.mode = (i + c) % 2 == 0 ? interp::slerp : interp::catmull_rom;
        }
        fitted += prepare_quat_keys(keys + c * keys_each, keys_each, fits + c * keys_each, keys_each);
        descs[c] = {channel_type::quat, interp::slerp, c * keys_each, keys_each};
    }
    KR_CHECK(fitted == placed * (keys_each - 1));              // every segment fitted: the fast path is taken
    descs[placed] = {channel_type::quat, interp::slerp, 1, 2}; // keys 1 and 2 of the first track
    const clip_view<q16_16> clip{descs, {}, {}, {}, keys};
    track_cursor cursors[tracks]{};
    channel_sample<q16_16> out[tracks]{};
    std::int64_t mismatches = 0;
    auto check_at = [&](micros t) {
        sample_clip(clip, t, std::span<track_cursor>(cursors), std::span<channel_sample<q16_16>>(out));
        for (unsigned c = 0; c < tracks; ++c) {
            track_cursor alone{};
            const quat<U> q = sample_quat_track<U>(std::span(keys + descs[c].first_key, descs[c].key_count), t, alone);
            mismatches += q == out[c].rot ? 0 : 1;
        }
    };
    for (const micros first : firsts) {
        for (micros t = first - 100'000; t < first + 500'000 * keys_each + 100'000; t += 31'013) {
            check_at(t);
        }
    }
    for (const micros t : {micros{-5}, micros{0}, window - 1, window, (micros{1} << 32) + 100'000,
                           (micros{1} << 32) + 600'000, micros{700'000}, micros{1'300'000}}) {
        check_at(t);
    }
    expect_no_mismatches("fitted rotation", mismatches);
}

} // namespace

KR_TEST(sampler_fast_path_window_agrees_with_track_sampling) {
    fast_path_window_agrees_with_track_sampling<q16_16>();
    fast_path_window_agrees_with_track_sampling<float>();
    fitted_vec3_window_agrees_with_track_sampling();
    fitted_quat_window_agrees_with_track_sampling();
}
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
