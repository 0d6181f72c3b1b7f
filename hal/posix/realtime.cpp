#include "kr/hal/posix/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace kr::hal::posix {

realtime_result enable_realtime(int priority) {
    realtime_result r;
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
        r.memory_locked = true;
    } else {
        r.warning += std::string("cannot lock memory (mlockall: ") + std::strerror(errno) +
                     "; raise the memlock limit or run with CAP_IPC_LOCK)";
    }
    sched_param param{};
    param.sched_priority = priority;
    const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    if (e == 0) {
        r.fifo = true;
    } else {
        if (!r.warning.empty()) {
            r.warning += "; ";
        }
        r.warning += std::string("cannot use SCHED_FIFO priority ") + std::to_string(priority) + " (" +
                     std::strerror(e) + "; run as root, with CAP_SYS_NICE, or an rtprio limit)";
    }
    return r;
}

} // namespace kr::hal::posix
