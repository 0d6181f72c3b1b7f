// The sampler: cursors (forward O(1), seek, backwards, random access) agree with a fresh binary
// search; ends hold; outputs are finite; and sampling allocates nothing (counted).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <vector>

#include "kr/core/tracks/clip.hpp"
#include "support/allocation_counter.hpp"
#include "support/mixed_clip.hpp"
#include "support/test_rng.hpp"

namespace {
using namespace kr::core;
using kr::test::mixed_clip;

static_assert(sizeof(track_cursor) <= 8, "cursor state must stay within 8 bytes per channel");

template <typename V>
std::vector<channel_sample<V>> sample_fresh(const clip_view<V>& view, micros t) {
    std::vector<track_cursor> cursors(view.tracks.size());
    std::vector<channel_sample<V>> out(view.tracks.size());
    sample_clip(view, t, std::span(cursors), std::span(out));
    return out;
}

// Sample times in every order a player uses: forward every `step` µs from `from` to `to` (past
// both ends when the range is), backwards every `back` µs, then `seeks` random times around the
// range, each with its neighbour one microsecond later.
std::vector<micros> playback_times(micros from, micros to, micros step, micros back, int seeks, std::uint64_t seed) {
    std::vector<micros> times;
    for (micros t = from; t <= to; t += step) {
        times.push_back(t);
    }
    for (micros t = to; t >= from; t -= back) {
        times.push_back(t);
    }
    kr::test::test_rng rng(seed);
    const double margin = static_cast<double>(to - from) / 5;
    for (int i = 0; i < seeks; ++i) {
        const auto t =
            static_cast<micros>(rng.uniform(static_cast<double>(from) - margin, static_cast<double>(to) + margin));
        times.push_back(t);
        times.push_back(t + 1);
    }
    return times;
}

// Playing through `times` with one set of cursors gives, at every time and on every track,
// exactly what fresh cursors (a binary search, the general path) give.
template <typename V>
void playing_agrees_with_fresh_cursors(const clip_view<V>& view, const std::vector<micros>& times) {
    std::vector<track_cursor> cursors(view.tracks.size());
    std::vector<channel_sample<V>> out(view.tracks.size());
    for (micros t : times) {
        sample_clip(view, t, std::span(cursors), std::span(out));
        const auto fresh = sample_fresh(view, t);
        for (std::size_t c = 0; c < out.size(); ++c) {
            ASSERT_EQ(out[c].scalar, fresh[c].scalar) << "track " << c << " at " << t << " µs";
            ASSERT_EQ(out[c].vec, fresh[c].vec) << "track " << c << " at " << t << " µs";
            ASSERT_EQ(out[c].rot, fresh[c].rot) << "track " << c << " at " << t << " µs";
        }
    }
}

template <typename V>
void cursor_orders_agree() {
    const mixed_clip<V> clip;
    playing_agrees_with_fresh_cursors(clip.view(), playback_times(-200000, 5000000, 10000, 37000, 500, 9));
}

TEST(Sampler, CursorForwardBackwardRandomAgreeDouble) { cursor_orders_agree<double>(); }
TEST(Sampler, CursorForwardBackwardRandomAgreeFloat) { cursor_orders_agree<float>(); }
TEST(Sampler, CursorForwardBackwardRandomAgreeFixed) { cursor_orders_agree<q16_16>(); }

// Tracks built to exercise sample_clip's fast path for linear scalar tracks and the cases it
// must leave to the general path: runs of linear segments broken by other modes, linear
// extrapolation, one key, a track over a prefix of another's keys, a bezier_n curve whose keys
// say "linear". Key times on whole milliseconds, so 1 kHz playback lands on every key.
template <typename V>
struct fast_path_clip {
    std::vector<scalar_key<V>> keys;
    std::vector<scalar_shape<V>> shapes;
    std::vector<vec3_key<V>> vec3s;
    std::vector<track_desc> tracks;
    // Fixed point fits its Bézier, ease and Catmull–Rom segments (scalar_fit.hpp); the fast path
    // samples them too, and leaves the cells that did not certify to the general path.
    std::vector<scalar_fit<V>> fits = std::vector<scalar_fit<V>>(96);
    std::vector<scalar_fit_piece> pieces = std::vector<scalar_fit_piece>(96 * scalar_fit_max_pieces);
    scalar_fit_pool<V> pool{fits.data(), 96, pieces.data(), 96 * scalar_fit_max_pieces};

