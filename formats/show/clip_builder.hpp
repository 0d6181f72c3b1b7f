// Turns a validated show into the core's key arrays for one number type (float, double or
// q16_16 with Q3.29 rotations), owned by a clip_storage and viewed by a core::clip_view.
#pragma once

#include <string>
#include <vector>

#include "kr/core/tracks/clip.hpp"
#include "kr/formats/show/show_model.hpp"

namespace kr::show {

/// The Bézier segments of a show that get an inverse table (core/curves/bezier.hpp: 2.5 KiB
/// each in double, so 10 MiB at most); segments past it are sampled by the careful solver, to
/// the same tolerance, a few times slower.
inline constexpr std::size_t max_bezier_tables = 4096;
/// The quaternion Catmull–Rom segments of a show that get a certified fit (core/curves/
/// quat_fit.hpp: 768 bytes each in double, 6 MiB at most, and the fitting is most of a large
/// show's load time); segments past it are sampled through the exact pyramid, slower.
inline constexpr std::size_t max_quat_fits = 8192;

/// The scalar segments of a fixed-point show (Bézier, ease, Catmull–Rom) that get a certified
/// fit (core/curves/scalar_fit.hpp: 56 bytes and up to 32 pieces of 28 bytes each); segments
/// past it are sampled exactly, slower.
inline constexpr std::size_t max_scalar_fits = 4096;

/// Move-only: the Bézier segments in scalar_shapes point into bezier_tables, the quaternion keys
/// into quat_fits, the fitted scalar keys into scalar_fits and those into scalar_fit_pieces.
template <typename V>
struct clip_storage {
    clip_storage() = default;
    clip_storage(clip_storage&&) noexcept = default;
    clip_storage& operator=(clip_storage&&) noexcept = default;
    clip_storage(const clip_storage&) = delete;
    clip_storage& operator=(const clip_storage&) = delete;

    std::vector<std::string> names;
    std::vector<core::track_desc> tracks;
    std::vector<core::scalar_key<V>> scalar_keys;
    std::vector<core::scalar_shape<V>> scalar_shapes;
    std::vector<core::vec3_key<V>> vec3_keys;
    std::vector<core::quat_key<core::unit_t<V>>> quat_keys;
    std::vector<core::bezier_inverse_table<core::unit_t<V>>> bezier_tables; ///< sized once, never grown
    std::vector<core::quat_fit<core::unit_t<V>>> quat_fits;                 ///< sized once, never grown
    std::vector<core::scalar_fit<V>> scalar_fits;                           ///< sized once, never grown
    std::vector<core::scalar_fit_piece> scalar_fit_pieces;                  ///< sized once, never grown

    [[nodiscard]] core::clip_view<V> view() const { return {tracks, scalar_keys, scalar_shapes, vec3_keys, quat_keys}; }
};

/// How build_clip prepares a clip.
struct clip_options {
    /// Certified fits (docs/math.md): fixed point's scalar segments and rotations, the
    /// quaternion Catmull–Rom segments in floating point. false: every segment samples its
    /// exact path — slower, but a microcontroller's flash holds no fits (`keyrig compile
    /// --no-fits`, and `--no-fits` on `keyrig sim`, `sample` and `play` to match it).
    bool fits = true;
};

template <typename V>
[[nodiscard]] clip_storage<V> build_clip(const show_model& show, const clip_options& options = {});

} // namespace kr::show
