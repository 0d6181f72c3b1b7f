// A play following its group's master (group_follower.hpp) in virtual time: the master's play
// time runs 1000 ppm fast against this player's clock (a master on its sound card's crystal:
// unfollowed, 20 ms apart after 20 s); its positions come every 100 ms, each 1–40 ms late
// (random: the broker and the network), stamped with the instant they apply to. The truth is the
// master's play time at each of this player's ticks; error = the follower's show time then
// minus it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <random>
#include <vector>

#include "kr/firmware/player/group_follower.hpp"

namespace {

using kr::core::micros;
using kr::player::group_follower;
using kr::player::group_position;
using kr::player::group_positions;

constexpr int rate = 100;
constexpr micros period = 10'000;

struct master {
    double ppm = 1000;
    micros first_frame = 2'000'000; ///< its play's first frame, on the follower's clock
    double offset_us = 0;           ///< added to its play time (a seek)
    [[nodiscard]] double play_time(micros t) const {
        return static_cast<double>(t - first_frame) * (1 + ppm * 1e-6) + offset_us;
    }
};

struct run_result {
    std::vector<double> errors_us; ///< per tick
    kr::player::group_follow_stats stats;
};

/// Runs `seconds` of ticks of a play whose first frame is the master's (the same cue); the master
/// publishes positions from `from_s` to `until_s` of the run, of show `show`.
run_result follow(master m, double seconds, double until_s, const char* show = "greeting", micros positions_from = 0,
                  double seek_at_s = -1, double seek_by_s = 0) {
    auto box = std::make_shared<group_positions>();
    kr::player::group_follow_options o;
    o.tick_rate_hz = rate;
    o.show_key = kr::player::show_key("greeting");
    group_follower f(o, box);
    std::mt19937 random(7);
    std::uniform_int_distribution<micros> delay(1'000, 40'000);
    std::deque<std::pair<micros, group_position>> in_flight; // (delivered at, position)
    micros next_position = m.first_frame + positions_from;
    run_result r;
    const auto ticks = static_cast<std::int64_t>(seconds * rate);
    for (std::int64_t j = 0; j < ticks; ++j) {
        const micros now = m.first_frame + j * period;
        if (seek_at_s >= 0 && now - m.first_frame >= static_cast<micros>(seek_at_s * 1e6) && m.offset_us == 0) {
            m.offset_us = seek_by_s * 1e6;
        }
        while (next_position <= now && next_position - m.first_frame < static_cast<micros>(until_s * 1e6)) {
            // Before the play's first frame, the master was 30 s into its previous play.
            const double earlier_us = next_position < m.first_frame ? 30e6 : 0;
            const group_position p{kr::player::show_key(show), next_position,
                                   static_cast<micros>(std::llround(m.play_time(next_position) + earlier_us))};
            in_flight.emplace_back(next_position + delay(random), p);
            next_position += 100'000;
        }
        std::sort(in_flight.begin(), in_flight.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
        while (!in_flight.empty() && in_flight.front().first <= now) {
            box->back() = in_flight.front().second; // the command thread hands it over
            box->publish();
            in_flight.pop_front();
        }
        f.on_tick(j, now);
        r.errors_us.push_back(static_cast<double>(f.timebase().elapsed(j)) - m.play_time(now));
    }
    r.stats = f.stats();
    return r;
}

double worst(const std::vector<double>& v, std::size_t from = 0) {
    double w = 0;
    for (std::size_t i = from; i < v.size(); ++i) {
        w = std::max(w, std::abs(v[i]));
    }
    return w;
}

double p99(std::vector<double> v, std::size_t from = 0) {
    std::vector<double> a;
    for (std::size_t i = from; i < v.size(); ++i) {
        a.push_back(std::abs(v[i]));
    }
    std::sort(a.begin(), a.end());
    return a.empty() ? 0 : a[static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(a.size()))) - 1];
}

TEST(GroupFollower, StaysWithAMasterThousandPpmFastWhoseLatePositionsArriveOutOfStep) {
    const run_result r = follow({}, 20, 20);
    const double unfollowed_us = 20e6 * 1000e-6;
    std::printf("follower vs a master 1000 ppm fast, 20 s: p99 %.3f ms, max %.3f ms (unfollowed: %.1f ms at the end)\n",
                p99(r.errors_us) / 1e3, worst(r.errors_us) / 1e3, unfollowed_us / 1e3);
    EXPECT_LT(worst(r.errors_us), 1'000) << "never a millisecond off, from the first tick on";
    EXPECT_LT(p99(r.errors_us, 100), 100) << "within 0.1 ms once a second of positions is in";
    EXPECT_NEAR(r.stats.rate, 1.001, 1e-5) << "the master's rate, from the fit";
    EXPECT_GE(r.stats.readings, 195U);
    EXPECT_EQ(r.stats.ignored, 0U);
}

TEST(GroupFollower, AMasterGoneQuietLeavesThePlayRunningAtItsRate) {
    // Positions for 5 s, then none for 15 s: the play runs on at the master's rate, not its own.
    const run_result r = follow({}, 20, 5);
    EXPECT_LT(worst(r.errors_us), 1'000);
    EXPECT_LT(std::abs(r.errors_us.back()), 500) << "15 s on the fitted rate: under 0.5 ms off (unfitted: 15 ms)";
}

TEST(GroupFollower, PositionsOfAnotherShowOrAnEarlierPlayAreNotThisPlays) {
    master m;
    const run_result other = follow(m, 3, 3, "other-show");
    EXPECT_EQ(other.stats.readings, 0U);
    EXPECT_GE(other.stats.ignored, 25U);
    EXPECT_FALSE(other.stats.locked);
    // On its own ticks: 1000 ppm behind the master it does not follow (3 ms after 3 s).
    EXPECT_NEAR(other.errors_us.back(), -2'990, 20);
    // Positions stamped before this play's first frame (the master 30 s into its previous play)
    // are left out: one still in flight at the first tick (the mailbox keeps the newest only).
    const run_result earlier = follow(m, 3, 3, "greeting", -1'000'000);
    EXPECT_GE(earlier.stats.ignored, 1U);
    EXPECT_LT(worst(earlier.errors_us), 1'000) << "taken, it would have been a 30 s jump";
}

TEST(GroupFollower, AMasterThatJumpsIsFollowedAtOnce) {
    // The master seeks 5 s ahead 8 s in: the follower is there as soon as the position says so
    // (the first one after the seek: up to 100 ms + 40 ms later), not slewed over minutes.
    const run_result r = follow({}, 12, 12, "greeting", 0, 8, 5);
    EXPECT_GE(r.stats.jumps, 2U) << "the first lock and the seek";
    const std::size_t seek = 8 * rate;
    std::size_t caught = seek;
    while (caught < r.errors_us.size() && std::abs(r.errors_us[caught]) > 1'000) {
        ++caught;
    }
    EXPECT_LE(caught - seek, 15U) << "within 150 ms of the seek";
    EXPECT_LT(worst(r.errors_us, caught), 1'000) << "and with the master from then on";
    EXPECT_LT(worst(r.errors_us, 0), 5'000'001);
}

} // namespace
