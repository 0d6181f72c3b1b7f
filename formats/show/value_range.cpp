#include "kr/formats/show/value_range.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <tuple>

#include "kr/core/curves/easing.hpp"
#include "kr/core/tracks/clip.hpp"
#include "kr/formats/json/json_checker.hpp"
#include "kr/formats/show/clip_builder.hpp"

namespace kr::show {
namespace {

using formats::number_text;

struct extent {
    double lo = 0, hi = 0;
    void include(double v) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    [[nodiscard]] double worst() const { return -lo > hi ? lo : hi; }
    [[nodiscard]] bool beyond() const { return hi > max_curve_value || lo < -max_curve_value; }
};

// The extremes of a polynomial of degree ≤ 3 on u ∈ [0, 1], given by its values at u = 0, ⅓,
// ⅔, 1: the ends and the turning points, from the Newton form in x = 3u.
void include_cubic(extent& e, double y0, double y1, double y2, double y3) {
    const double d1 = y1 - y0, d2 = y2 - 2 * y1 + y0, d3 = y3 - 3 * y2 + 3 * y1 - y0;
    auto at = [&](double x) { return y0 + d1 * x + d2 * x * (x - 1) / 2 + d3 * x * (x - 1) * (x - 2) / 6; };
    e.include(y0);
    e.include(y3);
    // f(x) = c3 x³ + c2 x² + c1 x + y0
    const double c3 = d3 / 6, c2 = d2 / 2 - d3 / 2, c1 = d1 - d2 / 2 + d3 / 3;
    const double a = 3 * c3, b = 2 * c2, c = c1; // f′(x) = a x² + b x + c
    auto root = [&](double x) {
        if (x > 0 && x < 3) {
            e.include(at(x));
        }
    };
    const double scale = std::abs(a) + std::abs(b) + std::abs(c);
    if (std::abs(a) <= 1e-12 * scale) {
        if (std::abs(b) > 1e-12 * scale) {
            root(-c / b);
        }
        return;
    }
    const double disc = b * b - 4 * a * c;
    if (disc >= 0) {
        const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
        root(q / a);
        if (q != 0) {
            root(c / q);
        }
    }
}

// The progress range of an ease (back and elastic pass 0 and 1), on a grid of 4096 steps of the
// double ease, or 64 a period for a shorter elastic — the grid's spacing is far finer than any
// of the curves' turns, and the 0.99998 between max_curve_value and Q16.16's end absorbs what it
// could miss.
using ease_key = std::tuple<int, int, double, double, double, int, bool>;

std::pair<double, double> progress_range(const core::ease_spec<double>& spec, bool falling,
                                         std::map<ease_key, std::pair<double, double>>& cache) {
    const ease_key key{static_cast<int>(spec.type),
                       static_cast<int>(spec.mode),
                       spec.back,
                       spec.amplitude,
                       spec.period,
                       static_cast<int>(spec.style),
                       falling};
    if (const auto it = cache.find(key); it != cache.end()) {
        return it->second;
    }
    // At least 64 steps a period of elastic's swing, so that short periods (down to 2e-4 of the
    // segment) are not sampled between their peaks.
    const double period = spec.type == core::ease_type::elastic ? std::abs(spec.period) : 1.0;
    const auto steps = static_cast<core::micros>(std::clamp(64 / period, 4096.0, 1048576.0));
    double lo = 0, hi = spec.style == core::elastic_style::blender_swing ? 0 : 1; // a swing ends at its key
    for (core::micros i = 0; i <= steps; ++i) {
        const double f = core::ease_progress<double>(spec, i, steps, falling);
        lo = std::min(lo, f);
        hi = std::max(hi, f);
    }
    return cache[key] = {lo, hi};
}

// Catmull-Rom's pyramid on [t1, t2] for one component, phantom keys as the core makes them.
extent catmull_rom_extent(double p0, double p1, double p2, double p3, double t0, double t1, double t2, double t3) {
    auto line = [](double a, double b, double ta, double tb, double t) { return a + (b - a) * (t - ta) / (tb - ta); };
    auto stages = [&](double t) {
        const double a1 = line(p0, p1, t0, t1, t), a2 = line(p1, p2, t1, t2, t), a3 = line(p2, p3, t2, t3, t);
        const double b1 = line(a1, a2, t0, t2, t), b2 = line(a2, a3, t1, t3, t);
        return std::array<double, 6>{a1, a2, a3, b1, b2, line(b1, b2, t1, t2, t)};
    };
    const double h = t2 - t1;
    const std::array<double, 6> s0 = stages(t1), s1 = stages(t1 + h / 3), s2 = stages(t1 + 2 * h / 3), s3 = stages(t2);
    extent e{std::min({p0, p1, p2, p3}), std::max({p0, p1, p2, p3})}; // the phantoms are formed too
    for (std::size_t k = 0; k < 6; ++k) {
        include_cubic(e, s0[k], s1[k], s2[k], s3[k]);
    }
    return e;
}

} // namespace

std::vector<range_excess> values_beyond_range(const show_model& show) {
    std::vector<range_excess> found;
    const clip_storage<double> clip = build_clip<double>(show);
    const auto view = clip.view();
    const core::micros end = show_end(show);
    std::map<ease_key, std::pair<double, double>> eases;
    for (std::size_t c = 0; c < show.channels.size() && c < clip.tracks.size(); ++c) {
        const channel_model& ch = show.channels[c];
        const core::track_desc& d = clip.tracks[c];
        if (ch.type == core::channel_type::quat || d.channel_mode == core::interp::bezier_n || ch.keys.empty()) {
            continue; // rotations are unit quaternions; bezier_n stays in its control points' hull
        }
        const bool scalar = ch.type == core::channel_type::scalar;
        const int dims = scalar ? 1 : 3;
        const std::size_t n = ch.keys.size();
        if (scalar && d.extend == core::extrapolation::linear) {
            const auto keys = view.scalar_keys.subspan(d.first_key, d.key_count);
            const auto shapes = view.scalar_shapes.subspan(d.first_key, d.key_count);
            core::track_cursor cursor{};
            const std::array<std::pair<core::micros, std::size_t>, 2> ends{{{0, 0}, {end, n - 1}}};
            for (const auto& [t, key] : ends) {
                const double v = core::sample_scalar_track<double>(keys, shapes, d.channel_mode, t, cursor, d.extend);
                if (std::abs(v) > max_curve_value) {
                    found.push_back({c, key, 0, v,
                                     "its linear extrapolation reaches it at " +
                                         number_text(static_cast<double>(t) / 1e6) + " s (the show's " +
                                         (t == 0 ? "start" : "end") +
                                         "); flatten the end key's slope or handle, or extrapolate \"constant\"",
                                     true});
                }
            }
        }
        for (std::size_t i = 0; i + 1 < n; ++i) {
            const key_model& k0 = ch.keys[i];
            const key_model& k1 = ch.keys[i + 1];
            for (int dim = 0; dim < dims; ++dim) {
                const auto di = static_cast<std::size_t>(dim);
                const double a = k0.v[di], b = k1.v[di];
                extent e{std::min(a, b), std::max(a, b)};
                std::string cause;
                switch (k0.mode) {
                case core::interp::ease: {
                    const auto [lo, hi] = scalar
                                              ? progress_range(view.scalar_shapes[d.first_key + i].ease, b < a, eases)
                                              : progress_range(view.vec3_keys[d.first_key + i].ease, false, eases);
                    const core::ease_spec<double>& spec =
                        scalar ? view.scalar_shapes[d.first_key + i].ease : view.vec3_keys[d.first_key + i].ease;
                    if (spec.style == core::elastic_style::blender_swing) { // an offset from the key
                        e.include(a + lo);
                        e.include(a + hi);
                    } else {
                        e.include(a + (b - a) * lo);
                        e.include(a + (b - a) * hi);
                    }
                    cause = "the ease overshoots its keys (back and elastic go past them); keep the keys further "
                            "inside the range or choose a gentler ease";
                    break;
                }
                case core::interp::bezier: {
                    const auto& bez = view.scalar_shapes[d.first_key + i].bez;
                    e.include(bez.y1);
                    e.include(bez.y2);
                    cause = "a Bézier handle's control point (key + handle) lies there; shorten the handle";
                    break;
                }
                case core::interp::catmull_rom: {
                    const bool before = i > 0, after = i + 2 < n;
                    const double t1 = k0.t, t2 = k1.t;
                    const double t0 = before ? ch.keys[i - 1].t : t1 - (t2 - t1);
                    const double t3 = after ? ch.keys[i + 2].t : t2 + (t2 - t1);
                    const double p0 = before ? ch.keys[i - 1].v[di] : a + (a - b);
                    const double p3 = after ? ch.keys[i + 2].v[di] : b + (b - a);
                    e = catmull_rom_extent(p0, a, b, p3, t0, t1, t2, t3);
                    cause = "Catmull-Rom's construction reaches it (its phantom end keys, or unevenly spaced keys it "
                            "extrapolates between); use \"monotone\" or \"bezier\", or space the keys more evenly";
                    break;
                }
                default: break; // step, nearest, linear, monotone: within the two keys
                }
                if (e.beyond()) {
                    found.push_back({c, i, dim, e.worst(), cause});
                    break; // one report per segment
                }
            }
        }
    }
    return found;
}

} // namespace kr::show
