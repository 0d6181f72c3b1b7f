// Curve and sampler benchmarks, each beside its baseline in the same run (ratios printed at the
// end, with whether each goal is met). Goals (issue 3): forward linear sampling ≤ 1 ns per
// channel; slerp ≤ 0.6× Eigen's; Bézier time-curve evaluation ≤ 0.75× a Chromium-style
// UnitBezier solver. Issue 14: quaternion Catmull–Rom ≤ 1.5× one Eigen slerp in double and ≤ 4×
// in Q3.29; a random seek ≤ 12× a forward linear sample. The machine's noise moves single runs: use
// --benchmark_repetitions=5.
#include <Eigen/Geometry>
#include <benchmark/benchmark.h>

#include "ratio_reporter.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "kr/core/curves/bezier.hpp"
#include "kr/core/curves/slerp.hpp"
#include "kr/core/tracks/clip.hpp"

namespace {
using namespace kr::core;

// ---- the Chromium-style baseline: UnitBezier (gfx/geometry/cubic_bezier.cc, rewritten) ------------
class unit_bezier {
public:
    unit_bezier(double p1x, double p1y, double p2x, double p2y) {
        cx = 3.0 * p1x;
        bx = 3.0 * (p2x - p1x) - cx;
        ax = 1.0 - cx - bx;
        cy = 3.0 * p1y;
        by = 3.0 * (p2y - p1y) - cy;
        ay = 1.0 - cy - by;
        const double delta = 1.0 / (samples - 1);
        for (int i = 0; i < samples; ++i) {
            table[i] = sample_x(i * delta);
        }
    }
    double solve(double x) const { return sample_y(solve_x(x)); }

private:
    static constexpr int samples = 11;
    static constexpr double epsilon = 1e-7;
    double sample_x(double t) const { return ((ax * t + bx) * t + cx) * t; }
    double sample_y(double t) const { return ((ay * t + by) * t + cy) * t; }
    double slope_x(double t) const { return (3.0 * ax * t + 2.0 * bx) * t + cx; }
    double solve_x(double x) const {
        double t0 = 0, t1 = 0, t2 = x, x2 = 0;
        const double delta = 1.0 / (samples - 1);
        for (int i = 1; i < samples; ++i) {
            if (x <= table[i]) {
                t1 = delta * i;
                t0 = t1 - delta;
                t2 = t0 + (t1 - t0) * (x - table[i - 1]) / (table[i] - table[i - 1]);
                break;
            }
        }
        const double newton_epsilon = std::min(epsilon, 1e-7);
        for (int i = 0; i < 4; ++i) {
            x2 = sample_x(t2) - x;
            if (std::fabs(x2) < newton_epsilon)
                return t2;
            const double d2 = slope_x(t2);
            if (std::fabs(d2) < 1e-6)
                break;
            t2 = t2 - x2 / d2;
        }
        if (std::fabs(x2) < epsilon)
            return t2;
        while (t0 < t1) {
            x2 = sample_x(t2);
            if (std::fabs(x2 - x) < epsilon)
                return t2;
            if (x > x2)
                t0 = t2;
            else
                t1 = t2;
            t2 = (t1 + t0) * .5;
        }
        return t2;
    }
    double ax, bx, cx, ay, by, cy;
    double table[samples];
};

const double css_curves[][4] = {
    {0.25, 0.1, 0.25, 1}, {0.42, 0, 1, 1}, {0, 0, 0.58, 1}, {0.42, 0, 0.58, 1}, {0.3, 1.4, 0.6, -0.4}};
constexpr int n_inputs = 1024;

std::vector<double> inputs() {
    std::vector<double> x(n_inputs);
    for (int i = 0; i < n_inputs; ++i)
        x[i] = (i * 0.618033988749895) - std::floor(i * 0.618033988749895);
    return x;
}

void BM_bezier_chromium(benchmark::State& state) {
    std::vector<unit_bezier> curves;
    for (const auto& c : css_curves)
        curves.emplace_back(c[0], c[1], c[2], c[3]);
    const auto xs = inputs();
    std::size_t i = 0;
    for (auto _ : state) {
        benchmark::DoNotOptimize(curves[i % 5].solve(xs[i & (n_inputs - 1)]));
        ++i;
    }
}

template <typename V>
void BM_bezier_keyrig(benchmark::State& state) {
    std::vector<bezier_segment<V>> segs;
    std::vector<bezier_inverse_table<unit_t<V>>> tables(std::size(css_curves)); // as the loader gives them
    for (const auto& c : css_curves) {
        segs.push_back(make_bezier_segment<V>(0, V(0), micros_from_seconds(c[0]), from_double<V>(c[1]), 1000000, V(1),
                                              micros_from_seconds(c[2] - 1), from_double<V>(c[3] - 1)));
        attach_bezier_inverse(segs.back(), tables[segs.size() - 1]);
    }
    std::vector<unit_t<V>> xs;
    for (double x : inputs())
        xs.push_back(from_double<unit_t<V>>(x));
    std::size_t i = 0;
    for (auto _ : state) {
        benchmark::DoNotOptimize(sample_bezier(segs[i % 5], xs[i & (n_inputs - 1)]));
        ++i;
    }
}

// ---- slerp --------------------------------------------------------------------------------------
std::vector<quat<double>> random_quats() {
    std::vector<quat<double>> q;
    std::uint64_t s = 7;
    auto next = [&s] {
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        return double(s >> 11) / 9007199254740992.0 - 0.5;
    };
    for (int i = 0; i < n_inputs + 1; ++i)
        q.push_back(normalized(quat<double>{next(), next(), next(), next()}));
    return q;
}

void BM_slerp_eigen(benchmark::State& state) {
    std::vector<Eigen::Quaterniond> q;
    for (const auto& x : random_quats())
        q.emplace_back(x.w, x.x, x.y, x.z);
    const auto xs = inputs();
    std::size_t i = 0;
    for (auto _ : state) {
        const std::size_t k = i & (n_inputs - 1);
        Eigen::Quaterniond r = q[k].slerp(xs[k], q[k + 1]);
        benchmark::DoNotOptimize(r);
        ++i;
    }
}

// keyrig's slerp as a track samples it: the segment's arc is computed once when the clip loads.
template <typename U>
void BM_slerp_track_keyrig(benchmark::State& state) {
    std::vector<quat<U>> q;
    for (const auto& x : random_quats())
        q.push_back({from_double<U>(x.w), from_double<U>(x.x), from_double<U>(x.y), from_double<U>(x.z)});
    std::vector<slerp_arc<U>> arcs;
    for (int k = 0; k < n_inputs; ++k)
        arcs.push_back(make_slerp_arc(q[k], q[k + 1]));
    std::vector<U> xs;
    for (double x : inputs())
        xs.push_back(from_double<U>(x));
    std::size_t i = 0;
    for (auto _ : state) {
        const std::size_t k = i & (n_inputs - 1);
        benchmark::DoNotOptimize(slerp(q[k], q[k + 1], arcs[k], xs[k]));
        ++i;
    }
}

// keyrig's general slerp (arc computed every call), for comparison.
void BM_slerp_keyrig_general(benchmark::State& state) {
    const auto q = random_quats();
    const auto xs = inputs();
    std::size_t i = 0;
    for (auto _ : state) {
        const std::size_t k = i & (n_inputs - 1);
        benchmark::DoNotOptimize(slerp(q[k], q[k + 1], xs[k]));
        ++i;
    }
}

// ---- tracks ---------------------------------------------------------------------------------------
constexpr int n_channels = 64;
constexpr int n_keys = 200;

template <typename V>
struct linear_clip {
    std::vector<scalar_key<V>> keys;
    std::vector<scalar_shape<V>> shapes;
    std::vector<track_desc> tracks;
    linear_clip(interp mode = interp::linear) {
        for (int c = 0; c < n_channels; ++c) {
            tracks.push_back({channel_type::scalar, interp::linear, static_cast<std::uint32_t>(keys.size()), n_keys});
            for (int k = 0; k < n_keys; ++k) {
                scalar_key<V> key;
                key.t = static_cast<micros>(k) * 50000 + c * 137; // a key every 50 ms
                key.v = from_double<V>(std::sin(k * 0.3 + c));
                key.mode = mode;
                keys.push_back(key);
                shapes.emplace_back();
            }
            prepare_scalar_keys(keys.data() + c * n_keys, shapes.data() + c * n_keys, n_keys);
        }
    }
    clip_view<V> view() const { return {tracks, keys, shapes, {}, {}}; }
};

// Forward playback at 1 kHz through all channels; time per channel-sample.
template <typename V>
void BM_forward_linear(benchmark::State& state) {
    const linear_clip<V> clip;
    std::vector<track_cursor> cursors(n_channels);
    std::vector<channel_sample<V>> out(n_channels);
    micros t = 0;
    const micros end = static_cast<micros>(n_keys - 1) * 50000;
    for (auto _ : state) {
        sample_clip(clip.view(), t, std::span(cursors), std::span(out));
        benchmark::DoNotOptimize(out.data());
        t = t + 1000 < end ? t + 1000 : 0;
    }
    state.SetItemsProcessed(state.iterations() * n_channels);
}

// Random seeks: every sample at an unrelated time (binary search per channel).
template <typename V>
void BM_random_seek_linear(benchmark::State& state) {
    const linear_clip<V> clip;
    std::vector<track_cursor> cursors(n_channels);
    std::vector<channel_sample<V>> out(n_channels);
    std::uint64_t s = 1;
    const micros end = static_cast<micros>(n_keys - 1) * 50000;
    for (auto _ : state) {
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        sample_clip(clip.view(), static_cast<micros>((s >> 20) % static_cast<std::uint64_t>(end)), std::span(cursors),
                    std::span(out));
        benchmark::DoNotOptimize(out.data());
    }
    state.SetItemsProcessed(state.iterations() * n_channels);
}

// Baseline: the same lerp with nothing but arrays (times, values) and a forward index.
void BM_forward_linear_plain_arrays(benchmark::State& state) {
    std::vector<double> times(n_keys), values(n_channels * n_keys);
    for (int k = 0; k < n_keys; ++k)
        times[k] = k * 0.05;
    for (int i = 0; i < n_channels * n_keys; ++i)
        values[i] = std::sin(i * 0.3);
    std::vector<double> out(n_channels);
    int seg = 0;
    double t = 0;
    for (auto _ : state) {
        while (seg + 2 < n_keys && t >= times[seg + 1])
            ++seg;
        const double s = (t - times[seg]) / (times[seg + 1] - times[seg]);
        for (int c = 0; c < n_channels; ++c) {
            const double* v = &values[c * n_keys + seg];
            out[c] = (1 - s) * v[0] + s * v[1];
        }
        benchmark::DoNotOptimize(out.data());
        t += 0.001;
        if (t >= times[n_keys - 1]) {
            t = 0;
            seg = 0;
        }
    }
    state.SetItemsProcessed(state.iterations() * n_channels);
}

// Quaternion Catmull-Rom: one channel, forward, over 100 keys of a head looking around (each
// key turned 10°–60° from the last about a random axis, 0.1 s apart). `fitted` counts the
// segments with a certified fit (quat_fit.hpp); the _exact variant drops every fit, so each
// sample goes through the SLERP pyramid as a segment without one does.
// 100 keys of a turning head, with their fits (or without: the pyramid alone).
template <typename U>
struct head_track {
    std::vector<quat_key<U>> keys;
    std::vector<quat_fit<U>> fits; ///< the keys point here
};

template <typename U>
void head_keys(bool keep_fits, head_track<U>& head) {
    std::vector<quat_key<U>>& keys = head.keys;
    std::uint64_t s = 11;
    auto next = [&s] {
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        return double(s >> 11) / 9007199254740992.0;
    };
    quat<double> q = quat<double>::identity();
    for (int k = 0; k < 100; ++k) {
        const double angle = 0.1745 + 0.8727 * next();
        double ax = next() - 0.5, ay = next() - 0.5, az = next() - 0.5;
        const double n = std::sqrt(ax * ax + ay * ay + az * az);
        const double h = std::sin(angle / 2) / n;
        q = normalized(q * quat<double>{std::cos(angle / 2), ax * h, ay * h, az * h});
        quat_key<U> key;
        key.t = k * 100000LL;
        key.q = {from_double<U>(q.w), from_double<U>(q.x), from_double<U>(q.y), from_double<U>(q.z)};
        key.mode = interp::catmull_rom;
        keys.push_back(key);
    }
    head.fits.resize(keep_fits ? keys.size() : 0);
    prepare_quat_keys(keys.data(), static_cast<unsigned>(keys.size()), head.fits.data(),
                      static_cast<unsigned>(head.fits.size()));
}

template <typename U, bool Fitted>
void quat_catmull_rom(benchmark::State& state) {
    head_track<U> head;
    head_keys<U>(Fitted, head);
    const std::vector<quat_key<U>>& keys = head.keys;
    track_cursor c;
    micros t = 0;
    for (auto _ : state) {
        benchmark::DoNotOptimize(sample_quat_track<U>(keys, t, c));
        t = t + 1000 < 9900000 ? t + 1000 : 0;
    }
    state.counters["fitted"] =
        static_cast<double>(std::count_if(keys.begin(), keys.end() - 1, [](const auto& k) { return k.fit != nullptr; }));
}
template <typename U>
void BM_quat_catmull_rom(benchmark::State& state) {
    quat_catmull_rom<U, true>(state);
}
template <typename U>
void BM_quat_catmull_rom_exact(benchmark::State& state) {
    quat_catmull_rom<U, false>(state);
}

BENCHMARK(BM_bezier_chromium);
BENCHMARK(BM_bezier_keyrig<double>);
BENCHMARK(BM_bezier_keyrig<float>);
BENCHMARK(BM_bezier_keyrig<q16_16>);
BENCHMARK(BM_slerp_eigen);
BENCHMARK(BM_slerp_track_keyrig<double>);
BENCHMARK(BM_slerp_track_keyrig<float>);
BENCHMARK(BM_slerp_track_keyrig<q3_29>);
BENCHMARK(BM_slerp_keyrig_general);
BENCHMARK(BM_forward_linear_plain_arrays);
BENCHMARK(BM_forward_linear<double>);
BENCHMARK(BM_forward_linear<float>);
BENCHMARK(BM_forward_linear<q16_16>);
BENCHMARK(BM_random_seek_linear<double>);
BENCHMARK(BM_random_seek_linear<q16_16>);
BENCHMARK(BM_quat_catmull_rom<double>);
BENCHMARK(BM_quat_catmull_rom<float>);
BENCHMARK(BM_quat_catmull_rom<q3_29>);
BENCHMARK(BM_quat_catmull_rom_exact<double>);
BENCHMARK(BM_quat_catmull_rom_exact<q3_29>);

const std::vector<kr::bench::comparison> comparisons = {
    {"BM_bezier_keyrig<double>", "BM_bezier_chromium", 0.75},
    {"BM_bezier_keyrig<float>", "BM_bezier_chromium", 0.75},
    {"BM_bezier_keyrig<q16_16>", "BM_bezier_chromium"},
    {"BM_slerp_track_keyrig<double>", "BM_slerp_eigen", 0.6},
    {"BM_slerp_track_keyrig<float>", "BM_slerp_eigen", 0.6},
    {"BM_slerp_track_keyrig<q3_29>", "BM_slerp_eigen"},
    {"BM_slerp_keyrig_general", "BM_slerp_eigen"},
    {"BM_forward_linear<double>", "BM_forward_linear_plain_arrays", 0, 1.0},
    {"BM_forward_linear<float>", "BM_forward_linear_plain_arrays", 0, 1.0},
    {"BM_forward_linear<q16_16>", "BM_forward_linear_plain_arrays"},
    {"BM_random_seek_linear<double>", "BM_forward_linear<double>", 12},
    {"BM_random_seek_linear<q16_16>", "BM_forward_linear<q16_16>"},
    {"BM_quat_catmull_rom<double>", "BM_slerp_eigen", 1.5},
    {"BM_quat_catmull_rom<float>", "BM_slerp_eigen"},
    {"BM_quat_catmull_rom<q3_29>", "BM_slerp_eigen", 4},
    {"BM_quat_catmull_rom_exact<double>", "BM_slerp_eigen"},
    {"BM_quat_catmull_rom_exact<q3_29>", "BM_slerp_eigen"},
};

} // namespace

int main(int argc, char** argv) { return kr::bench::run_with_ratios(argc, argv, comparisons); }
