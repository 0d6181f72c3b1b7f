// Optional real-time settings for the player's process: lock all memory (no page faults in the
// tick) and run under SCHED_FIFO. Both need privileges (root, CAP_SYS_NICE / CAP_IPC_LOCK, or
// rtprio/memlock limits); without them keyrig warns and plays on with normal scheduling.
#pragma once

#include <string>

namespace kr::hal::posix {

struct realtime_result {
    bool memory_locked = false;
    bool fifo = false;
    std::string warning; ///< empty when both took effect
};

/// mlockall(MCL_CURRENT | MCL_FUTURE), then SCHED_FIFO at `priority` (1…99) for the calling thread.
[[nodiscard]] realtime_result enable_realtime(int priority);

} // namespace kr::hal::posix
