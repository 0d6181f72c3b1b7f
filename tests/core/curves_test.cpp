// Curve accuracy against the independent long double references (curve_reference.hpp) and,
// for SLERP, against Eigen and GLM. Bounds (of the channel's value range): double 1e-12,
// float 1e-6, fixed 2e-5; rotations in fixed within 1e-4 rad. Key values exact at key times.
#include <gtest/gtest.h>

#define GLM_ENABLE_EXPERIMENTAL
#include <Eigen/Geometry>
#include <glm/gtc/quaternion.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "curve_reference.hpp"
#include "kr/core/curves/bezier.hpp"
#include "kr/core/curves/slerp.hpp"
#include "kr/core/tracks/clip.hpp"
#include "support/test_rng.hpp"

namespace {
using namespace kr::core;
namespace ref = kr::test::reference;
using kr::test::test_rng;

template <typename V>
constexpr double range_tolerance() {
    if constexpr (is_fixed_v<V>) {
        return 2e-5;
    } else if constexpr (sizeof(V) == sizeof(float)) {
        return 1e-6;
    } else {
        return 1e-12;
    }
}

micros us(double seconds) { return micros_from_seconds(seconds); }

struct key_spec {
    double t, v;
    interp mode = interp::linear;
    double in_dt = 0, in_dv = 0, out_dt = 0, out_dv = 0;
    ease_type ease = ease_type::sine;
    ease_mode mode_e = ease_mode::in_out;
    double back = 1.70158, amplitude = 1, period = 0.3;
    elastic_style style = elastic_style::penner;
};

// Keys and their parallel shapes, as a track stores them.
template <typename V>
struct scalar_track_data {
    std::vector<scalar_key<V>> keys;
    std::vector<scalar_shape<V>> shapes;
    std::vector<bezier_inverse_table<unit_t<V>>> tables; ///< the Bézier segments' (they point here)
    std::vector<scalar_fit<V>> fits;                     ///< fixed point's fitted segments' (likewise)
    std::vector<scalar_fit_piece> pieces;
    unsigned fitted = 0;
    const scalar_key<V>& operator[](std::size_t i) const { return keys[i]; }
    const scalar_key<V>& front() const { return keys.front(); }
    const scalar_key<V>& back() const { return keys.back(); }
};

bool g_fit_segments = true;
unsigned g_fitted_segments = 0, g_candidate_segments = 0;

template <typename V>
scalar_track_data<V> make_keys(const std::vector<key_spec>& specs) {
    using U = unit_t<V>;
    scalar_track_data<V> d;
    for (const auto& s : specs) {
        scalar_key<V> k;
        k.t = us(s.t);
        k.v = from_double<V>(s.v);
        k.mode = s.mode;
        scalar_shape<V> sh;
        sh.in_dt = us(s.in_dt);
        sh.in_dv = from_double<V>(s.in_dv);
        sh.out_dt = us(s.out_dt);
        sh.out_dv = from_double<V>(s.out_dv);
        sh.ease = make_ease_spec<U>(s.ease, s.mode_e, s.back, s.amplitude, s.period, s.style);
        d.keys.push_back(k);
        d.shapes.push_back(sh);
    }
    const auto n = static_cast<unsigned>(d.keys.size());
    g_candidate_segments += scalar_fit_candidates(d.keys.data(), n);
    d.tables.resize(segment_count(d.keys.data(), n, interp::bezier));
    prepare_scalar_keys(d.keys.data(), d.shapes.data(), n, d.tables.data(), static_cast<unsigned>(d.tables.size()));
    if (g_fit_segments) {
        d.fits.resize(n);
        d.pieces.resize(n * scalar_fit_max_pieces);
        scalar_fit_pool<V> pool{d.fits.data(), n, d.pieces.data(), n * scalar_fit_max_pieces};
        fit_scalar_keys(d.keys.data(), d.shapes.data(), n, pool);
        d.fitted = pool.fits_used;
        g_fitted_segments += pool.fits_used;
    }
    return d;
}

// Fixed point runs every accuracy test twice: with its segments fitted (scalar_fit.hpp), as
// the sampler on a microcontroller has them, and without (the exact path, which also samples
// the cells a fit leaves). The fitted runs must have fitted most of their segments.
template <typename V, typename Test>
void with_and_without_fits(Test test, double fitted_at_least) {
    if constexpr (scalar_fit_traits<V>::enabled) {
        {
            SCOPED_TRACE("fitted");
            g_fit_segments = true;
            g_fitted_segments = 0;
            g_candidate_segments = 0;
            test();
            EXPECT_GE(static_cast<double>(g_fitted_segments), fitted_at_least * g_candidate_segments)
                << g_fitted_segments << " of " << g_candidate_segments << " segments fitted";
        }
        SCOPED_TRACE("exact");
        g_fit_segments = false;
        test();
        g_fit_segments = true;
    } else {
        test();
    }
}

template <typename V>
double sample_at(const scalar_track_data<V>& d, micros t, interp channel = interp::linear) {
    track_cursor cursor;
    return to_double(sample_scalar_track<V>(d.keys, d.shapes, channel, t, cursor));
}

// ---- Bézier time curves ----------------------------------------------------------------

// Where both handles reach the full segment, x(u) has a flat point and the curve a vertical
// tangent in time: there the value is defined only as well as the time is, for keyrig and for
// the long-double reference alike. Such a value passes when it lies between the reference's at
// t ± dt (dt: the number type's precision in time), within the tolerance.
template <typename F>
::testing::AssertionResult near_in_time(double got, F reference, ref::real t, ref::real dt, double tolerance) {
    const double at = static_cast<double>(reference(t));
    if (std::abs(got - at) <= tolerance) {
        return ::testing::AssertionSuccess();
    }
    const double a = static_cast<double>(reference(t - dt)), b = static_cast<double>(reference(t + dt));
    if (got >= std::min(a, b) - tolerance && got <= std::max(a, b) + tolerance) {
        return ::testing::AssertionSuccess();
    }
    return ::testing::AssertionFailure() << "got " << got << ", the reference says " << at << " (" << a << " … " << b
                                         << " within ±" << static_cast<double>(dt) << " s), tolerance " << tolerance;
}

template <typename V>
ref::real time_precision() {
    return std::is_same_v<V, double> ? 1e-12L : (std::is_same_v<V, float> ? 1e-6L : 1e-5L);
}

template <typename V>
void bezier_matches_reference() {
    test_rng rng(101);
    for (int n = 0; n < 300; ++n) {
        const double t0 = rng.uniform(0, 5), len = rng.uniform(0.05, 3);
        const double v0 = rng.uniform(-50, 50), v1 = rng.uniform(-50, 50);
        // Handles up to 1.2 × the segment each: many overreach and get shortened.
        const double out_dt = rng.uniform(0, 1.2) * len, in_dt = -rng.uniform(0, 1.2) * len;
        const double out_dv = rng.uniform(-40, 40), in_dv = rng.uniform(-40, 40);
        key_spec a{t0, v0, interp::bezier, 0, 0, out_dt, out_dv};
        key_spec b{t0 + len, v1, interp::bezier, in_dt, in_dv, 0, 0};
        const auto keys = make_keys<V>({a, b});
        // Reference on the keys exactly as stored (times in µs, handles in µs).
        const ref::point k0{ref::real(keys[0].t) / 1e6L, v0}, k1{ref::real(keys[1].t) / 1e6L, v1};
        const ref::point out{ref::real(keys.shapes[0].out_dt) / 1e6L, out_dv},
            in{ref::real(keys.shapes[1].in_dt) / 1e6L, in_dv};
        const double range = std::max({v0, v1, v0 + out_dv, v1 + in_dv}) - std::min({v0, v1, v0 + out_dv, v1 + in_dv});
        for (int i = 0; i <= 50; ++i) {
            const micros t = keys[0].t + (keys[1].t - keys[0].t) * i / 50;
            const auto reference = [&](ref::real ts) { return ref::bezier(k0, out, k1, in, ts); };
            ASSERT_TRUE(near_in_time(sample_at(keys, t), reference, ref::real(t) / 1e6L, time_precision<V>() * len,
                                     range_tolerance<V>() * std::max(range, 1.0) + 1e-9))
                << "case " << n << " at step " << i;
        }
    }
}

TEST(Bezier, DoubleMatchesReference) { bezier_matches_reference<double>(); }
TEST(Bezier, FloatMatchesReference) { bezier_matches_reference<float>(); }
TEST(Bezier, FixedMatchesReference) { with_and_without_fits<q16_16>(bezier_matches_reference<q16_16>, 0.9); }

// The solver on its own: u with x(u) = s, judged by x(u) in long double from the Bernstein form
// (not the power form or the tables the solver uses). Random normalised curves — handles from
// none to the full segment, both ends flat (x′ = 0) among them — at dense random s, so every
// piece of the prepared inverse, certified or checked, is hit many times; and the same curves
// without a table (the careful solver alone, as past the loader's table budget).
template <typename V>
void solver_finds_the_root(bool with_table) {
    using U = unit_t<V>;
    const auto wide = [](U v) { return static_cast<long double>(scalar_traits<U>::to_double(v)); };
    // Fixed point: 12 LSB of Q3.29 (the solve stops within 8 of its own x, computed with a few
    // LSB of rounding).
    const long double tolerance =
        is_fixed_v<U> ? 12.0L / (1 << 29) : (sizeof(U) == sizeof(float) ? 5e-7L : 2e-14L);
    test_rng rng(303);
    const double corners[] = {0.0, 1.0};
    for (int n = 0; n < 240; ++n) {
        double x1 = rng.uniform(0, 1), x2 = rng.uniform(0, 1);
        if (n < 4) {
            x1 = corners[n % 2], x2 = corners[n / 2];
        } else if (n < 12) {
            (n % 2 ? x1 : x2) = corners[(n / 2) % 2]; // one end flat or one handle at full length
        }
        const micros span = 1000000;
        auto seg = make_bezier_segment<V>(0, V(0), us(x1), V(0), span, V(1), us(x2) - span, V(0));
        bezier_inverse_table<U> table;
        if (with_table) {
            attach_bezier_inverse(seg, table);
        }
        const long double lx1 = wide(seg.x1), lx2 = wide(seg.x2);
        for (int i = 0; i < 4000; ++i) {
            const U s = scalar_traits<U>::from_double(rng.uniform(0, 1));
            const long double u = wide(solve_bezier_u(seg, s));
            const long double x = 3 * (1 - u) * (1 - u) * u * lx1 + 3 * (1 - u) * u * u * lx2 + u * u * u;
            ASSERT_LE(std::fabs(static_cast<double>(x - wide(s))), static_cast<double>(tolerance))
                << "x1 " << x1 << " x2 " << x2 << " s " << static_cast<double>(wide(s)) << " u " << static_cast<double>(u);
        }
    }
}

template <typename V>
void solver_finds_the_root() {
    for (const bool with_table : {true, false}) {
        SCOPED_TRACE(with_table ? "with an inverse table" : "without a table");
        solver_finds_the_root<V>(with_table);
    }
}

TEST(Bezier, DoubleSolverFindsTheRootEverywhere) { solver_finds_the_root<double>(); }
TEST(Bezier, FloatSolverFindsTheRootEverywhere) { solver_finds_the_root<float>(); }
TEST(Bezier, FixedSolverFindsTheRootEverywhere) { solver_finds_the_root<q16_16>(); }

template <typename V>
void css_cases() {
    // CSS cubic-bezier(x1, y1, x2, y2), including y outside the unit square.
    const double cases[][4] = {{0, 0, 1.0 / 3, 1},    {1, 0, 0, 1},         {0, 0, 1, 0.5},
                               {0.42, 0, 0.58, 1},    {0.25, 0.1, 0.25, 1}, {0.5, -0.6, 0.5, 1.6},
                               {0.1, 1.5, 0.9, -0.5}, {0, 0, 0, 0},         {1, 1, 1, 1}};
    for (const auto& c : cases) {
        key_spec a{0, 0, interp::bezier, 0, 0, c[0], c[1]};
        key_spec b{1, 1, interp::bezier, c[2] - 1, c[3] - 1, 0, 0};
        const auto keys = make_keys<V>({a, b});
        // The handles' times as stored (rounded to 1 µs), as in every other reference here.
        const ref::real x1 = ref::real(keys.shapes[0].out_dt) / 1e6L, x2 = 1 + ref::real(keys.shapes[1].in_dt) / 1e6L;
        for (int i = 0; i <= 200; ++i) {
            const micros t = 1000000LL * i / 200;
            const auto reference = [&](ref::real ts) { return ref::css_bezier(x1, c[1], x2, c[3], ts); };
            const double got = sample_at(keys, t);
            ASSERT_TRUE(std::isfinite(got));
            ASSERT_TRUE(
                near_in_time(got, reference, ref::real(t) / 1e6L, time_precision<V>(), range_tolerance<V>() * 2))
                << "cubic-bezier(" << c[0] << ", " << c[1] << ", " << c[2] << ", " << c[3] << ") at " << t;
        }
    }
}

TEST(Bezier, CssCasesDouble) { css_cases<double>(); }
TEST(Bezier, CssCasesFloat) { css_cases<float>(); }
TEST(Bezier, CssCasesFixed) { with_and_without_fits<q16_16>(css_cases<q16_16>, 0.6); }

// ---- Catmull-Rom --------------------------------------------------------------------------

template <typename V>
void catmull_rom_matches_hermite_reference() {
    test_rng rng(202);
    for (int n = 0; n < 100; ++n) {
        std::vector<key_spec> specs;
        double t = rng.uniform(0, 1);
        const int count = 2 + static_cast<int>(rng.next_u64() % 7);
        for (int k = 0; k < count; ++k) {
            specs.push_back({t, rng.uniform(-50, 50), interp::catmull_rom});
            t += rng.uniform(0.01, 2); // very irregular spacing
        }
        const auto keys = make_keys<V>(specs);
        // Reference points exactly as stored, with the phantom keys mirrored in time and value.
        std::vector<ref::point> p;
        for (const auto& s : specs) {
            p.push_back({ref::real(us(s.t)) / 1e6L, s.v});
        }
        const ref::point before{2 * p[0].t - p[1].t, 2 * p[0].v - p[1].v};
        const ref::point after{2 * p.back().t - p[p.size() - 2].t, 2 * p.back().v - p[p.size() - 2].v};
        double lo = 1e9, hi = -1e9;
        for (const auto& s : specs) {
            lo = std::min(lo, s.v), hi = std::max(hi, s.v);
        }
        for (std::size_t seg = 0; seg + 1 < p.size(); ++seg) {
            const ref::point p0 = seg == 0 ? before : p[seg - 1];
            const ref::point p3 = seg + 2 < p.size() ? p[seg + 2] : after;
            for (int i = 0; i <= 20; ++i) {
                const micros tt = keys[seg].t + (keys[seg + 1].t - keys[seg].t) * i / 20;
                const double expected =
                    static_cast<double>(ref::catmull_rom(p0, p[seg], p[seg + 1], p3, ref::real(tt) / 1e6L));
                ASSERT_NEAR(sample_at(keys, tt), expected, range_tolerance<V>() * std::max(hi - lo, 1.0) * 4)
                    << "case " << n << " segment " << seg << " step " << i;
            }
        }
    }
}

TEST(CatmullRom, DoubleMatchesHermiteReference) { catmull_rom_matches_hermite_reference<double>(); }
TEST(CatmullRom, FloatMatchesHermiteReference) { catmull_rom_matches_hermite_reference<float>(); }
TEST(CatmullRom, FixedMatchesHermiteReference) {
    with_and_without_fits<q16_16>(catmull_rom_matches_hermite_reference<q16_16>, 0.99);
}

TEST(CatmullRom, TwoKeysGiveTheStraightLine) {
    const auto keys = make_keys<double>({{0, 1, interp::catmull_rom}, {2, 5, interp::catmull_rom}});
    for (int i = 0; i <= 10; ++i) {
        EXPECT_NEAR(sample_at(keys, 200000LL * i), 1 + 4 * (i / 10.0), 1e-12);
    }
}

// ---- bezier_n -------------------------------------------------------------------------------

template <typename V>
void bezier_n_matches_bernstein() {
    test_rng rng(303);
    for (int count : {2, 3, 5, 8, 16, 32, 64}) {
        std::vector<key_spec> specs;
        std::vector<ref::real> points;
        for (int k = 0; k < count; ++k) {
            const double v = rng.uniform(-50, 50);
            specs.push_back({0.1 * k + 0.5, v});
            points.push_back(v);
        }
        auto data = make_keys<V>(specs);
        if constexpr (scalar_fit_traits<V>::enabled) {
            // Fitted segment by segment where fits are on (fit_bezier_n_keys), as the loader does.
            const auto n = static_cast<unsigned>(data.keys.size());
            g_candidate_segments += n - 1;
            if (g_fit_segments) {
                data.fits.assign(n, {});
                data.pieces.assign(n * scalar_fit_max_pieces, {});
                scalar_fit_pool<V> pool{data.fits.data(), n, data.pieces.data(), n * scalar_fit_max_pieces};
                fit_bezier_n_keys(data.keys.data(), n, pool);
                g_fitted_segments += pool.fits_used;
            }
        }
        const auto& keys = data;
        for (int i = 0; i <= 100; ++i) {
            const micros t = keys.front().t + (keys.back().t - keys.front().t) * i / 100;
            const ref::real s = ref::real(t - keys.front().t) / ref::real(keys.back().t - keys.front().t);
            ASSERT_NEAR(sample_at(keys, t, interp::bezier_n), static_cast<double>(ref::bezier_n(points, s)),
                        range_tolerance<V>() * 100 + 1e-9)
                << count << " control points, step " << i;
        }
    }
}

TEST(BezierN, DoubleMatchesBernsteinSum) { bezier_n_matches_bernstein<double>(); }
TEST(BezierN, FloatMatchesBernsteinSum) { bezier_n_matches_bernstein<float>(); }
TEST(BezierN, FixedMatchesBernsteinSum) { with_and_without_fits<q16_16>(bezier_n_matches_bernstein<q16_16>, 0.9); }

// ---- easing ----------------------------------------------------------------------------------

template <typename V>
void easing_matches_penner() {
    const ease_type types[] = {ease_type::sine,   ease_type::quad,   ease_type::cubic, ease_type::quart,
                               ease_type::quint,  ease_type::expo,   ease_type::circ,  ease_type::back,
                               ease_type::bounce, ease_type::elastic};
    const ease_mode modes[] = {ease_mode::in, ease_mode::out, ease_mode::in_out};
    // The usual ranges, then what Blender also allows: overshoots beyond 3 and negative,
    // amplitudes many times the change, negative and long periods (fixed point scales them).
    const double params[][3] = {{1.70158, 1, 0.3}, {2.5, 1.4, 0.45},  {0.5, 0.5, 0.15},
                                {5.0, 12.0, -0.4}, {-2.5, 40.0, 7.0}, {40.0, 0.5, -5.0}};
    for (int ti = 0; ti < 10; ++ti) {
        for (int mi = 0; mi < 3; ++mi) {
            for (const auto& p : params) {
                key_spec a{1, -20, interp::ease};
                a.ease = types[ti], a.mode_e = modes[mi], a.back = p[0], a.amplitude = p[1], a.period = p[2];
                const auto keys = make_keys<V>({a, {3, 40}});
                for (int i = 0; i <= 400; ++i) {
                    const micros t = us(1) + us(2) * i / 400;
                    const ref::real s = ref::real(t - us(1)) / ref::real(us(2));
                    const ref::real f = ref::ease_progress(static_cast<ref::ease>(ti), mi, s, p[0], p[1], p[2]);
                    const double expected = static_cast<double>(-20 + 60 * f);
                    // The bound is of the curve's own reach: the change times its largest progress.
                    const double reach = std::max({1.0, p[1], std::abs(p[0]) * 1.525 * 4 / 27});
                    ASSERT_NEAR(sample_at(keys, t), expected, range_tolerance<V>() * 60 * reach)
                        << "type " << ti << " mode " << mi << " back " << p[0] << " step " << i;
                }
            }
        }
    }
}

TEST(Easing, DoubleMatchesPenner) { easing_matches_penner<double>(); }
TEST(Easing, FloatMatchesPenner) { easing_matches_penner<float>(); }
TEST(Easing, FixedMatchesPenner) { with_and_without_fits<q16_16>(easing_matches_penner<q16_16>, 0.8); }

// Blender's own elastic (style "blender"), against its C code transcribed in long double
// (curve_reference.hpp): amplitudes below the change (blended), at it and many times it, on
// rising and falling segments; periods short, long and negative.
template <typename V>
void blender_elastic_matches_blender() {
    const double amplitudes[] = {0, 0.5, 1, 2, 12, 40};
    const double periods[] = {0.3, -0.4, 0.05, 5, -20, 0.004};
    const double changes[] = {60, -45, 0}; // 0: the swing about a held key (style blender_swing)
    for (const double change : changes) {
        for (int mode = 0; mode < 3; ++mode) {
            for (const double a : amplitudes) {
                for (const double p : periods) {
                    key_spec k0{1, -20, interp::ease};
                    k0.ease = ease_type::elastic, k0.mode_e = static_cast<ease_mode>(mode);
                    // Blender's units: a segment of 50 frames, the amplitude and period absolute.
                    // Without change, the amplitude is the swing in value units (here a × 7).
                    const double swing = a * 7;
                    k0.amplitude = change == 0 ? swing : a, k0.period = p;
                    k0.style = change == 0 ? elastic_style::blender_swing : elastic_style::blender;
                    const auto keys = make_keys<V>({k0, {3, -20 + change}});
                    constexpr ref::real frames = 50;
                    // The bound is of the curve's reach, and for short periods of its rate: an
                    // error in the phase moves the value by the rate times it. float's phase is
                    // off by its rounding (6e-8) of the period times the angle, up to 2π/|p|.
                    const double short_period = std::is_same_v<V, float> ? 0.4 : 0.01;
                    const double reach = std::max(1.0, a) * std::max(1.0, short_period / std::abs(p));
                    for (int i = 0; i <= 400; ++i) {
                        const micros t = us(1) + us(2) * i / 400;
                        const ref::real time = ref::real(t - us(1)) / ref::real(us(2)) * frames;
                        const double expected = static_cast<double>(ref::blender_elastic(
                            mode, time, -20, change, frames, change == 0 ? swing : a * std::abs(change), p * frames));
                        ASSERT_NEAR(sample_at(keys, t), expected, range_tolerance<V>() * 60 * reach)
                            << "mode " << mode << " change " << change << " amplitude " << a << " period " << p
                            << " step " << i;
                    }
                }
            }
        }
    }
}

TEST(Easing, BlenderElasticDoubleMatchesBlender) { blender_elastic_matches_blender<double>(); }
TEST(Easing, BlenderElasticFloatMatchesBlender) { blender_elastic_matches_blender<float>(); }
TEST(Easing, BlenderElasticFixedMatchesBlender) {
    with_and_without_fits<q16_16>(blender_elastic_matches_blender<q16_16>, 0.5);
}

// ---- step, nearest, linear, holds, exact keys ------------------------------------------------------

TEST(Segments, StepNearestLinearAndEndHolds) {
    const auto keys =
        make_keys<double>({{1, 10, interp::step}, {2, 20, interp::nearest}, {3, 30, interp::linear}, {5, 50}});
    EXPECT_EQ(sample_at(keys, us(0)), 10);    // before the first key: hold
    EXPECT_EQ(sample_at(keys, us(1.99)), 10); // step holds
    EXPECT_EQ(sample_at(keys, us(2.49)), 20); // nearest: earlier half
    EXPECT_EQ(sample_at(keys, us(2.5)), 30);  // exact midpoint: the later key
    EXPECT_NEAR(sample_at(keys, us(4)), 40, 1e-12);
    EXPECT_EQ(sample_at(keys, us(9)), 50); // after the last key: hold
}

template <typename V>
void exact_at_keys() {
    test_rng rng(404);
    const interp modes[] = {interp::step,   interp::nearest,     interp::linear,
                            interp::bezier, interp::catmull_rom, interp::ease};
    std::vector<key_spec> specs;
    double t = 0;
    for (int k = 0; k < 40; ++k) {
        key_spec s{t,
                   rng.uniform(-1000, 1000),
                   modes[k % 6],
                   -rng.uniform(0, 0.2),
                   rng.uniform(-50, 50),
                   rng.uniform(0, 0.2),
                   rng.uniform(-50, 50)};
        s.ease = ease_type::elastic;
        specs.push_back(s);
        t += rng.uniform(0.001, 1);
    }
    const auto d = make_keys<V>(specs);
    track_cursor cursor;
    for (const auto& k : d.keys) {
        EXPECT_EQ(sample_scalar_track<V>(d.keys, d.shapes, interp::linear, k.t, cursor), k.v);
    }
}

TEST(Segments, KeyValuesExactAtKeyTimesDouble) { exact_at_keys<double>(); }
TEST(Segments, KeyValuesExactAtKeyTimesFloat) { exact_at_keys<float>(); }
TEST(Segments, KeyValuesExactAtKeyTimesFixed) { with_and_without_fits<q16_16>(exact_at_keys<q16_16>, 0.5); }

// ---- rotations -----------------------------------------------------------------------------------

quat<double> random_unit(test_rng& rng) {
    return normalized(quat<double>{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)});
}

