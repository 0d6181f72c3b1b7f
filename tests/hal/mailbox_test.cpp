// The newest-frame mailbox between the real-time tick and an I/O worker.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "kr/hal/newest_frame_mailbox.hpp"

namespace {
using kr::hal::newest_frame_mailbox;

struct frame {
    std::uint64_t sequence = 0;
    std::uint64_t payload[8]{}; // every word = sequence: a torn frame would show
};

void fill(frame& f, std::uint64_t n) {
    f.sequence = n;
    for (auto& p : f.payload) {
        p = n;
    }
}

TEST(Mailbox, NothingToTakeAtFirst) {
    newest_frame_mailbox<frame> m;
    EXPECT_FALSE(m.take());
}

TEST(Mailbox, TakesTheNewestAndCountsReplacedFrames) {
    newest_frame_mailbox<frame> m;
    for (std::uint64_t n = 1; n <= 3; ++n) {
        fill(m.back(), n);
        m.publish();
    }
    ASSERT_TRUE(m.take());
    EXPECT_EQ(m.front().sequence, 3u);
    EXPECT_EQ(m.dropped(), 2u); // frames 1 and 2 were never taken
    EXPECT_FALSE(m.take());     // nothing new
    EXPECT_EQ(m.front().sequence, 3u);
    fill(m.back(), 4);
    m.publish();
    ASSERT_TRUE(m.take());
    EXPECT_EQ(m.front().sequence, 4u);
    EXPECT_EQ(m.dropped(), 2u);
}

TEST(Mailbox, ConcurrentProducerAndConsumerNeverTearOrGoBack) {
    newest_frame_mailbox<frame> m;
    constexpr std::uint64_t frames = 200000;
    std::atomic<bool> done{false};
    std::uint64_t taken = 0, last = 0;
    bool torn = false, backwards = false;
    std::thread consumer([&] {
        for (;;) {
            // Read `done` before trying: once it is set and nothing is left, every frame is in.
            const bool finished = done.load(std::memory_order_acquire);
            if (m.take()) {
                const frame& f = m.front();
                for (auto p : f.payload) {
                    torn = torn || p != f.sequence;
                }
                backwards = backwards || f.sequence <= last;
                last = f.sequence;
                ++taken;
            } else if (finished) {
                break;
            }
        }
    });
    for (std::uint64_t n = 1; n <= frames; ++n) {
        fill(m.back(), n);
        m.publish();
    }
    done.store(true, std::memory_order_release);
    consumer.join();
    EXPECT_FALSE(torn);
    EXPECT_FALSE(backwards);
    EXPECT_EQ(last, frames);                // the newest frame always arrives
    EXPECT_EQ(taken + m.dropped(), frames); // every frame is either taken or counted as dropped
}

} // namespace
