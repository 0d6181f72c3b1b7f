// Scripted faults for simulated devices: "from t1 to t2, every write answers <status>". A
// simulated device asks its script before each operation; outside every window it succeeds.
#pragma once

#include <vector>

#include "kr/core/time.hpp"
#include "kr/hal/status.hpp"

namespace kr::hal::sim {

struct fault_window {
    core::micros from = 0;
    core::micros to = 0; ///< exclusive
    status result = status::timeout;
};

class fault_script {
public:
    /// Adds a window [from, to) in which operations return `result` (timeout, disconnected,
    /// exception_reply, io_error, …). Windows may overlap; the first added wins.
    void add(core::micros from, core::micros to, status result) { m_windows.push_back({from, to, result}); }

    /// What an operation at time t returns.
    [[nodiscard]] status at(core::micros t) const noexcept {
        for (const fault_window& w : m_windows) {
            if (t >= w.from && t < w.to) {
                return w.result;
            }
        }
        return status::ok;
    }

private:
    std::vector<fault_window> m_windows;
};

} // namespace kr::hal::sim
