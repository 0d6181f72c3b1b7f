// Fitting and certifying scalar segments (scalar_fit.hpp). The exact curve is evaluated in
// double from the prepared fixed-point data (the same segment the exact fixed-point path
// samples), at real times: the nodes fall between microseconds.
#include "kr/core/curves/bezier.hpp"
#include "kr/core/curves/catmull_rom.hpp"
#include "kr/core/curves/easing.hpp"
#include "kr/core/curves/monotone.hpp"
#include "kr/core/tracks/keys.hpp"

#include "chebyshev.hpp"

namespace kr::core {
namespace {

// Times of the double curves are scaled by 2^20: the µs integers their functions take then
// resolve a millionth of a microsecond.
constexpr double time_scale = 1048576.0;
micros scaled(double us) { return static_cast<micros>(us * time_scale + (us < 0 ? -0.5 : 0.5)); }

// The exact curve of one segment (a scalar one, or one component of a vec3 one), value at `e`
// µs (real) after its key.
struct exact_segment {
    interp mode = interp::linear;
    double v0 = 0, v1 = 0;
    micros span = 0;
    bezier_segment<double> bez{};
    ease_spec<double> ease{};
    bool falling = false;
    double p0 = 0, p3 = 0; // the neighbours (Catmull–Rom: phantoms at the ends)
    double t0 = 0, t3 = 0; // their times, µs relative to the key
    bool has_before = false, has_after = false;
    double tangent1 = 0, tangent2 = 0; // monotone: the Hermite tangents (as changes over the span)

    // The neighbours of segment i of `count` keys, `value(j)` key j's value: as clip.cpp's
    // Catmull–Rom (phantom keys mirrored beyond the ends) and monotone segments take them.
    template <typename Key, typename Value>
    void neighbours(const Key* keys, unsigned count, unsigned i, Value value) {
        const auto sp = static_cast<double>(span);
        has_before = i > 0;
        has_after = i + 2 < count;
        const bool phantoms = mode == interp::catmull_rom;
        p0 = has_before ? value(i - 1) : (phantoms ? v0 + (v0 - v1) : v0);
        t0 = has_before ? static_cast<double>(keys[i - 1].t - keys[i].t) : (phantoms ? -sp : -1.0);
        p3 = has_after ? value(i + 2) : (phantoms ? v1 + (v1 - v0) : v1);
        t3 = has_after ? static_cast<double>(keys[i + 2].t - keys[i].t) : (phantoms ? 2 * sp : sp + 1);
        if (mode == interp::monotone) {
            // monotone_cubic's tangents, from the whole-µs key times as the sampler has them
            // (scaled times would overflow its products of spans).
            const micros g = has_before ? keys[i].t - keys[i - 1].t : 1,
                         f = has_after ? keys[i + 2].t - keys[i + 1].t : 1;
            monotone_tangents(v0 - p0, v1 - v0, p3 - v1, g, span, f, has_before, has_after, tangent1, tangent2);
        }
    }

    double at(double e) const {
        const auto sp = static_cast<double>(span);
        switch (mode) {
        case interp::bezier: return sample_bezier(bez, e / sp);
        case interp::ease: return ease_between<double>(v0, v1, ease, scaled(e), scaled(sp), falling);
        case interp::monotone: { // monotone_cubic's Hermite form, at a real time
            const double u = e / sp, u2 = u * u, u3 = u2 * u;
            return v0 + (v1 - v0) * (3 * u2 - 2 * u3) + tangent1 * (u3 - 2 * u2 + u) + tangent2 * (u3 - u2);
        }
        default: return catmull_rom_time<double>(p0, v0, v1, p3, scaled(t0), 0, scaled(sp), scaled(t3), scaled(e));
        }
    }
};

// Segment i of a scalar track: the same segment the exact fixed-point path samples.
template <typename V>
exact_segment scalar_segment(const scalar_key<V>* keys, const scalar_shape<V>* shapes, unsigned count, unsigned i) {
    exact_segment c;
    c.mode = keys[i].mode;
    c.v0 = to_double(keys[i].v);
    c.v1 = to_double(keys[i + 1].v);
    c.span = keys[i + 1].t - keys[i].t;
    if (c.mode == interp::bezier) {
        // The prepared segment (normalised: x0 = 0, x3 = 1) on a virtual span of 2^40 µs.
        const bezier_segment<V>& b = shapes[i].bez;
        constexpr micros whole = micros{1} << 40;
        const double x1 = to_double(b.x1), x2 = to_double(b.x2);
        const double y0 = to_double(b.y0), y1 = to_double(b.y1), y2 = to_double(b.y2), y3 = to_double(b.y3);
        c.bez = make_bezier_segment<double>(0, y0, static_cast<micros>(x1 * static_cast<double>(whole) + 0.5), y1 - y0,
                                            whole, y3, static_cast<micros>((x2 - 1) * static_cast<double>(whole) - 0.5),
                                            y2 - y3);
    } else if (c.mode == interp::ease) {
        c.ease = ease_spec_in_double(shapes[i].ease);
        c.falling = keys[i + 1].v < keys[i].v;
    } else {
        c.neighbours(keys, count, i, [&](unsigned j) { return to_double(keys[j].v); });
    }
    return c;
}

// Segment i of a bezier_n channel: the channel's one Bézier of all its keys (control points),
// on the segment's own time — as clip.cpp samples it, s = (t − t_first)/(t_last − t_first).
template <typename V>
struct bezier_n_segment {
    const scalar_key<V>* keys = nullptr;
    unsigned count = 0;
    double offset = 0, whole = 1; // the segment's start and the curve's span, µs from the first key
    micros span = 0;
    double v1 = 0; // the curve at the segment's end (fit_segment's scale of change)

