// A head that looks at someone (keyrig serve's look_at: look_at.hpp, serve_session.hpp,
// player_core::aim). The geometry is checked against Eigen, a library the code does not use:
// the pan and tilt kr::core decomposes from the look-at orientation must turn the head's
// forward axis onto the point. Then a played show with a moving point published at 30 Hz, in
// virtual time on the simulated HAL: the aim error (the head's direction from the registers its
// device was sent, against the point's true position at each tick), the envelope's limits, and
// the way back to the show after the point's time to live.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "kr/core/motion/pan_tilt.hpp"
#include "kr/firmware/boards/linux/look_at.hpp"
#include "kr/firmware/boards/linux/serve_session.hpp"
#include "kr/firmware/boards/linux/simulated_device.hpp"
#include "kr/firmware/player/tick_loop.hpp"
#include "kr/hal/sim/sim_clock.hpp"

namespace {

using kr::core::micros;
using kr::player::player_state;
constexpr double pi = 3.14159265358979323846;

Eigen::Vector3d unit(char axis) {
    return axis == 'X' ? Eigen::Vector3d::UnitX() : (axis == 'Y' ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ());
}

Eigen::Quaterniond mount_of(const kr::rig::output_model& o) {
    return Eigen::Quaterniond(o.mount_rotation[0], o.mount_rotation[1], o.mount_rotation[2], o.mount_rotation[3])
        .normalized();
}

/// Where the head looks, in the room, with its axes at pan and tilt (radians): Eigen's own.
Eigen::Vector3d looking(const kr::rig::output_model& o, double pan, double tilt) {
    const char forward = static_cast<char>('X' + 'Y' + 'Z' - o.pan_axis - o.tilt_axis);
    return mount_of(o) *
           (Eigen::AngleAxisd(pan, unit(o.pan_axis)) * Eigen::AngleAxisd(tilt, unit(o.tilt_axis)) * unit(forward));
}

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::atan2(a.cross(b).norm(), a.dot(b));
}

TEST(LookAt, ThePanAndTiltOfTheLookAtOrientationTurnTheHeadOntoThePoint) {
    std::mt19937 random(11);
    std::uniform_real_distribution<double> coord(-5, 5), angle(-180, 180);
    const std::pair<char, char> axes[] = {{'Z', 'Y'}, {'Z', 'X'}, {'Y', 'X'}, {'Y', 'Z'}, {'X', 'Y'}, {'X', 'Z'}};
    int checked = 0;
    for (const auto& [pan_axis, tilt_axis] : axes) {
        for (int i = 0; i < 200; ++i) {
            kr::rig::output_model o;
            o.kind = kr::rig::output_kind::pan_tilt;
            o.live = true;
            o.pan_axis = pan_axis;
            o.tilt_axis = tilt_axis;
            o.mount_position = {coord(random), coord(random), coord(random)};
            const Eigen::Quaterniond m = Eigen::AngleAxisd(angle(random) * pi / 180, Eigen::Vector3d::UnitZ()) *
                                         Eigen::AngleAxisd(angle(random) * pi / 360, Eigen::Vector3d::UnitY()) *
                                         Eigen::AngleAxisd(angle(random) * pi / 180, Eigen::Vector3d::UnitX());
            o.mount_rotation = {m.w(), m.x(), m.y(), m.z()};
            const Eigen::Vector3d point(coord(random), coord(random), coord(random));
            const auto q =
                kr::player::look_at_orientation(o, {point.x(), point.y(), point.z()}, kr::player::point_frame::room);
            ASSERT_TRUE(q.has_value());
            const int p = pan_axis - 'X', t = tilt_axis - 'X';
            const auto pt = kr::core::pan_tilt_from(*q, p, t);
            const Eigen::Vector3d to_point =
                (point - Eigen::Vector3d(o.mount_position[0], o.mount_position[1], o.mount_position[2])).normalized();
            ASSERT_LT(angle_between(looking(o, pt.pan, pt.tilt), to_point), 1e-9)
                << "axes " << pan_axis << tilt_axis << ", point " << point.transpose();
            ++checked;
        }
    }
    EXPECT_EQ(checked, 1200);
    // The usual rig (pan Z, tilt Y, looking along +X, tilt positive nose down), mount at the
    // origin: pan = atan2(y, x), tilt = atan2(-z, |xy|), as docs/rig-format.md says.
    kr::rig::output_model o;
    o.kind = kr::rig::output_kind::pan_tilt;
    const auto q = kr::player::look_at_orientation(o, {1, 1, -std::sqrt(2.0)}, kr::player::point_frame::mount);
    const auto pt = kr::core::pan_tilt_from(*q, 2, 1);
    EXPECT_NEAR(pt.pan * 180 / pi, 45, 1e-9);
    EXPECT_NEAR(pt.tilt * 180 / pi, 45, 1e-9) << "a point below: nose down, positive";
    EXPECT_FALSE(kr::player::look_at_orientation(o, {0, 0, 0}, kr::player::point_frame::room)) << "at the pivot";
}

