// Turning one tick's register and coil values into as few Modbus requests as possible: per unit,
// contiguous addresses merge into one FC16 (write multiple registers, at most 123 per request)
// or FC15 (write multiple coils, at most 1968 per request) request.
//
// The planner works on caller-owned storage so that the I/O worker can reuse it every frame.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace kr::hal::modbus {

/// Protocol limits (Modbus application protocol v1.1b3, FC16 and FC15).
inline constexpr std::size_t max_registers_per_request = 123;
inline constexpr std::size_t max_coils_per_request = 1968;

struct register_value {
    std::uint8_t unit = 0;
    std::uint16_t address = 0;
    std::uint16_t value = 0;
};

struct coil_value {
    std::uint8_t unit = 0;
    std::uint16_t address = 0;
    bool value = false;
};

/// One request: `count` consecutive values starting at `address` on `unit`; the values are
/// `first .. first + count` of the sorted input.
struct request {
    std::uint8_t unit = 0;
    std::uint16_t address = 0;
    std::size_t first = 0;
    std::size_t count = 0;
};

namespace detail {

template <typename Value>
void plan(std::vector<Value>& values, std::size_t max_per_request, std::vector<request>& out) {
    out.clear();
    std::sort(values.begin(), values.end(), [](const Value& a, const Value& b) {
        return a.unit != b.unit ? a.unit < b.unit : a.address < b.address;
    });
    for (std::size_t i = 0; i < values.size();) {
        request r{values[i].unit, values[i].address, i, 1};
        std::size_t j = i + 1;
        while (j < values.size() && values[j].unit == r.unit &&
               values[j].address == static_cast<std::uint32_t>(r.address) + r.count && r.count < max_per_request) {
            ++r.count;
            ++j;
        }
        out.push_back(r);
        i = j;
    }
}

} // namespace detail

/// Sorts `values` by unit and address and fills `out` with the fewest FC16 requests.
/// Precondition: no (unit, address) appears twice (rig validation guarantees it).
inline void plan_register_requests(std::vector<register_value>& values, std::vector<request>& out) {
    detail::plan(values, max_registers_per_request, out);
}

/// The same for coils (FC15).
inline void plan_coil_requests(std::vector<coil_value>& values, std::vector<request>& out) {
    detail::plan(values, max_coils_per_request, out);
}

} // namespace kr::hal::modbus