    fast_path_clip() {
        add({0, 120, 250, 400, 610, 800}, interp::linear, {});
        add({30, 200, 350, 420, 700, 900, 950}, interp::linear,
            {interp::linear, interp::linear, interp::step, interp::linear, interp::bezier});
        add({100, 300, 500, 650}, interp::linear, {}, extrapolation::linear);
        add({440}, interp::linear, {});
        tracks.push_back({channel_type::scalar, interp::linear, 0, 3}); // keys 0..2 of track 0
        add({50, 300, 520, 640, 880}, interp::bezier_n, {});
        add({0, 150, 330, 480, 700, 860, 1000}, interp::linear,
            {interp::nearest, interp::bezier, interp::ease, interp::catmull_rom, interp::ease, interp::linear});
        vec3s.push_back({0, {V(0), V(1), V(2)}, interp::linear, {}});
        vec3s.push_back({500000, {V(4), V(-1), V(2)}, interp::linear, {}});
        tracks.insert(tracks.begin() + 2, {channel_type::vec3, interp::linear, 0, 2}); // a vec3 between them
        // A vec3 track of fitted segments (fixed point's vec3 fast path): Catmull–Rom, an ease,
        // and a bounce, whose kinks leave cells to the general path.
        const std::vector<int> ms = {20, 180, 390, 560, 610, 830, 990};
        const interp modes[] = {interp::catmull_rom, interp::catmull_rom, interp::ease,  interp::catmull_rom,
                                interp::ease,        interp::catmull_rom, interp::linear};
        for (std::size_t i = 0; i < ms.size(); ++i) {
            vec3_key<V> k;
            k.t = micros{ms[i]} * 1000;
            const double a = 0.61 * static_cast<double>(i);
            k.v = {from_double<V>(30 * std::sin(a)), from_double<V>(-20 * std::cos(a)), from_double<V>(5.0 * a)};
            k.mode = modes[i];
            k.ease.type = i == 2 ? ease_type::bounce : ease_type::cubic;
            vec3s.push_back(k);
        }
        fit_vec3_keys(vec3s.data() + 2, static_cast<unsigned>(ms.size()), pool);
        tracks.push_back({channel_type::vec3, interp::catmull_rom, 2, static_cast<std::uint32_t>(ms.size())});
    }

    void add(std::vector<int> ms, interp channel_mode, std::vector<interp> modes,
             extrapolation extend = extrapolation::constant) {
        const auto first = static_cast<std::uint32_t>(keys.size());
        for (std::size_t i = 0; i < ms.size(); ++i) {
            scalar_key<V> k;
            k.t = micros{ms[i]} * 1000;
            k.v = from_double<V>(std::sin(0.37 * static_cast<double>(first + i)) * 40.0);
            k.mode = i < modes.size() ? modes[i] : interp::linear;
            keys.push_back(k);
            scalar_shape<V> sh;
            sh.in_dt = -40000;
            sh.in_dv = from_double<V>(3.0);
            sh.out_dt = 60000;
            sh.out_dv = from_double<V>(-5.0);
            sh.ease.type = i % 2 == 0 ? ease_type::bounce : ease_type::elastic; // both leave cells exact
            shapes.push_back(sh);
        }
        prepare_scalar_keys(keys.data() + first, shapes.data() + first, static_cast<unsigned>(ms.size()));
        if (channel_mode != interp::bezier_n) {
            fit_scalar_keys(keys.data() + first, shapes.data() + first, static_cast<unsigned>(ms.size()), pool);
        }
        tracks.push_back({channel_type::scalar, channel_mode, first, static_cast<std::uint32_t>(ms.size()), extend});
    }

