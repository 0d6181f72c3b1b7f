// Turns a validated show into the core's key arrays for one number type (float, double or
// q16_16 with Q3.29 rotations), owned by a clip_storage and viewed by a core::clip_view.
#pragma once

#include <string>
#include <vector>

#include "kr/core/tracks/clip.hpp"
#include "kr/formats/show/show_model.hpp"

namespace kr::show {

template <typename V>
struct clip_storage {
    std::vector<std::string> names;
    std::vector<core::track_desc> tracks;
    std::vector<core::scalar_key<V>> scalar_keys;
    std::vector<core::scalar_shape<V>> scalar_shapes;
    std::vector<core::vec3_key<V>> vec3_keys;
    std::vector<core::quat_key<core::unit_t<V>>> quat_keys;

    [[nodiscard]] core::clip_view<V> view() const { return {tracks, scalar_keys, scalar_shapes, vec3_keys, quat_keys}; }
};

template <typename V>
[[nodiscard]] clip_storage<V> build_clip(const show_model& show);

} // namespace kr::show
