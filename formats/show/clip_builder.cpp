#include "kr/formats/show/clip_builder.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "kr/core/curves/bezier.hpp"
#include "kr/core/number/fixed.hpp"
#include "kr/core/time.hpp"

namespace kr::show {
namespace {

template <typename U>
core::ease_spec<U> to_spec(const ease_model& e) {
    return core::make_ease_spec<U>(e.type, e.mode, e.back, e.amplitude, e.period, e.style);
}

// Linear extrapolation goes on along a direction (dt, dv) kept in the first key's in handle and
// the last key's out handle (which no segment uses). The direction is Blender's: by the end
// key's own interpolation — step holds, linear continues the end segment's slope (the core
// takes it from the two keys, whose change no handle may hold), anything else follows the
// key's handle (the auto handles of an end key are flat: it holds).
template <typename Shape>
void prepare_extrapolation(const channel_model& ch, Shape* shapes) {
    using V = decltype(shapes[0].in_dv);
    const std::size_t n = ch.keys.size();
    // A handle's direction, lengthened to a second (or to what the value range holds): the
    // slope survives the handle's time being rounded to whole µs (a 0.4-frame handle's would be
    // off by 1e-5, and the line by that much per unit of distance).
    auto along_handle = [](core::micros& dt, V& dv, const std::array<double, 2>& handle) {
        if (handle[0] == 0) {
            dt = 0;
            dv = V{};
            return;
        }
        const double slope = handle[1] / handle[0];
        const double reach = std::min(1.0, 30000.0 / std::max(std::abs(slope), 1e-300));
        dt = core::micros_from_seconds(handle[0] < 0 ? -reach : reach);
        dv = core::from_double<V>(slope * static_cast<double>(dt) / 1e6);
    };
    if (n < 2) {
        // One key: a linear (or step) one holds; any other follows its own handles, as Blender
        // extrapolates a lone BEZIER key (slope co − handle_left before it, handle_right − co after).
        const core::interp m = ch.keys[0].mode;
        if (m == core::interp::linear || m == core::interp::step || m == core::interp::nearest) {
            shapes[0].in_dt = shapes[0].out_dt = 0;
        } else {
            along_handle(shapes[0].in_dt, shapes[0].in_dv, ch.keys[0].in);
            along_handle(shapes[0].out_dt, shapes[0].out_dv, ch.keys[0].out);
        }
        return;
    }
    const key_model& first = ch.keys[0];
    const key_model& last = ch.keys[n - 1];
    auto set = [](core::micros& dt, V& dv, double seconds, double value) {
        dt = core::micros_from_seconds(seconds);
        dv = core::from_double<V>(value);
    };
    switch (first.mode) {
    case core::interp::step:
    case core::interp::nearest: set(shapes[0].in_dt, shapes[0].in_dv, 0, 0); break;
    case core::interp::linear: break; // the core takes the end segment's slope from the keys
    default: along_handle(shapes[0].in_dt, shapes[0].in_dv, first.in); break;
    }
    switch (last.mode) {
    case core::interp::step:
    case core::interp::nearest: set(shapes[n - 1].out_dt, shapes[n - 1].out_dv, 0, 0); break;
    case core::interp::linear: break;
    default: along_handle(shapes[n - 1].out_dt, shapes[n - 1].out_dv, last.out); break;
    }
}

// An automatic handle reaches as far as its neighbouring key's value, so its change (key to
// control point) can be twice the value range, which a fixed-point handle cannot hold (the
// control point itself is in range: the loader checks). Such segments get their control points
// from the double segment instead of from the saturated handles.
template <typename Shape>
void control_points_beyond_handles(const channel_model& ch, Shape* shapes) {
    using V = decltype(shapes[0].in_dv);
    const double most = core::to_double(V::max());
    for (std::size_t i = 0; i + 1 < ch.keys.size(); ++i) {
        const key_model& a = ch.keys[i];
        const key_model& b = ch.keys[i + 1];
        if (a.mode != core::interp::bezier || (std::abs(a.out[1]) <= most && std::abs(b.in[1]) <= most)) {
            continue;
        }
        const auto exact = core::make_bezier_segment<double>(
            core::micros_from_seconds(a.t), a.v[0], core::micros_from_seconds(a.out[0]), a.out[1],
            core::micros_from_seconds(b.t), b.v[0], core::micros_from_seconds(b.in[0]), b.in[1]);
        shapes[i].bez.y1 = core::from_double<V>(exact.y1);
        shapes[i].bez.y2 = core::from_double<V>(exact.y2);
    }
}

} // namespace

template <typename V>
clip_storage<V> build_clip(const show_model& show, const clip_options& options) {
    using U = core::unit_t<V>;
    using core::from_double;
    using core::micros_from_seconds;
    clip_storage<V> clip;
    // Every array sized once: no growth (a copy at twice the size) while a large show loads.
    std::size_t counts[3] = {};
    std::size_t bezier_segments = 0, catmull_rom_segments = 0, fit_candidates = 0;
    for (const channel_model& ch : show.channels) {
        counts[static_cast<std::size_t>(ch.type)] += ch.keys.size();
        for (std::size_t i = 0; i + 1 < ch.keys.size(); ++i) {
            const core::interp m = ch.keys[i].mode;
            bezier_segments += ch.type == core::channel_type::scalar && m == core::interp::bezier ? 1 : 0;
            // Rotation segments with fits: Catmull–Rom ones, and slerp ones in fixed point.
            catmull_rom_segments +=
                ch.type == core::channel_type::quat &&
                        (m == core::interp::catmull_rom || (core::is_fixed_v<V> && m == core::interp::slerp))
                    ? 1
                    : 0;
            const bool curved =
                m == core::interp::ease || m == core::interp::catmull_rom || m == core::interp::monotone;
            if (ch.type == core::channel_type::scalar && ch.mode == core::interp::bezier_n) {
                fit_candidates += 1; // every segment of the one curve
            } else if (ch.type == core::channel_type::scalar) {
                fit_candidates += curved || m == core::interp::bezier ? 1 : 0;
            } else if (ch.type == core::channel_type::vec3) {
                fit_candidates += curved ? 3 : 0; // one fit per component
            }
        }
    }
    clip.tracks.reserve(show.channels.size());
    clip.scalar_keys.reserve(counts[0]);
    clip.scalar_shapes.reserve(counts[0]);
    clip.vec3_keys.reserve(counts[1]);
    clip.quat_keys.reserve(counts[2]);
    if constexpr (core::bezier_has_tables<V>) {
        clip.bezier_tables.resize(std::min(bezier_segments, max_bezier_tables));
    }
    if (!options.fits) {
        catmull_rom_segments = fit_candidates = 0; // no room for fits: every segment samples exactly
    }
    if constexpr (core::quat_fit_traits<U>::enabled) {
        clip.quat_fits.resize(std::min(catmull_rom_segments, max_quat_fits));
    }
    core::scalar_fit_pool<V> scalar_pool;
    if constexpr (core::scalar_fit_traits<V>::enabled) {
        clip.scalar_fits.resize(std::min(fit_candidates, max_scalar_fits));
        clip.scalar_fit_pieces.resize(clip.scalar_fits.size() * core::scalar_fit_max_pieces);
        scalar_pool = {clip.scalar_fits.data(), static_cast<unsigned>(clip.scalar_fits.size()),
                       clip.scalar_fit_pieces.data(), static_cast<unsigned>(clip.scalar_fit_pieces.size())};
    }
    std::size_t tables_used = 0, fits_used = 0;
    for (const channel_model& ch : show.channels) {
        core::track_desc d;
        d.type = ch.type;
        d.channel_mode = ch.mode;
        d.key_count = static_cast<std::uint32_t>(ch.keys.size());
        switch (ch.type) {
        case core::channel_type::scalar:
            d.first_key = static_cast<std::uint32_t>(clip.scalar_keys.size());
            for (const key_model& k : ch.keys) {
                core::scalar_key<V> key;
                key.t = micros_from_seconds(k.t);
                key.v = from_double<V>(k.v[0]);
                key.mode = k.mode;
                core::scalar_shape<V> shape;
                shape.in_dt = micros_from_seconds(k.in[0]);
                shape.in_dv = from_double<V>(k.in[1]);
                shape.out_dt = micros_from_seconds(k.out[0]);
                shape.out_dv = from_double<V>(k.out[1]);
                shape.ease = to_spec<U>(k.ease);
                clip.scalar_keys.push_back(key);
                clip.scalar_shapes.push_back(shape);
            }
            tables_used += core::prepare_scalar_keys(clip.scalar_keys.data() + d.first_key,
                                                     clip.scalar_shapes.data() + d.first_key, d.key_count,
                                                     clip.bezier_tables.data() + tables_used,
                                                     static_cast<unsigned>(clip.bezier_tables.size() - tables_used));
            if constexpr (core::is_fixed_v<V>) {
                control_points_beyond_handles(ch, clip.scalar_shapes.data() + d.first_key);
            }
            d.extend = ch.extend;
            if (ch.extend == core::extrapolation::linear) {
                prepare_extrapolation(ch, clip.scalar_shapes.data() + d.first_key);
            }
            if (ch.mode != core::interp::bezier_n) {
                core::fit_scalar_keys(clip.scalar_keys.data() + d.first_key, clip.scalar_shapes.data() + d.first_key,
                                      d.key_count, scalar_pool);
            } else { // one curve of all the keys, fitted segment by segment
                core::fit_bezier_n_keys(clip.scalar_keys.data() + d.first_key, d.key_count, scalar_pool);
            }
            break;
        case core::channel_type::vec3:
            d.first_key = static_cast<std::uint32_t>(clip.vec3_keys.size());
            for (const key_model& k : ch.keys) {
                core::vec3_key<V> key;
                key.t = micros_from_seconds(k.t);
                key.v = {from_double<V>(k.v[0]), from_double<V>(k.v[1]), from_double<V>(k.v[2])};
                key.mode = k.mode;
                key.ease = to_spec<U>(k.ease);
                clip.vec3_keys.push_back(key);
            }
            core::fit_vec3_keys(clip.vec3_keys.data() + d.first_key, d.key_count, scalar_pool);
            break;
        case core::channel_type::quat: {
            if (ch.mode == core::interp::components) {
                d.first_key = static_cast<std::uint32_t>(ch.components_first); // a track index
                d.key_count = 0;
                break;
            }
            d.first_key = static_cast<std::uint32_t>(clip.quat_keys.size());
            for (const key_model& k : ch.keys) {
                core::quat_key<U> key;
                key.t = micros_from_seconds(k.t);
                key.q = core::normalized(core::quat<U>{from_double<U>(k.q[0]), from_double<U>(k.q[1]),
                                                       from_double<U>(k.q[2]), from_double<U>(k.q[3])});
                key.mode = k.mode;
                clip.quat_keys.push_back(key);
            }
            fits_used += core::prepare_quat_keys(clip.quat_keys.data() + d.first_key, d.key_count,
                                                 clip.quat_fits.data() + fits_used,
                                                 static_cast<unsigned>(clip.quat_fits.size() - fits_used));
            break;
        }
        }
        clip.names.push_back(ch.name);
        clip.tracks.push_back(d);
    }
    return clip;
}

template clip_storage<float> build_clip<float>(const show_model&, const clip_options&);
template clip_storage<double> build_clip<double>(const show_model&, const clip_options&);
template clip_storage<core::q16_16> build_clip<core::q16_16>(const show_model&, const clip_options&);

} // namespace kr::show