    clip_view<V> view() const { return {tracks, keys, shapes, vec3s, {}}; }
};

template <typename V>
void fast_path_agrees_with_the_general_path() {
    const fast_path_clip<V> clip;
    const auto view = clip.view();
    playing_agrees_with_fresh_cursors(view, playback_times(-100000, 1100000, 1000, 7000, 2000, 17)); // 1 kHz
    std::vector<channel_sample<V>> out(view.tracks.size());
    // At every key's time its own value, bit for bit, in playback order.
    std::vector<track_cursor> playing(view.tracks.size());
    for (micros t = 0; t <= 1000000; t += 1000) {
        sample_clip(view, t, std::span(playing), std::span(out));
        for (std::size_t c = 0; c < view.tracks.size(); ++c) {
            const track_desc& d = view.tracks[c];
            if (d.type != channel_type::scalar || d.channel_mode == interp::bezier_n) {
                continue;
            }
            for (std::uint32_t i = 0; i < d.key_count; ++i) {
                if (view.scalar_keys[d.first_key + i].t == t) {
                    ASSERT_EQ(out[c].scalar, view.scalar_keys[d.first_key + i].v) << "track " << c << " key " << i;
                }
            }
        }
    }
}

TEST(Sampler, FastPathAgreesWithTheGeneralPathDouble) { fast_path_agrees_with_the_general_path<double>(); }
TEST(Sampler, FastPathAgreesWithTheGeneralPathFloat) { fast_path_agrees_with_the_general_path<float>(); }
TEST(Sampler, FastPathAgreesWithTheGeneralPathFixed) { fast_path_agrees_with_the_general_path<q16_16>(); }

// The fixed-point clip above has fits, and cells of them left to the exact path: otherwise the
// test of the fast path says nothing of them.
TEST(Sampler, FixedClipHasFitsWithExactCells) {
    const fast_path_clip<q16_16> clip;
    // Track 1's Bézier; the last scalar track's Bézier, eases, Catmull–Rom; then the vec3 track's
    // six segments, three fits each.
    EXPECT_EQ(clip.pool.fits_used, 5u + 18u);
    int exact = 0, vec3_exact = 0;
    for (unsigned f = 0; f < clip.pool.fits_used; ++f) {
        for (const std::uint8_t c : clip.fits[f].cell_piece) {
            exact += c == scalar_fit<q16_16>::exact_cell ? 1 : 0;
            vec3_exact += f >= 5 && c == scalar_fit<q16_16>::exact_cell ? 1 : 0;
        }
    }
    EXPECT_GT(exact, vec3_exact);
    EXPECT_GT(vec3_exact, 0) << "the bounce segment leaves cells to the general path";
}

// Fitted vec3 segments (fit_vec3_keys: three component fits) against the same curves in
// double: within the tolerance the fit is certified to (scalar_fit.hpp: 1e-5 of the curve's
// extent, at least 1e-5) plus two steps, at every sample — no worse than the exact fixed-point
// path, which the fits replace — and most segments fitted: ease, Catmull–Rom and monotone,
// uneven times.
TEST(Sampler, Vec3FitsMatchTheCurvesInDouble) {
    kr::test::test_rng rng(83);
    const interp modes[] = {interp::catmull_rom, interp::monotone, interp::ease};
    const ease_type eases[] = {ease_type::sine, ease_type::cubic, ease_type::back, ease_type::expo};
    unsigned segments = 0, fitted = 0;
    long samples = 0, fitted_samples = 0;
    double worst_fit = 0; // of the bound, where the fit is taken
    for (int trial = 0; trial < 60; ++trial) {
        const interp mode = modes[trial % 3];
        const auto n = static_cast<unsigned>(2 + rng.below(7));
        std::vector<vec3_key<q16_16>> keys(n);
        std::vector<vec3_key<double>> reference(n);
        micros t = 0;
        for (unsigned i = 0; i < n; ++i) {
            vec3_key<q16_16>& k = keys[i];
            k.t = t;
            t += rng.below(2) == 0 ? static_cast<micros>(rng.uniform(10e3, 60e3))
                                   : static_cast<micros>(rng.uniform(0.2e6, 3e6));
            k.v = {from_double<q16_16>(rng.uniform(-200, 200)), from_double<q16_16>(rng.uniform(0, 1)),
                   from_double<q16_16>(rng.uniform(-1000, 1000))};
            k.mode = mode;
            k.ease.type = eases[rng.below(4)];
            reference[i] = {k.t, {to_double(k.v.x), to_double(k.v.y), to_double(k.v.z)}, mode, {}};
            reference[i].ease.type = k.ease.type;
        }
        const std::vector<vec3_key<q16_16>> exact = keys; // no fits
        std::vector<scalar_fit<q16_16>> fits(3 * n);
        std::vector<scalar_fit_piece> pieces(3 * n * scalar_fit_max_pieces);
        scalar_fit_pool<q16_16> pool{fits.data(), 3 * n, pieces.data(), static_cast<unsigned>(pieces.size())};
        ASSERT_EQ(vec3_fit_candidates(keys.data(), n), 3 * (n - 1));
        fit_vec3_keys(keys.data(), n, pool);
        for (unsigned i = 0; i + 1 < n; ++i) {
            ++segments;
            fitted += keys[i].fit.fit != nullptr ? 1u : 0u;
        }
        // The curve's extent per component, from the reference itself.
        track_cursor c0{};
        double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
        for (micros at = 0; at <= t; at += 1009) {
            const vec3<double> r = sample_vec3_track<double>(reference, mode, at, c0);
            const double v[3] = {r.x, r.y, r.z};
            for (int j = 0; j < 3; ++j) {
                lo[j] = std::min(lo[j], v[j]);
                hi[j] = std::max(hi[j], v[j]);
            }
        }
        track_cursor fast{}, slow{}, ref{};
        for (micros at = -1000; at <= t; at += 1009) {
            const vec3<q16_16> a = sample_vec3_track<q16_16>(keys, mode, at, fast);
            const vec3<q16_16> b = sample_vec3_track<q16_16>(exact, mode, at, slow); // the exact path
            const vec3<double> r = sample_vec3_track<double>(reference, mode, at, ref);
            const q16_16 got[3] = {a.x, a.y, a.z}, old[3] = {b.x, b.y, b.z};
            const double want[3] = {r.x, r.y, r.z};
            // Whether this sample takes the fit: its segment has one and no component's cell
            // there is left to the exact path — which it then takes, bit for bit.
            bool takes_fit = false;
            for (unsigned i = 0; i + 1 < n; ++i) {
                if (keys[i].t < at && at < keys[i + 1].t && keys[i].fit.fit != nullptr) {
                    const scalar_fit<q16_16>* f = keys[i].fit.fit;
                    const std::uint32_t cell = scalar_fit_ratio(f[0], static_cast<std::uint32_t>(at - keys[i].t)) >>
                                               (31 - scalar_fit<q16_16>::cell_bits);
                    takes_fit = f[0].cell_piece[cell] != scalar_fit<q16_16>::exact_cell &&
                                f[1].cell_piece[cell] != scalar_fit<q16_16>::exact_cell &&
                                f[2].cell_piece[cell] != scalar_fit<q16_16>::exact_cell;
                }
            }
            for (int j = 0; j < 3; ++j) {
                if (!takes_fit) {
                    ASSERT_EQ(got[j], old[j]) << "trial " << trial << " at " << at << " µs";
                    continue;
                }
                const double bound = 1e-5 * std::max(hi[j] - lo[j], 1.0) + 2.0 / 65536;
                const double error = std::abs(to_double(got[j]) - want[j]);
                ASSERT_LE(error, bound) << "trial " << trial << " component " << j << " at " << at << " µs";
                worst_fit = std::max(worst_fit, error / bound);
            }
            fitted_samples += takes_fit ? 1 : 0;
            ++samples;
        }
    }
    std::printf("vec3 fits: %u of %u segments fitted, %ld of %ld samples took a fit; worst error there %.2f of the "
                "bound\n",
                fitted, segments, fitted_samples, samples, worst_fit);
    EXPECT_GE(fitted * 10, segments * 9);
    // Catmull–Rom over 1:300 intervals overshoots its keys a hundredfold: cells of those curves
    // stay exact (the tolerance is of the keys' change), the rest take the fit.
    EXPECT_GE(fitted_samples * 10, samples * 7);
}

// Which tracks the fast path takes: the licence a cursor holds after a sample.
TEST(Sampler, FastPathOnlyForTracksThatCanTakeIt) {
    const fast_path_clip<double> clip;
    const auto view = clip.view();
    std::vector<track_cursor> cursors(view.tracks.size());
    std::vector<channel_sample<double>> out(view.tracks.size());
    sample_clip(view, 260000, std::span(cursors), std::span(out)); // inside a segment of every track
    const auto licensed = [&](std::size_t c) { return cursors[c].fast_offset != track_cursor::no_fast_path; };
    EXPECT_TRUE(licensed(0));  // all linear
    EXPECT_TRUE(licensed(1));  // mixed modes: licensed, the key's span decides
    EXPECT_FALSE(licensed(2)); // vec3
    EXPECT_FALSE(licensed(3)); // extrapolates linearly
    EXPECT_TRUE(licensed(4));  // one key: holds
    EXPECT_FALSE(licensed(5)); // a prefix of track 0's keys: its last key is not a prepared end
    EXPECT_FALSE(licensed(6)); // bezier_n
    EXPECT_EQ(cursors[0].fast_offset, 2 * sizeof(scalar_key<double>)); // track 0's key at 250 ms
    // The prefix track holds its own last key, not track 0's line onward.
    sample_clip(view, 300000, std::span(cursors), std::span(out));
    EXPECT_EQ(out[5].scalar, view.scalar_keys[2].v);
    EXPECT_NE(out[0].scalar, view.scalar_keys[2].v);
}

TEST(Sampler, EndsHoldTheEndKeys) {
    const mixed_clip<double> clip;
    const auto view = clip.view();
    const auto before = sample_fresh(view, -1000000);
    const auto after = sample_fresh(view, 100000000);
    EXPECT_EQ(before[0].scalar, clip.scalars[0].v);
    EXPECT_EQ(after[0].scalar, clip.scalars[7].v);
    EXPECT_EQ(before[1].scalar, clip.scalars[8].v);
    EXPECT_EQ(after[1].scalar, clip.scalars[13].v);
    EXPECT_EQ(after[2].vec, clip.vec3s[5].v);
    EXPECT_EQ(before[3].rot, clip.quats[0].q);
    EXPECT_EQ(after[3].rot, clip.quats[5].q);
}

TEST(Sampler, FindSegmentUsesTheCursorAndSeeks) {
    const micros times[] = {0, 10, 20, 30, 40};
    auto time_of = [&](std::uint32_t i) { return times[i]; };
    track_cursor c;
    EXPECT_EQ(find_segment(5, 15, c, time_of), 1u);
    EXPECT_EQ(find_segment(5, 25, c, time_of), 2u);  // next segment
    EXPECT_EQ(find_segment(5, 39, c, time_of), 3u);  // seek forward
    EXPECT_EQ(find_segment(5, 40, c, time_of), 4u);  // at the last key
    EXPECT_EQ(find_segment(5, 5, c, time_of), 0u);   // seek back
    EXPECT_EQ(find_segment(5, -5, c, time_of), 0u);  // before the first
    EXPECT_EQ(find_segment(5, 400, c, time_of), 4u); // after the last
    EXPECT_EQ(find_segment(1, 400, c, time_of), 0u); // one key
}

template <typename V>
void outputs_finite_on_random_clips() {
    using U = unit_t<V>;
    kr::test::test_rng rng(31);
    const interp modes[] = {interp::step,   interp::nearest,     interp::linear,
                            interp::bezier, interp::catmull_rom, interp::ease};
    for (int n = 0; n < 200; ++n) {
        std::vector<scalar_key<V>> keys;
        std::vector<scalar_shape<V>> shapes;
        std::vector<quat_key<U>> quats;
        micros t = static_cast<micros>(rng.uniform(0, 1e6));
        for (int k = 0; k < 12; ++k) {
            scalar_key<V> key;
            key.t = t;
            key.v = from_double<V>(rng.uniform(-30000, 30000));
            key.mode = modes[rng.next_u64() % 6];
            scalar_shape<V> sh;
            sh.in_dt = -static_cast<micros>(rng.uniform(0, 5e6));
            sh.in_dv = from_double<V>(rng.uniform(-30000, 30000));
            sh.out_dt = static_cast<micros>(rng.uniform(0, 5e6));
            sh.out_dv = from_double<V>(rng.uniform(-30000, 30000));
            sh.ease.type = static_cast<ease_type>(rng.next_u64() % 10);
            sh.ease.mode = static_cast<ease_mode>(rng.next_u64() % 3);
            keys.push_back(key);
            shapes.push_back(sh);
            quat_key<U> q;
            q.t = t;
            q.q = normalized(quat<U>{from_double<U>(rng.uniform(-1, 1)), from_double<U>(rng.uniform(-1, 1)),
                                     from_double<U>(rng.uniform(-1, 1)), from_double<U>(rng.uniform(-1, 1))});
            q.mode = rng.next_u64() % 2 ? interp::catmull_rom : interp::slerp;
            quats.push_back(q);
            t += 1 + static_cast<micros>(rng.uniform(0, 1) * rng.uniform(0, 1) * 3e6); // 1 µs … 3 s
        }
        prepare_scalar_keys(keys.data(), shapes.data(), static_cast<unsigned>(keys.size()));
        prepare_quat_keys(quats.data(), static_cast<unsigned>(quats.size()));
        track_cursor c1, c2;
        for (int i = 0; i < 300; ++i) {
            const micros at = static_cast<micros>(rng.uniform(-1e6, static_cast<double>(t) + 1e6));
            const double v = to_double(sample_scalar_track<V>(keys, shapes, interp::linear, at, c1));
            ASSERT_TRUE(std::isfinite(v)) << "case " << n << " at " << at;
            const quat<U> q = sample_quat_track<U>(quats, at, c2);
            const double nq = to_double(norm(q));
            ASSERT_TRUE(std::isfinite(nq));
            ASSERT_NEAR(nq, 1.0, 1e-3);
        }
    }
}

TEST(Sampler, FiniteOnRandomFiniteInputDouble) { outputs_finite_on_random_clips<double>(); }
TEST(Sampler, FiniteOnRandomFiniteInputFloat) { outputs_finite_on_random_clips<float>(); }
TEST(Sampler, FiniteOnRandomFiniteInputFixed) { outputs_finite_on_random_clips<q16_16>(); }

template <typename V>
long allocations_for_a_million_samples() {
    const mixed_clip<V> clip;
    const auto view = clip.view();
    track_cursor cursors[mixed_clip<V>::track_count];
    channel_sample<V> out[mixed_clip<V>::track_count];
    double checksum = 0;
    const long before = kr::test::allocations();
    for (int i = 0; i < 1000000; ++i) {
        // Forward at 1 kHz with a seek every 1000 samples.
        const micros t = (i % 1000 == 999) ? (i * 7919LL) % 4500000 : (i * 1000LL) % 4500000;
        sample_clip(view, t, std::span<track_cursor>(cursors), std::span<channel_sample<V>>(out));
        checksum += to_double(out[0].scalar);
    }
    const long count = kr::test::allocations() - before;
    EXPECT_TRUE(std::isfinite(checksum));
    return count;
}

TEST(Sampler, NoHeapUseOverAMillionSamples) {
    // The counter itself works: a vector allocates.
    const long probe = kr::test::allocations();
    {
        std::vector<int> v(10);
        (void)v;
    }
    ASSERT_GT(kr::test::allocations(), probe);
    EXPECT_EQ(allocations_for_a_million_samples<double>(), 0);
    EXPECT_EQ(allocations_for_a_million_samples<float>(), 0);
    EXPECT_EQ(allocations_for_a_million_samples<q16_16>(), 0);
}

} // namespace