// The head at (0, 0, 1.5) m facing +Y of the room (yaw 90°); pan ±80°, tilt −30…40°, each
// 120 °/s and 600 °/s²; blend 300 ms, time to live 500 ms. The show holds the head straight.
const char* const rig_text = R"({"keyrig_rig": 1, "rate_hz": 100, "devices": [{"name": "neck_board", "type": "sim"}],
 "outputs": [{"channel": "neck", "device": "neck_board", "axes": {"pan": "Z", "tilt": "Y"},
   "live": true, "blend_ms": 300, "ttl_ms": 500,
   "mount": {"position": [0, 0, 1.5], "euler": {"order": "ZYX", "deg": [90, 0, 0]}},
   "pan": {"register": 100, "map": {"in": [-90, 90], "out": [500, 2500]}, "limits": {"min": -80, "max": 80},
           "max_speed": 120, "max_acceleration": 600, "safe": 0},
   "tilt": {"register": 101, "map": {"in": [-45, 45], "out": [1000, 2000]}, "limits": {"min": -30, "max": 40},
            "max_speed": 120, "max_acceleration": 600, "safe": 0}}]})";
const char* const still_text = R"({"keyrig": 1, "channels": [{"name": "neck", "type": "quat", "interp": "slerp",
    "keys": [{"t": 0, "q": [1, 0, 0, 0]}, {"t": 20, "q": [1, 0, 0, 0]}]}]})";

class LookAtServe : public testing::Test {
protected:
    void SetUp() override {
        auto rig = kr::rig::load_rig_text(rig_text, "neck.rig.json");
        ASSERT_TRUE(rig.rig) << rig.problems[0].to_string();
        m_rig = std::move(*rig.rig);
        m_device = kr::player::simulate_device(m_rig, "neck_board", m_clock);
        kr::rig::show_library library;
        library.folder = "shows";
        auto s = kr::show::load_show_text(still_text, "still.json");
        ASSERT_TRUE(s.show) << s.problems[0].to_string();
        library.shows.emplace("still", std::move(*s.show));
        kr::player::serve_session_io io;
        io.publish = [this](const std::string& topic, const std::string& payload, bool) {
            if (topic == "keyrig/head/error") {
                answers.push_back(nlohmann::json::parse(payload));
            }
        };
        io.realtime_s = [this] { return 1'800'000'000.0 + static_cast<double>(m_clock.now()) / 1e6; };
        io.loop_clock_us = [this] { return m_clock.now(); };
        io.reload = [] { return kr::rig::show_library_result{}; };
        kr::player::serve_session_options o;
        o.name = "head";
        m_session = std::make_unique<kr::player::serve_session>(
            m_rig, std::move(library), std::vector<kr::player::output_sink*>{m_device.sink.get()}, m_inputs, m_stage, o,
            io);
    }
    kr::hal::sim::sim_clock m_clock{1'000'000};
    kr::rig::rig_model m_rig;
    kr::player::simulated_device m_device;
    kr::player::triggers m_inputs;
    kr::player::serve_stage m_stage{100};
    std::unique_ptr<kr::player::serve_session> m_session;
    std::vector<nlohmann::json> answers;
};

/// The point someone walks: in front of the head (+Y of the room), side to side and up and down.
Eigen::Vector3d walker(double t) { return {2.0 * std::sin(0.6 * t), 3.0, 1.5 + 0.8 * std::sin(0.4 * t)}; }

double p99(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(v.size()))) - 1];
}

