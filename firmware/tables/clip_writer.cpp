#include "kr/firmware/tables/clip_writer.hpp"

#include <algorithm>
#include <string>

#include "kr/firmware/tables/cpp_text.hpp"

namespace kr::tables {
namespace {

using core::q16_16;
using core::q3_29;

const char* interp_name(core::interp m) {
    switch (m) {
    case core::interp::step: return "step";
    case core::interp::nearest: return "nearest";
    case core::interp::linear: return "linear";
    case core::interp::bezier: return "bezier";
    case core::interp::bezier_n: return "bezier_n";
    case core::interp::components: return "components";
    case core::interp::catmull_rom: return "catmull_rom";
    case core::interp::monotone: return "monotone";
    case core::interp::ease: return "ease";
    case core::interp::slerp: return "slerp";
    case core::interp::nlerp: return "nlerp";
    }
    return "linear";
}

const char* ease_type_name(core::ease_type t) {
    static const char* names[] = {"sine", "quad", "cubic", "quart",  "quint",
                                  "expo", "circ", "back",  "bounce", "elastic"};
    return names[static_cast<int>(t)];
}
const char* ease_mode_name(core::ease_mode m) {
    static const char* names[] = {"in", "out", "in_out"};
    return names[static_cast<int>(m)];
}
const char* channel_type_name(core::channel_type t) {
    static const char* names[] = {"scalar", "vec3", "quat"};
    return names[static_cast<int>(t)];
}

std::string v16(q16_16 v) { return "V::from_raw(" + std::to_string(v.raw()) + ")"; }
std::string u29(q3_29 v) { return "U::from_raw(" + std::to_string(v.raw()) + ")"; }
std::string us(core::micros t) { return t == INT64_MAX ? std::string("INT64_MAX") : std::to_string(t) + "LL"; }
// A key's fast span, as the target's width takes it (keys.hpp: 32 bits on a 32-bit target).
std::string fast_span(core::fast_time span) {
    return span == core::fast_span_end ? std::string("::kr::core::fast_span_end")
                                       : "::kr::core::fast_span_of(" + std::to_string(span) + "LL)";
}
// A Catmull–Rom segment's certified fit (raw Q3.29 coefficients).
void write_quat_fit(std::ostream& o, const core::quat_fit<q3_29>& fit) {
    o << "{{";
    for (const auto& piece : fit.coef) {
        o << "{";
        for (const auto& component : piece) {
            o << "{";
            for (const q3_29 c : component) {
                o << u29(c) << ", ";
            }
            o << "}, ";
        }
        o << "}, ";
    }
    o << "}, " << fit.ratio_scale << "u, " << static_cast<int>(fit.ratio_shift) << ", true}";
}
std::string mode(core::interp m) { return std::string("::kr::core::interp::") + interp_name(m); }
const char* elastic_style_name(core::elastic_style s) {
    switch (s) {
    case core::elastic_style::penner: return "penner";
    case core::elastic_style::blender: return "blender";
    case core::elastic_style::blender_swing: return "blender_swing";
    }
    return "penner";
}
std::string ease(const core::ease_spec<q3_29>& e) {
    return std::string("{::kr::core::ease_type::") + ease_type_name(e.type) +
           ", ::kr::core::ease_mode::" + ease_mode_name(e.mode) + ", " + u29(e.back) + ", " + u29(e.amplitude) + ", " +
           u29(e.period) + ", ::kr::core::elastic_style::" + elastic_style_name(e.style) + ", " +
           std::to_string(e.scale_log2) + ", " + std::to_string(e.period_log2) + "}";
}

} // namespace

void write_clip(std::ostream& o, const show::clip_storage<q16_16>& clip, core::micros show_end) {
    o << "inline constexpr const char* channel_names[] = {";
    for (std::size_t i = 0; i < clip.names.size(); ++i) {
        o << (i ? ", " : "") << string_literal(clip.names[i]);
    }
    o << "};\n\n";
    o << "inline constexpr ::kr::core::track_desc tracks[] = {\n";
    for (const auto& d : clip.tracks) {
        o << "    {::kr::core::channel_type::" << channel_type_name(d.type) << ", " << mode(d.channel_mode) << ", "
          << d.first_key << "u, " << d.key_count
          << "u, ::kr::core::extrapolation::" << (d.extend == core::extrapolation::linear ? "linear" : "constant")
          << "},\n";
    }
    o << "};\ninline constexpr unsigned track_count = " << clip.tracks.size() << ";\n\n";
    // Arrays never empty (C++ has no zero-length arrays): a placeholder entry no track refers to.
    // The fitted scalar segments' pieces and fits (the clip keeps both in key order).
    std::size_t scalar_fits = 0, pieces = 0;
    for (const auto& k : clip.scalar_keys) {
        if (k.fit.fit != nullptr) {
            const auto f = static_cast<std::size_t>(k.fit.fit - clip.scalar_fits.data());
            scalar_fits = std::max(scalar_fits, f + 1);
        }
    }
    for (const auto& k : clip.vec3_keys) {
        if (k.fit.fit != nullptr) { // x, y and z, one after another
            const auto f = static_cast<std::size_t>(k.fit.fit - clip.scalar_fits.data());
            scalar_fits = std::max(scalar_fits, f + 3);
        }
    }
    for (std::size_t f = 0; f < scalar_fits; ++f) {
        std::size_t end = 0;
        for (const std::uint8_t c : clip.scalar_fits[f].cell_piece) {
            end = c == core::scalar_fit<q16_16>::exact_cell ? end : std::max<std::size_t>(end, c + 1u);
        }
        pieces = std::max(pieces,
                          static_cast<std::size_t>(clip.scalar_fits[f].pieces - clip.scalar_fit_pieces.data()) + end);
    }
    o << "inline constexpr ::kr::core::scalar_fit_piece scalar_fit_pieces[] = {\n";
    for (std::size_t i = 0; i < pieces; ++i) {
        const auto& p = clip.scalar_fit_pieces[i];
        o << "    {{";
        for (const std::int32_t c : p.c) {
            o << c << ", ";
        }
        o << "}, " << static_cast<int>(p.level) << "},\n";
    }
    if (pieces == 0) {
        o << "    {},\n";
    }
    o << "};\ninline constexpr ::kr::core::scalar_fit<V> scalar_fits[] = {\n";
    for (std::size_t f = 0; f < scalar_fits; ++f) {
        const auto& fit = clip.scalar_fits[f];
        o << "    {&scalar_fit_pieces[" << (fit.pieces - clip.scalar_fit_pieces.data()) << "], " << fit.ratio_scale
          << "u, " << static_cast<int>(fit.ratio_shift) << ", " << static_cast<int>(fit.reach_shift) << ", {";
        for (const std::uint8_t c : fit.cell_piece) {
            o << static_cast<int>(c) << ", ";
        }
        o << "}, " << static_cast<int>(fit.degree) << "},\n";
    }
    if (scalar_fits == 0) {
        o << "    {},\n";
    }
    o << "};\ninline constexpr ::kr::core::scalar_key<V> scalar_keys[] = {\n";
    for (const auto& k : clip.scalar_keys) {
        o << "    {" << us(k.t) << ", " << fast_span(k.fast_span) << ", " << v16(k.v) << ", " << v16(k.slope) << ", "
          << mode(k.mode) << ", " << static_cast<int>(k.slope_shift) << ", {";
        if (k.fit.fit != nullptr) {
            o << "&scalar_fits[" << (k.fit.fit - clip.scalar_fits.data()) << "]";
        }
        o << "}},\n";
    }
    if (clip.scalar_keys.empty()) {
        o << "    {},\n";
    }
    o << "};\ninline constexpr ::kr::core::scalar_shape<V> scalar_shapes[] = {\n";
    for (const auto& s : clip.scalar_shapes) {
        const auto& b = s.bez;
        o << "    {" << us(s.in_dt) << ", " << v16(s.in_dv) << ", " << us(s.out_dt) << ", " << v16(s.out_dv) << ", "
          << ease(s.ease) << ", {" << u29(b.x1) << ", " << u29(b.x2) << ", " << v16(b.y0) << ", " << v16(b.y1) << ", "
          << v16(b.y2) << ", " << v16(b.y3) << ", {}}},\n";
    }
    if (clip.scalar_shapes.empty()) {
        o << "    {},\n";
    }
    o << "};\ninline constexpr ::kr::core::vec3_key<V> vec3_keys[] = {\n";
    for (const auto& k : clip.vec3_keys) {
        o << "    {" << us(k.t) << ", {" << v16(k.v.x) << ", " << v16(k.v.y) << ", " << v16(k.v.z) << "}, "
          << mode(k.mode) << ", " << ease(k.ease) << ", {";
        if (k.fit.fit != nullptr) {
            o << "&scalar_fits[" << (k.fit.fit - clip.scalar_fits.data()) << "]";
        }
        o << "}},\n";
    }
    if (clip.vec3_keys.empty()) {
        o << "    {},\n";
    }
    // The certified fits the Catmull–Rom segments point at (the clip keeps them in key order).
    std::size_t fits = 0;
    for (const auto& k : clip.quat_keys) {
        if (k.fit != nullptr) {
            fits = std::max(fits, static_cast<std::size_t>(k.fit - clip.quat_fits.data()) + 1);
        }
    }
    o << "};\ninline constexpr ::kr::core::quat_fit<U> quat_fits[] = {\n";
    for (std::size_t i = 0; i < fits; ++i) {
        o << "    ";
        write_quat_fit(o, clip.quat_fits[i]);
        o << ",\n";
    }
    if (fits == 0) {
        o << "    {},\n";
    }
    o << "};\ninline constexpr ::kr::core::quat_key<U> quat_keys[] = {\n";
    for (const auto& k : clip.quat_keys) {
        o << "    {" << us(k.t) << ", {" << u29(k.q.w) << ", " << u29(k.q.x) << ", " << u29(k.q.y) << ", " << u29(k.q.z)
          << "}, " << mode(k.mode) << ", {" << u29(k.arc.omega) << ", " << u29(k.arc.sin_omega) << ", "
          << u29(k.arc.cos_omega) << ", " << (k.arc.flip ? "true" : "false") << "}, ";
        if (k.fit != nullptr) {
            o << "&quat_fits[" << (k.fit - clip.quat_fits.data()) << "]";
        } else {
            o << "nullptr";
        }
        o << "},\n";
    }
    if (clip.quat_keys.empty()) {
        o << "    {},\n";
    }
    o << "};\n\n/// The clip, ready for ::kr::core::sample_clip.\n"
      << "inline constexpr ::kr::core::clip_view<V> view() {\n"
      << "    return {tracks, {scalar_keys, " << clip.scalar_keys.size() << "}, {scalar_shapes, "
      << clip.scalar_shapes.size() << "}, {vec3_keys, " << clip.vec3_keys.size() << "}, {quat_keys, "
      << clip.quat_keys.size() << "}};\n}\n\n";
    o << "/// The show's last key time, µs: where it ends.\ninline constexpr ::kr::core::micros show_end = "
      << us(show_end) << ";\n\n";
}

} // namespace kr::tables
