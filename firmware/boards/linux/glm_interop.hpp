// kr::core's vectors and quaternions to GLM's and back, for the host-side geometry that uses
// GLM (look_at.hpp). Both store a quaternion's parts by name; GLM's constructor takes w first,
// as kr::core's aggregate does — no reordering hides here, but spelling it once keeps it so.
#pragma once

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "kr/core/geometry/quat.hpp"
#include "kr/core/geometry/vec3.hpp"

namespace kr::player {

[[nodiscard]] inline glm::dvec3 to_glm(const core::vec3<double>& v) noexcept { return {v.x, v.y, v.z}; }
[[nodiscard]] inline core::vec3<double> from_glm(const glm::dvec3& v) noexcept { return {v.x, v.y, v.z}; }
[[nodiscard]] inline glm::dquat to_glm(const core::quat<double>& q) noexcept { return {q.w, q.x, q.y, q.z}; }
[[nodiscard]] inline core::quat<double> from_glm(const glm::dquat& q) noexcept { return {q.w, q.x, q.y, q.z}; }

} // namespace kr::player