ref::lquat to_l(quat<double> q) { return {q.w, q.x, q.y, q.z}; }
template <typename U>
ref::lquat to_l(quat<U> q) {
    return {to_double(q.w), to_double(q.x), to_double(q.y), to_double(q.z)};
}

TEST(Slerp, MatchesEigenAndGlm) {
    test_rng rng(505);
    for (int n = 0; n < 3000; ++n) {
        const quat<double> a = random_unit(rng);
        quat<double> b = random_unit(rng);
        if (n % 10 == 0) {
            b = normalized(a + quat<double>{1e-7, -2e-7, 1e-7, 3e-7}); // tiny angle
        }
        const double s = rng.uniform(0, 1);
        const quat<double> ours = slerp(a, b, s);
        const Eigen::Quaterniond e =
            Eigen::Quaterniond(a.w, a.x, a.y, a.z).slerp(s, Eigen::Quaterniond(b.w, b.x, b.y, b.z));
        EXPECT_NEAR(std::abs(ours.w * e.w() + ours.x * e.x() + ours.y * e.y() + ours.z * e.z()), 1.0, 1e-13);
        EXPECT_LE(static_cast<double>(ref::angle_between(to_l(ours), {e.w(), e.x(), e.y(), e.z()})), 1e-7);
        const glm::dquat g = glm::slerp(glm::dquat(a.w, a.x, a.y, a.z), glm::dquat(b.w, b.x, b.y, b.z), s);
        EXPECT_LE(static_cast<double>(ref::angle_between(to_l(ours), {g.w, g.x, g.y, g.z})), 1e-7);
        EXPECT_LE(static_cast<double>(ref::angle_between(to_l(ours), ref::slerp(to_l(a), to_l(b), s))), 1e-12);
        // Float and fixed within their bounds of the long double reference.
        const auto qf = slerp(quat<float>{float(a.w), float(a.x), float(a.y), float(a.z)},
                              quat<float>{float(b.w), float(b.x), float(b.y), float(b.z)}, float(s));
        EXPECT_LE(static_cast<double>(ref::angle_between(to_l(qf), ref::slerp(to_l(a), to_l(b), s))), 1e-6);
        auto fx = [](double v) { return q3_29::from_double(v); };
        const auto q29 = slerp(quat<q3_29>{fx(a.w), fx(a.x), fx(a.y), fx(a.z)},
                               quat<q3_29>{fx(b.w), fx(b.x), fx(b.y), fx(b.z)}, fx(s));
        EXPECT_LE(static_cast<double>(ref::angle_between(to_l(q29), ref::slerp(to_l(a), to_l(b), s))), 1e-4);
    }
}

