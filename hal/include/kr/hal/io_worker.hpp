// The thread of an I/O worker (Modbus, PCA9685): it runs the owner's step until stopped; a step
// that had nothing to do sleeps until the owner wakes it (a frame was published) or until the
// idle time the owner says (a reconnect due, a check due). Waking never blocks, so the tick can.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <semaphore>
#include <thread>

#include "kr/core/time.hpp"

namespace kr::hal {

class io_worker {
public:
    io_worker() = default;
    io_worker(const io_worker&) = delete;
    io_worker& operator=(const io_worker&) = delete;
    ~io_worker() { stop(); }

    /// Starts the thread: `step` returns false when there was nothing to do, then the thread
    /// waits for wake() or `idle_us()` µs. Not for the tick (it allocates). Once only.
    void start(std::function<bool()> step, std::function<core::micros()> idle_us) {
        if (m_running.exchange(true)) {
            return;
        }
        m_thread = std::thread([this, step = std::move(step), idle_us = std::move(idle_us)] {
            while (m_running.load(std::memory_order_acquire)) {
                if (!step()) {
                    (void)m_wake.try_acquire_for(std::chrono::microseconds(idle_us()));
                }
            }
        });
    }
    /// Stops the thread after its current step and joins it; nothing if it never started.
    void stop() {
        if (m_running.exchange(false)) {
            m_wake.release();
            m_thread.join();
        }
    }
    /// Wakes the thread if it waits. Wait-free; nothing when not started (a stepped owner).
    void wake() noexcept {
        if (m_running.load(std::memory_order_relaxed)) {
            m_wake.release();
        }
    }

private:
    // Counting, not binary: releasing a binary semaphore that is already 1 is undefined, and the
    // tick may publish again before the worker has woken.
    std::counting_semaphore<> m_wake{0};
    std::atomic<bool> m_running{false};
    std::thread m_thread;
};

} // namespace kr::hal
