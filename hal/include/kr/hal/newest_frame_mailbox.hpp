// A lock-free, wait-free mailbox that always holds the newest frame: the real-time tick
// publishes, an I/O worker takes. Neither side ever blocks or waits for the other, so a stalled
// device costs frames, never ticks.
//
// Triple buffering: the producer owns one slot, the consumer one, and the third is the mailbox.
// publish() swaps the producer's slot into the mailbox; take() swaps the mailbox into the
// consumer's slot if it holds something new. A frame published while an unread one waits
// replaces it, and is counted as dropped. Single producer, single consumer.
#pragma once

#include <atomic>
#include <cstdint>

namespace kr::hal {

template <typename Frame>
class newest_frame_mailbox {
public:
    /// The producer's slot: fill it, then publish().
    [[nodiscard]] Frame& back() noexcept { return m_slots[m_back]; }

    /// Makes back() visible to the consumer and hands the producer a free slot.
    void publish() noexcept {
        const std::uint32_t previous = m_middle.exchange(m_back | fresh_bit, std::memory_order_acq_rel);
        if ((previous & fresh_bit) != 0) {
            m_dropped.fetch_add(1, std::memory_order_relaxed); // never taken: replaced by a newer one
        }
        m_back = previous & index_mask;
    }

    /// If a new frame arrived since the last take, makes it front() and returns true.
    [[nodiscard]] bool take() noexcept {
        if ((m_middle.load(std::memory_order_relaxed) & fresh_bit) == 0) {
            return false;
        }
        const std::uint32_t previous = m_middle.exchange(m_front, std::memory_order_acq_rel);
        m_front = previous & index_mask;
        return true;
    }

    /// The consumer's slot: the newest frame taken.
    [[nodiscard]] const Frame& front() const noexcept { return m_slots[m_front]; }

    /// Frames replaced before the consumer took them.
    [[nodiscard]] std::uint64_t dropped() const noexcept { return m_dropped.load(std::memory_order_relaxed); }

private:
    static constexpr std::uint32_t fresh_bit = 4;
    static constexpr std::uint32_t index_mask = 3;

    Frame m_slots[3]{};
    std::uint32_t m_back = 0;               // producer only
    std::uint32_t m_front = 1;              // consumer only
    std::atomic<std::uint32_t> m_middle{2}; // shared: slot index | fresh_bit
    std::atomic<std::uint64_t> m_dropped{0};
};

} // namespace kr::hal
