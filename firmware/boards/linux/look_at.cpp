#include "kr/firmware/boards/linux/look_at.hpp"

#define GLM_ENABLE_EXPERIMENTAL
#include <glm/geometric.hpp>
#include <glm/gtx/quaternion.hpp>

#include "kr/firmware/boards/linux/glm_interop.hpp"

namespace kr::player {
namespace {

int axis_index(char axis) noexcept { return axis == 'X' ? 0 : (axis == 'Y' ? 1 : 2); }

glm::dvec3 unit_axis(int i) noexcept {
    glm::dvec3 e(0.0);
    e[i] = 1.0;
    return e;
}

/// The head looks along the axis that is neither pan's nor tilt's (docs/rig-format.md).
glm::dvec3 forward_axis(const rig::output_model& o) noexcept {
    return unit_axis(3 - axis_index(o.pan_axis) - axis_index(o.tilt_axis));
}

glm::dquat mount_rotation(const rig::output_model& o) noexcept {
    const auto& r = o.mount_rotation;
    return glm::normalize(glm::dquat(r[0], r[1], r[2], r[3]));
}

} // namespace

std::optional<core::quat<double>> look_at_orientation(const rig::output_model& o, const core::vec3<double>& point,
                                                      point_frame frame) {
    glm::dvec3 local = to_glm(point);
    if (frame == point_frame::room) {
        const glm::dvec3 pivot(o.mount_position[0], o.mount_position[1], o.mount_position[2]);
        local = glm::inverse(mount_rotation(o)) * (local - pivot);
    }
    if (!(glm::length(local) > 1e-6)) {
        return std::nullopt;
    }
    return from_glm(glm::rotation(forward_axis(o), glm::normalize(local)));
}

} // namespace kr::player