TEST(Slerp, TakesTheShortestPath) {
    // b and −b are the same rotation; the halfway point must be the same (the short arc).
    const quat<double> a = quat<double>::identity();
    const quat<double> b = normalized(quat<double>{0.2, 0, 0, 0.98});
    const quat<double> h1 = slerp(a, b, 0.5), h2 = slerp(a, -b, 0.5);
    EXPECT_NEAR(std::abs(dot(h1, h2)), 1.0, 1e-15);
    const Eigen::Quaterniond e =
        Eigen::Quaterniond::Identity().slerp(0.5, Eigen::Quaterniond(-0.2, 0, 0, -0.98).normalized());
    EXPECT_NEAR(std::abs(h2.w * e.w() + h2.z * e.z()), 1.0, 1e-15);
}

// Fixed-point slerp segments are fitted (prepare_quat_keys, quat_fit.hpp): sampled between the
// points each fit was certified at, within the fixed-point bound (1e-4 rad) of Eigen's slerp,
// for turns up to 170° between keys and spans from 20 ms to 5 s; and nearly all fitted.
TEST(Slerp, FixedFitsMatchEigen) {
    test_rng rng(717);
    int segments = 0, fitted = 0;
    for (int n = 0; n < 200; ++n) {
        const quat<double> a = random_unit(rng);
        const double angle = rng.uniform(0, 2.967); // up to 170°
        vec3<double> axis{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
        axis = axis * (1 / std::sqrt(axis.x * axis.x + axis.y * axis.y + axis.z * axis.z));
        quat<double> b = normalized(a * quat<double>{std::cos(angle / 2), std::sin(angle / 2) * axis.x,
                                                     std::sin(angle / 2) * axis.y, std::sin(angle / 2) * axis.z});
        if (n % 2 == 1) {
            b = -b; // the same rotation: the short arc either way
        }
        auto fx = [](double v) { return q3_29::from_double(v); };
        std::vector<quat_key<q3_29>> keys(2);
        keys[0].t = 0;
        keys[1].t = static_cast<micros>(rng.uniform(20e3, 5e6));
        keys[0].q = normalized(quat<q3_29>{fx(a.w), fx(a.x), fx(a.y), fx(a.z)});
        keys[1].q = normalized(quat<q3_29>{fx(b.w), fx(b.x), fx(b.y), fx(b.z)});
        keys[0].mode = keys[1].mode = interp::slerp;
        std::vector<quat_fit<q3_29>> fits(1);
        const unsigned used = prepare_quat_keys(keys.data(), 2, fits.data(), 1);
        EXPECT_EQ(used, keys[0].fit != nullptr ? 1u : 0u);
        ++segments;
        fitted += keys[0].fit != nullptr ? 1 : 0;
        const Eigen::Quaterniond ea(to_double(keys[0].q.w), to_double(keys[0].q.x), to_double(keys[0].q.y),
                                    to_double(keys[0].q.z));
        const Eigen::Quaterniond eb(to_double(keys[1].q.w), to_double(keys[1].q.x), to_double(keys[1].q.y),
                                    to_double(keys[1].q.z));
        for (int i = 1; i < 157; ++i) { // 157: prime, so never on the certification grid
            const micros tt = keys[1].t * i / 157;
            const Eigen::Quaterniond e = ea.slerp(static_cast<double>(tt) / static_cast<double>(keys[1].t), eb);
            track_cursor cursor;
            const quat<q3_29> got = sample_quat_track<q3_29>(keys, tt, cursor);
            ASSERT_LE(static_cast<double>(ref::angle_between(to_l(got), {e.w(), e.x(), e.y(), e.z()})), 1e-4)
                << "case " << n << " step " << i << " fitted " << (keys[0].fit != nullptr);
        }
    }
    EXPECT_GE(fitted, segments * 95 / 100) << fitted << " of " << segments << " slerp segments fitted";
    std::printf("slerp fits: %d of %d segments certified\n", fitted, segments);
}

// A Catmull–Rom rotation key at t seconds, q in U (normalised there).
template <typename U>
quat_key<U> catmull_rom_key(double t, quat<double> q) {
    quat_key<U> key;
    key.t = us(t);
    key.q = normalized(quat<U>{from_double<U>(q.w), from_double<U>(q.x), from_double<U>(q.y), from_double<U>(q.z)});
    key.mode = interp::catmull_rom;
    return key;
}

// The long-double pyramid of segment seg at time t (s), with the sampler's phantom end keys.
ref::lquat reference_pyramid(const std::vector<ref::lquat>& lq, const std::vector<ref::real>& lt, std::size_t seg,
                             ref::real t) {
    const std::size_t n_keys = lq.size();
    const ref::lquat q0 = seg > 0 ? lq[seg - 1] : ref::slerp(lq[1], lq[0], 2);
    const ref::real t0 = seg > 0 ? lt[seg - 1] : 2 * lt[0] - lt[1];
    const ref::lquat q3 = seg + 2 < n_keys ? lq[seg + 2] : ref::slerp(lq[n_keys - 2], lq[n_keys - 1], 2);
    const ref::real t3 = seg + 2 < n_keys ? lt[seg + 2] : 2 * lt[n_keys - 1] - lt[n_keys - 2];
    return ref::quat_catmull_rom(q0, lq[seg], lq[seg + 1], q3, t0, lt[seg], lt[seg + 1], t3, t);
}

template <typename U>
void quat_catmull_rom_matches_reference(double tolerance_rad) {
    test_rng rng(606);
    for (int n = 0; n < 100; ++n) {
        std::vector<quat_key<U>> keys;
        std::vector<ref::lquat> lq;
        std::vector<ref::real> lt;
        double t = 0;
        const int count = 2 + static_cast<int>(rng.next_u64() % 5);
        for (int k = 0; k < count; ++k) {
            const quat<double> q = random_unit(rng);
            const quat_key<U> key = catmull_rom_key<U>(t, q);
            keys.push_back(key);
            lq.push_back(to_l(q));
            lt.push_back(ref::real(key.t) / 1e6L);
            t += rng.uniform(0.2, 2);
        }
        // Odd cases without fits: the pyramid alone, as past the loader's fit budget.
        std::vector<quat_fit<U>> fits(n % 2 ? 0 : keys.size());
        prepare_quat_keys(keys.data(), static_cast<unsigned>(keys.size()), fits.data(),
                          static_cast<unsigned>(fits.size()));
        const auto n_keys = lq.size();
        for (std::size_t seg = 0; seg + 1 < n_keys; ++seg) {
            for (int i = 1; i < 20; ++i) {
                const micros tt = keys[seg].t + (keys[seg + 1].t - keys[seg].t) * i / 20;
                const ref::lquat expected = reference_pyramid(lq, lt, seg, ref::real(tt) / 1e6L);
                track_cursor cursor;
                const quat<U> got = sample_quat_track<U>(keys, tt, cursor);
                ASSERT_LE(static_cast<double>(ref::angle_between(to_l(got), expected)), tolerance_rad)
                    << "case " << n << " segment " << seg << " step " << i;
            }
        }
    }
}

// A head looking around (each key turned up to 60° from the last, intervals 0.3–2 s apart):
// nearly every segment gets a certified fit (quat_fit.hpp), and the fitted curve, sampled
// between the points it was certified at, stays within the bound of the exact pyramid (the
// long-double reference, not our own).
template <typename U>
void fitted_quat_catmull_rom_matches_reference(double tolerance_rad) {
    test_rng rng(1414);
    int segments = 0, fitted = 0;
    for (int n = 0; n < 60; ++n) {
        std::vector<quat_key<U>> keys;
        std::vector<ref::lquat> lq;
        std::vector<ref::real> lt;
        quat<double> q = quat<double>::identity();
        double t = 0;
        for (int k = 0; k < 6; ++k) {
            if (k > 0) {
                const double angle = rng.uniform(0, 1.0472);
                vec3<double> axis{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
                axis = axis * (1 / std::sqrt(axis.x * axis.x + axis.y * axis.y + axis.z * axis.z));
                q = normalized(q * quat<double>{std::cos(angle / 2), std::sin(angle / 2) * axis.x,
                                                std::sin(angle / 2) * axis.y, std::sin(angle / 2) * axis.z});
            }
            const quat_key<U> key = catmull_rom_key<U>(t, q);
            keys.push_back(key);
            lq.push_back(to_l(key.q));
            lt.push_back(ref::real(key.t) / 1e6L);
            t += rng.uniform(0.3, 2);
        }
        std::vector<quat_fit<U>> fits(keys.size());
        prepare_quat_keys(keys.data(), static_cast<unsigned>(keys.size()), fits.data(),
                          static_cast<unsigned>(fits.size()));
        const auto n_keys = lq.size();
        for (std::size_t seg = 0; seg + 1 < n_keys; ++seg) {
            ++segments;
            fitted += keys[seg].fit != nullptr ? 1 : 0;
            for (int i = 1; i < 157; ++i) { // 157: prime, so never on the certification grid
                const micros tt = keys[seg].t + (keys[seg + 1].t - keys[seg].t) * i / 157;
                const ref::lquat expected = reference_pyramid(lq, lt, seg, ref::real(tt) / 1e6L);
                track_cursor cursor;
                const quat<U> got = sample_quat_track<U>(keys, tt, cursor);
                ASSERT_LE(static_cast<double>(ref::angle_between(to_l(got), expected)), tolerance_rad)
                    << "case " << n << " segment " << seg << " step " << i << " fitted " << (keys[seg].fit != nullptr);
                const ref::lquat lg = to_l(got);
                const double length =
                    std::sqrt(static_cast<double>(lg.w * lg.w + lg.x * lg.x + lg.y * lg.y + lg.z * lg.z));
                ASSERT_NEAR(length, 1.0, 1e-6);
            }
        }
    }
    // Today's figure for these keys is above 95 %; a broken fit or certification drops it.
    EXPECT_GE(fitted, segments * 9 / 10) << fitted << " of " << segments << " segments fitted";
    std::printf("quat-fit: %d of %d segments certified\n", fitted, segments);
}

TEST(QuatCatmullRom, DoubleFitsMatchReferencePyramid) { fitted_quat_catmull_rom_matches_reference<double>(1e-10); }
TEST(QuatCatmullRom, FloatFitsMatchReferencePyramid) { fitted_quat_catmull_rom_matches_reference<float>(1e-5); }
TEST(QuatCatmullRom, FixedFitsMatchReferencePyramid) { fitted_quat_catmull_rom_matches_reference<q3_29>(1e-4); }

TEST(QuatCatmullRom, DoubleMatchesReferencePyramid) { quat_catmull_rom_matches_reference<double>(1e-10); }
TEST(QuatCatmullRom, FloatMatchesReferencePyramid) { quat_catmull_rom_matches_reference<float>(1e-5); }
TEST(QuatCatmullRom, FixedMatchesReferencePyramid) { quat_catmull_rom_matches_reference<q3_29>(1e-4); }

} // namespace
