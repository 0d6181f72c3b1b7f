// keyrig serve's one card for successive plays (shared_sound_card.hpp): each play's output
// plays its own soundtrack on the card, a play reads only its own positions, and a play's
// soundtrack is never freed while the card's thread is inside it — checked against a card
// whose thread fills without pause and a soundtrack that notes when it is inside fill().
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <random>
#include <thread>
#include <vector>

#include "kr/firmware/boards/linux/shared_sound_card.hpp"

namespace {

using kr::hal::audio_position;

/// A soundtrack of one constant value; `inside` is set while fill() runs (which takes a while,
/// like decoding), and its destructor notes whether it was destroyed in the middle of one.
struct watched_state {
    std::atomic<int> inside{0};
    std::atomic<int> destroyed_inside{0};
    std::atomic<int> fills{0};
};

class constant_stream final : public kr::hal::audio_stream {
public:
    constant_stream(float value, watched_state& w, std::chrono::microseconds takes = std::chrono::microseconds(0))
        : m_value(value), m_w(w), m_takes(takes) {}
    ~constant_stream() override {
        if (m_w.inside.load() != 0) {
            m_w.destroyed_inside.fetch_add(1);
        }
    }
    bool fill(std::int64_t, float* out, std::uint32_t count) noexcept override {
        m_w.inside.fetch_add(1);
        m_w.fills.fetch_add(1);
        if (m_takes.count() > 0) {
            std::this_thread::sleep_for(m_takes);
        }
        for (std::uint32_t i = 0; i < count * 2; ++i) {
            out[i] = m_value;
        }
        m_w.inside.fetch_sub(1);
        return true;
    }
    [[nodiscard]] std::uint32_t channels() const noexcept override { return 2; }
    [[nodiscard]] std::uint32_t sample_rate() const noexcept override { return 48000; }

private:
    float m_value;
    watched_state& m_w;
    std::chrono::microseconds m_takes;
};

/// A card that counts starts and stops and answers a fixed position; `fill_now` asks the
/// stream for frames as the card's thread would.
class counting_card final : public kr::hal::audio_output {
public:
    explicit counting_card(kr::hal::audio_stream& s) : m_stream(s) {}
    int starts = 0, stops = 0;
    audio_position reading{4800, 123456, 7};
    std::vector<float> fill_now(std::uint32_t frames) {
        std::vector<float> out(frames * 2, -9.0f);
        (void)m_stream.fill(0, out.data(), frames);
        return out;
    }

private:
    kr::hal::status do_start() noexcept override {
        ++starts;
        return kr::hal::status::ok;
    }
    void do_stop() noexcept override { ++stops; }
    audio_position do_position() const noexcept override { return reading; }
    kr::hal::audio_counters do_counters() const noexcept override { return {1, 0, 0, starts > stops}; }
    std::uint32_t do_sample_rate() const noexcept override { return 48000; }
    kr::hal::audio_stream& m_stream;
};

TEST(SharedSoundCard, EachPlayPlaysItsOwnSoundtrackAndReadsOnlyItsOwnPositions) {
    kr::player::shared_sound_card share(2, 48000);
    counting_card card(share);
    share.attach(card);
    watched_state wa, wb;
    auto a = share.output_for(std::make_unique<constant_stream>(0.25f, wa));
    auto b = share.output_for(std::make_unique<constant_stream>(-0.5f, wb));

    EXPECT_EQ(card.fill_now(16), std::vector<float>(32, 0.0f)) << "nothing loaded: silence";
    EXPECT_EQ(share.silent_fills(), 1U);
    EXPECT_EQ(a->position().sequence, 0U) << "a play not started reads no position";

    ASSERT_EQ(a->start(), kr::hal::status::ok);
    EXPECT_EQ(card.starts, 1);
    EXPECT_EQ(card.fill_now(16), std::vector<float>(32, 0.25f)) << "a's soundtrack";
    EXPECT_EQ(a->position().frame, 4800);
    EXPECT_EQ(b->position().sequence, 0U) << "b is not on the card";
    EXPECT_TRUE(a->counters().running);
    EXPECT_FALSE(b->counters().running);
    b->stop(); // not b's card: nothing happens
    EXPECT_EQ(card.stops, 0);
    a->stop();
    EXPECT_EQ(card.stops, 1);

    ASSERT_EQ(b->start(), kr::hal::status::ok);
    EXPECT_EQ(card.fill_now(16), std::vector<float>(32, -0.5f)) << "b's soundtrack now";
    EXPECT_EQ(a->position().sequence, 0U) << "a, done, no longer reads the card";
    a.reset(); // a's soundtrack freed: b plays on
    EXPECT_EQ(card.fill_now(16), std::vector<float>(32, -0.5f));
    b.reset(); // the loaded one freed: silence after
    EXPECT_EQ(card.fill_now(16), std::vector<float>(32, 0.0f));
    EXPECT_EQ(wa.fills.load(), 1);
    EXPECT_EQ(wb.fills.load(), 2);
}

TEST(SharedSoundCard, ASoundtrackIsNeverFreedWhileTheCardThreadIsInsideIt) {
    // The card's thread fills without pause; each fill of the soundtrack takes 300 µs. Plays are
    // made, started and destroyed at random moments 300 times: every destruction must wait for
    // the fill it caught (without the wait nearly every one would free a soundtrack in use).
    kr::player::shared_sound_card share(2, 48000);
    counting_card card(share);
    share.attach(card);
    watched_state w;
    std::atomic<bool> quit{false};
    std::thread card_thread([&] {
        std::vector<float> out(64 * 2);
        while (!quit.load()) {
            (void)share.fill(0, out.data(), 64);
        }
    });
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> pause_us(0, 600);
    int caught_inside = 0;
    for (int i = 0; i < 300; ++i) {
        auto play = share.output_for(std::make_unique<constant_stream>(0.1f, w, std::chrono::microseconds(300)));
        (void)play->start();
        std::this_thread::sleep_for(std::chrono::microseconds(pause_us(rng)));
        caught_inside += w.inside.load() != 0 ? 1 : 0;
        play.reset();
    }
    quit = true;
    card_thread.join();
    EXPECT_EQ(w.destroyed_inside.load(), 0);
    EXPECT_GT(caught_inside, 30) << "the destructions did catch the card thread inside a fill (the case tested)";
    EXPECT_GT(w.fills.load(), 300);
}

} // namespace