TEST_F(LookAtServe, AMovingPointAt30HzIsFollowedWithinTheEnvelopeAndTheShowComesBackAfterIt) {
    const kr::rig::output_model& neck = m_rig.outputs[0];
    struct tick_record {
        double t, pan, tilt;        ///< the envelope's output (degrees)
        double pan_sent, tilt_sent; ///< decoded from the registers the device holds
        player_state state;
    };
    std::vector<tick_record> ticks;
    kr::player::tick_loop loop(m_clock, m_stage, 100);
    std::atomic<bool> stop{false};
    double next_point = 1.0;
    micros first_tick = 0;
    loop.set_after_tick([&](std::int64_t k, micros at) {
        if (k == 0) {
            first_tick = at;
        }
        const double t = static_cast<double>(at - first_tick) / 1e6;
        if (k == 10) {
            m_session->handle("keyrig/head/cmd", R"({"cmd": "play", "show": "still"})");
        }
        // 30 points a second from 1 s to 6 s, each where the walker is at that moment.
        while (t >= next_point && next_point <= 6.0) {
            const Eigen::Vector3d p = walker(next_point);
            m_session->handle("keyrig/head/look_at",
                              nlohmann::json{{"x", p.x()}, {"y", p.y()}, {"z", p.z()}, {"frame", "room"}}.dump());
            next_point += 1.0 / 30;
        }
        m_session->poll();
        const kr::player::player* pl = m_stage.current();
        if (pl != nullptr) {
            const double pan_counts = m_device.bus->holding_register(1, 100);
            const double tilt_counts = m_device.bus->holding_register(1, 101);
            ticks.push_back({t, pl->axis(0).position, pl->axis(1).position, -90 + (pan_counts - 500) * 180 / 2000,
                             -45 + (tilt_counts - 1000) * 90 / 1000, pl->state()});
        }
        stop = t >= 9.0;
    });
    loop.run(stop, 0, {});
    ASSERT_TRUE(answers.empty()) << answers.front().dump();
    ASSERT_GT(ticks.size(), 850U);

    // The aim, once blended in (1.0 s + 0.3 s) and caught up: the head's direction as sent,
    // against where the walker is at that tick.
    std::vector<double> errors_deg;
    for (const tick_record& r : ticks) {
        if (r.t >= 1.6 && r.t <= 6.0) {
            const Eigen::Vector3d to_point = (walker(r.t) - Eigen::Vector3d(0, 0, 1.5)).normalized();
            errors_deg.push_back(angle_between(looking(neck, r.pan_sent * pi / 180, r.tilt_sent * pi / 180), to_point) *
                                 180 / pi);
        }
    }
    ASSERT_GT(errors_deg.size(), 400U);
    const double worst = *std::max_element(errors_deg.begin(), errors_deg.end());
    std::printf("look-at: a point at 30 Hz walking at up to 24 deg/s: aim error p99 %.2f deg, max %.2f deg "
                "(%zu ticks from 0.6 s after the first point; registers' resolution 0.09 deg)\n",
                p99(errors_deg), worst, errors_deg.size());
    EXPECT_LT(p99(errors_deg), 1.5);
    EXPECT_LT(worst, 2.5);

    // The envelope held on every tick: the limits, the speed, the acceleration (±1e-9 for the
    // arithmetic).
    double top_speed = 0, top_accel = 0;
    for (std::size_t i = 2; i < ticks.size(); ++i) {
        for (int axis = 0; axis < 2; ++axis) {
            auto at = [&](std::size_t j) { return axis == 0 ? ticks[j].pan : ticks[j].tilt; };
            const double v1 = (at(i) - at(i - 1)) / 0.01, v0 = (at(i - 1) - at(i - 2)) / 0.01;
            top_speed = std::max(top_speed, std::abs(v1));
            top_accel = std::max(top_accel, std::abs(v1 - v0) / 0.01);
            EXPECT_LE(std::abs(v1), 120 + 1e-6) << "tick " << i;
            EXPECT_LE(std::abs(v1 - v0) / 0.01, 600 + 1e-3) << "tick " << i;
        }
        EXPECT_GE(ticks[i].pan, -80);
        EXPECT_LE(ticks[i].pan, 80);
        EXPECT_GE(ticks[i].tilt, -30);
        EXPECT_LE(ticks[i].tilt, 40);
    }
    EXPECT_GT(top_speed, 10) << "it did move";

    // Before the first point, and once the last one's time to live (6.0 + 0.5 s) and the blend
    // out (0.3 s) are over and the head has travelled back: the show's straight ahead.
    for (const tick_record& r : ticks) {
        if ((r.t > 0.5 && r.t < 1.0) || (r.t > 8.0 && r.t < 9.0)) {
            EXPECT_EQ(r.state, player_state::playing);
            EXPECT_NEAR(r.pan, 0, 1e-6) << "at " << r.t << " s";
            EXPECT_NEAR(r.tilt, 0, 1e-6) << "at " << r.t << " s";
        }
        if (r.t > 6.0 && r.t < 6.5) {
            EXPECT_GT(std::abs(r.pan) + std::abs(r.tilt), 5) << "still on the last point at " << r.t << " s";
        }
    }
}

TEST_F(LookAtServe, PointsThatAreNoPointsAreAnsweredAndAimNothing) {
    m_session->handle("keyrig/head/look_at", R"({"x": 1, "y": 2})");
    m_session->handle("keyrig/head/look_at", R"({"x": 1, "y": 2, "z": 1, "frame": "world"})");
    m_session->handle("keyrig/head/look_at", R"({"x": 1, "y": 2, "z": 1, "speed": 3})");
    m_session->handle("keyrig/head/look_at", R"({"x": 0, "y": 0, "z": 1.5})");
    m_session->handle("keyrig/head/look_at", R"([1, 2, 3])");
    ASSERT_EQ(answers.size(), 5U);
    EXPECT_EQ(answers[0]["pointer"], "/z");
    EXPECT_EQ(answers[1]["pointer"], "/frame");
    EXPECT_EQ(answers[2]["pointer"], "/speed");
    EXPECT_NE(answers[3]["error"].get<std::string>().find("pivot of neck"), std::string::npos);
    EXPECT_EQ(answers[4]["pointer"], "");
    for (const auto& a : answers) {
        EXPECT_EQ(a["topic"], "keyrig/head/look_at");
    }
}

} // namespace