    double at(double e) const {
        const double s = (offset + e) / whole;
        return de_casteljau<double>(static_cast<int>(count), s, [&](int j) { return to_double(keys[j].v); });
    }
};

template <typename V>
V component(const vec3<V>& v, int c) {
    return c == 0 ? v.x : (c == 1 ? v.y : v.z);
}

// Component c of segment i of a vec3 track (an ease's progress does not depend on the
// direction of a vec3's change: clip.cpp gives it no `falling`).
template <typename V>
exact_segment vec3_segment(const vec3_key<V>* keys, unsigned count, unsigned i, int c) {
    exact_segment s;
    s.mode = keys[i].mode;
    s.v0 = to_double(component(keys[i].v, c));
    s.v1 = to_double(component(keys[i + 1].v, c));
    s.span = keys[i + 1].t - keys[i].t;
    if (s.mode == interp::ease) {
        s.ease = ease_spec_in_double(keys[i].ease);
    } else {
        s.neighbours(keys, count, i, [&](unsigned j) { return to_double(component(keys[j].v, c)); });
    }
    return s;
}

constexpr int cell_bits = scalar_fit<q16_16>::cell_bits;
constexpr int cells = 1 << cell_bits;

// The cell elapsed lands on, as sample_scalar_fit finds it.
int cell_of(const scalar_fit<q16_16>& fit, std::uint32_t elapsed) {
    return static_cast<int>(scalar_fit_ratio(fit, elapsed) >> (31 - cell_bits));
}

// The whole microseconds at which a part [first, last) of the segment (in cells) is checked:
// `count` evenly spaced from its start to its end, inside (0, span).
std::uint32_t check_time(micros span, int first, int last, int i, int count) {
    const double e =
        static_cast<double>(span) * (first + (last - first) * static_cast<double>(i) / (count - 1)) / cells;
    auto elapsed = static_cast<micros>(e + 0.5);
    elapsed = elapsed < 1 ? 1 : (elapsed > span - 1 ? span - 1 : elapsed);
    return static_cast<std::uint32_t>(elapsed);
}

// Whether the fit's value at `elapsed` is within `tolerance` of the curve (true, too, where the
// cell is left to the exact path: nothing of the fit is sampled there).
template <typename Curve>
bool within(const Curve& curve, const scalar_fit<q16_16>& fit, std::int32_t v0_raw, std::uint32_t elapsed,
            double tolerance) {
    std::int32_t got = 0;
    if (!sample_scalar_fit(fit, v0_raw, elapsed, got)) {
        return true;
    }
    const double error = static_cast<double>(got) / 65536.0 - curve.at(static_cast<double>(elapsed));
    return error <= tolerance && -error <= tolerance;
}

// Whether a piece whose coefficients sum to `sum` (in magnitude: |p(u)| ≤ sum for |u| ≤ 1) can
// be sampled from the key's value v0 (raw) without saturation: v0 + round(p / 2^shift) inside
// 32 bits, with room for the Horner steps' truncation (10 LSB each, scalar_fit.hpp) and the
// coefficients' rounding. A shift of 0 or less takes the wide, saturating sum instead.
bool fits_in_32_bits(double sum, std::int32_t v0_raw, int shift) {
    if (shift <= 0) {
        return true;
    }
    const double p = sum * 536870912.0 + 128.0;
    const double delta = p / static_cast<double>(std::uint64_t{1} << shift) + 1.0;
    const double v = v0_raw < 0 ? -static_cast<double>(v0_raw) : static_cast<double>(v0_raw);
    return v + delta < 2147483647.0;
}

// Fits one segment of `span` µs starting at value v0 (raw) into `fit` and `pieces` (room for
// `room`) by pieces of `degree` (3 or 5), as described in scalar_fit.hpp; returns how many
// pieces it used, 0 for no fit.
template <typename Curve>
unsigned fit_segment_of_degree(const Curve& curve, std::int32_t v0_raw, micros span, scalar_fit<q16_16>& fit,
                               scalar_fit_piece* pieces, unsigned room, int degree) {
    using traits = scalar_fit_traits<q16_16>;
    const int nodes = degree + 1;
    const int checks = 8 * nodes + 1;
    fit.degree = static_cast<std::uint8_t>(degree);
    if (span < 2 || span >= (micros{1} << 31)) {
        return 0;
    }
    const auto sp = static_cast<double>(span);
    const double v0 = static_cast<double>(v0_raw) / 65536.0;
    // The curve's reach from v0 and its extent, probed densely.
    double lo = v0, hi = v0, reach = 0;
    for (int j = 0; j <= 1024; ++j) {
        const double y = curve.at(sp * j / 1024);
        lo = y < lo ? y : lo;
        hi = y > hi ? y : hi;
        const double r = y - v0 < 0 ? v0 - y : y - v0;
        reach = r > reach ? r : reach;
    }
    const double extent = hi - lo;
    const double change = curve.v1 - v0 < 0 ? v0 - curve.v1 : curve.v1 - v0;
    const double of_extent = traits::tolerance * (extent > 1 ? extent : 1.0);
    const double of_change = traits::tolerance_absolute + traits::tolerance_of_change * change;
    const double tolerance = of_extent < of_change ? of_extent : of_change;
    // The reach, a power of two of raw Q16.16 at least the curve's: |p| ≤ 1 (about: between the
    // probes it may go a little beyond, well inside Q3.29's ±4).
    int reach_bits = 0;
    while (reach_bits < 32 && static_cast<double>(std::uint64_t{1} << reach_bits) < reach * 65536.0) {
        ++reach_bits;
    }
    fit.reach_shift = static_cast<std::int8_t>(29 - reach_bits);
    const double unit = static_cast<double>(std::uint64_t{1} << reach_bits) / 65536.0;
    // The time ratio: span·2^shift in (2^31, 2^32], scale = ⌊2^(63 − shift)/span⌋ < 2^32.
    int shift = 0;
    while ((static_cast<std::uint64_t>(span) << (shift + 1)) <= (std::uint64_t{1} << 32)) {
        ++shift;
    }
    const detail::udiv_result q = detail::udiv64_32(std::uint64_t{1} << (63 - shift), static_cast<std::uint32_t>(span));
    if (q.overflow) {
        return 0;
    }
    fit.ratio_scale = q.quotient;
    fit.ratio_shift = static_cast<std::uint8_t>(shift);
    fit.pieces = pieces;
    for (auto& c : fit.cell_piece) {
        c = scalar_fit<q16_16>::exact_cell;
    }

    // Dyadic parts, depth first and left to right: (level, index) covers cells [index, index
    // + 1)·2^(cell_bits − level).
    struct part {
        int level, index;
    };
    part stack[cell_bits + 2];
    int depth = 0;
    stack[depth++] = {0, 0};
    unsigned used = 0;
    while (depth > 0) {
        const part at = stack[--depth];
        const int width = 1 << (cell_bits - at.level);
        const int first = at.index * width, last = first + width;
        if (used >= room || used >= scalar_fit<q16_16>::exact_cell) {
            return 0;
        }
        scalar_fit_piece& piece = pieces[used];
        piece.level = static_cast<std::uint8_t>(at.level);
        double at_nodes[traits::degree + 1], mono[traits::degree + 1];
        for (int k = 0; k < nodes; ++k) {
            const double u = detail::chebyshev_node(k, nodes);
            at_nodes[k] = (curve.at(sp * (first + width * (u + 1) / 2) / cells) - v0) / unit;
        }
        detail::chebyshev_interpolant(at_nodes, nodes, mono);
        double sum = 0; // Σ|c_i| bounds every Horner partial sum for |u| ≤ 1
        for (int k = 0; k < nodes; ++k) {
            sum += mono[k] < 0 ? -mono[k] : mono[k];
        }
        bool passed = sum < 3.5 && fits_in_32_bits(sum, v0_raw, fit.reach_shift); // Q3.29 holds ±4
        for (int k = 0; k <= traits::degree; ++k) {
            piece.c[k] =
                passed && k < nodes ? static_cast<std::int32_t>(mono[k] * 536870912.0 + (mono[k] < 0 ? -0.5 : 0.5)) : 0;
        }
        for (int c = first; c < last; ++c) {
            fit.cell_piece[c] = passed ? static_cast<std::uint8_t>(used) : scalar_fit<q16_16>::exact_cell;
        }
        // Certified through the sampler itself, at the checks that land on this part.
        for (int i = 0; passed && i < checks; ++i) {
            const std::uint32_t elapsed = check_time(span, first, last, i, checks);
            const int c = cell_of(fit, elapsed);
            passed = c < first || c >= last || within(curve, fit, v0_raw, elapsed, tolerance);
        }
        if (passed) {
            ++used;
            continue;
        }
        for (int c = first; c < last; ++c) {
            fit.cell_piece[c] = scalar_fit<q16_16>::exact_cell;
        }
        if (at.level < cell_bits) { // halve it: the right half below the left, done second
            stack[depth++] = {at.level + 1, 2 * at.index + 1};
            stack[depth++] = {at.level + 1, 2 * at.index};
        }
    }
    // The whole fit again, densely: a cell where any point misses goes to the exact path.
    int exact = 0;
    for (int c = 0; c < cells; ++c) {
        for (int i = 0; i < checks && fit.cell_piece[c] != scalar_fit<q16_16>::exact_cell; ++i) {
            const std::uint32_t elapsed = check_time(span, c, c + 1, i, checks);
            if (!within(curve, fit, v0_raw, elapsed, tolerance)) {
                fit.cell_piece[cell_of(fit, elapsed)] = scalar_fit<q16_16>::exact_cell;
            }
        }
        exact += fit.cell_piece[c] == scalar_fit<q16_16>::exact_cell ? 1 : 0;
    }
    // A fit that leaves most of the segment to the exact path is not worth its memory.
    return exact * 4 <= cells ? used : 0;
}

// A segment's fit: one cubic for the whole segment where that certifies everywhere (the curve
// is a cubic in time — Catmull–Rom, monotone, a Bézier with its handles at the thirds — and a
// sample then takes two multiply-adds fewer), else quintic pieces.
template <typename Curve>
unsigned fit_segment(const Curve& curve, std::int32_t v0_raw, micros span, scalar_fit<q16_16>& fit,
                     scalar_fit_piece* pieces, unsigned room) {
    const unsigned cubic = fit_segment_of_degree(curve, v0_raw, span, fit, pieces, room, 3);
    bool whole = cubic == 1;
    for (const std::uint8_t c : fit.cell_piece) {
        whole = whole && c != scalar_fit<q16_16>::exact_cell;
    }
    if (whole) {
        return cubic;
    }
    fit = {};
    return fit_segment_of_degree(curve, v0_raw, span, fit, pieces, room, scalar_fit_traits<q16_16>::degree);
}

} // namespace

template <typename V>
void fit_scalar_keys(scalar_key<V>* keys, const scalar_shape<V>* shapes, unsigned count,
                     scalar_fit_pool<V>& pool) noexcept {
    if constexpr (scalar_fit_traits<V>::enabled) {
        for (unsigned i = 0; i + 1 < count; ++i) {
            scalar_key<V>& k = keys[i];
            if (k.mode != interp::bezier && k.mode != interp::ease && k.mode != interp::catmull_rom &&
                k.mode != interp::monotone) {
                continue;
            }
            if (pool.fits_used >= pool.fit_capacity) {
                return;
            }
            scalar_fit<V>& fit = pool.fits[pool.fits_used];
            fit = {};
            const exact_segment curve = scalar_segment(keys, shapes, count, i);
            const unsigned used = fit_segment(curve, k.v.raw(), curve.span, fit, pool.pieces + pool.pieces_used,
                                              pool.piece_capacity - pool.pieces_used);
            if (used > 0) {
                pool.pieces_used += used;
                ++pool.fits_used;
                k.fit.fit = &fit;
                k.slope_shift = fixed_fitted;
                k.fast_span = fast_span_of(curve.span);
            }
        }
    } else {
        (void)keys, (void)shapes, (void)count, (void)pool;
    }
}

template <typename V>
void fit_vec3_keys(vec3_key<V>* keys, unsigned count, scalar_fit_pool<V>& pool) noexcept {
    if constexpr (scalar_fit_traits<V>::enabled) {
        // Every key's link is set here: the last key has none (which the fast path relies on:
        // a key with a fit is never its track's last, clip.cpp).
        for (unsigned i = 0; i < count; ++i) {
            keys[i].fit = {};
        }
        for (unsigned i = 0; i + 1 < count; ++i) {
            vec3_key<V>& k = keys[i];
            if (k.mode != interp::ease && k.mode != interp::catmull_rom && k.mode != interp::monotone) {
                continue;
            }
            if (pool.fits_used + 3 > pool.fit_capacity) {
                return;
            }
            // All three components or none: the sampler takes the segment whole.
            const unsigned fits_before = pool.fits_used, pieces_before = pool.pieces_used;
            for (int c = 0; c < 3; ++c) {
                scalar_fit<V>& fit = pool.fits[pool.fits_used];
                fit = {};
                const exact_segment curve = vec3_segment(keys, count, i, c);
                const unsigned used =
                    fit_segment(curve, component(k.v, c).raw(), curve.span, fit, pool.pieces + pool.pieces_used,
                                pool.piece_capacity - pool.pieces_used);
                if (used == 0) {
                    pool.fits_used = fits_before;
                    pool.pieces_used = pieces_before;
                    break;
                }
                pool.pieces_used += used;
                ++pool.fits_used;
            }
            if (pool.fits_used == fits_before + 3) {
                k.fit.fit = &pool.fits[fits_before];
            }
        }
    } else {
        (void)keys, (void)count, (void)pool;
    }
}

template <typename V>
void fit_bezier_n_keys(scalar_key<V>* keys, unsigned count, scalar_fit_pool<V>& pool) noexcept {
    if constexpr (scalar_fit_traits<V>::enabled) {
        if (count < 2) {
            return;
        }
        for (unsigned i = 0; i + 1 < count; ++i) {
            if (pool.fits_used >= pool.fit_capacity) {
                return;
            }
            bezier_n_segment<V> curve;
            curve.keys = keys;
            curve.count = count;
            curve.offset = static_cast<double>(keys[i].t - keys[0].t);
            curve.whole = static_cast<double>(keys[count - 1].t - keys[0].t);
            curve.span = keys[i + 1].t - keys[i].t;
            curve.v1 = curve.at(static_cast<double>(curve.span));
            scalar_fit<V>& fit = pool.fits[pool.fits_used];
            fit = {};
            const unsigned used = fit_segment(curve, keys[i].v.raw(), curve.span, fit, pool.pieces + pool.pieces_used,
                                              pool.piece_capacity - pool.pieces_used);
            if (used > 0) {
                pool.pieces_used += used;
                ++pool.fits_used;
                keys[i].fit.fit = &fit; // sampled from the key's value: v = v_key + 2^r·p
            }
        }
    } else {
        (void)keys, (void)count, (void)pool;
    }
}

template void fit_bezier_n_keys(scalar_key<float>*, unsigned, scalar_fit_pool<float>&) noexcept;
template void fit_bezier_n_keys(scalar_key<double>*, unsigned, scalar_fit_pool<double>&) noexcept;
template void fit_bezier_n_keys(scalar_key<q16_16>*, unsigned, scalar_fit_pool<q16_16>&) noexcept;

template void fit_vec3_keys(vec3_key<float>*, unsigned, scalar_fit_pool<float>&) noexcept;
template void fit_vec3_keys(vec3_key<double>*, unsigned, scalar_fit_pool<double>&) noexcept;
template void fit_vec3_keys(vec3_key<q16_16>*, unsigned, scalar_fit_pool<q16_16>&) noexcept;

template void fit_scalar_keys(scalar_key<float>*, const scalar_shape<float>*, unsigned,
                              scalar_fit_pool<float>&) noexcept;
template void fit_scalar_keys(scalar_key<double>*, const scalar_shape<double>*, unsigned,
                              scalar_fit_pool<double>&) noexcept;
template void fit_scalar_keys(scalar_key<q16_16>*, const scalar_shape<q16_16>*, unsigned,
                              scalar_fit_pool<q16_16>&) noexcept;

} // namespace kr::core
