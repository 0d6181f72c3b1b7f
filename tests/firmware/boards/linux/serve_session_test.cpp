// keyrig serve's session and stage (serve_session.hpp, serve_stage.hpp) on the simulated HAL in
// virtual time: one tick loop for the whole serve, commands handed in between ticks (the loop's
// after-tick hook) as the MQTT thread hands them in, and what the device received read back.
// Rig: one axis on register 10, counts = 100 × units, limited to 40 units/s and 400 units/s²,
// safe pose 0, holding where it is on an e-stop. Shows: "up" (0 → 20 → 0 over 2 s), "high"
// (holds 30 for 1 s).
#include <gtest/gtest.h>

#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "kr/firmware/boards/linux/ha_discovery.hpp"
#include "kr/firmware/boards/linux/serve_session.hpp"
#include "kr/firmware/boards/linux/shared_sound_card.hpp"
#include "kr/firmware/boards/linux/simulated_device.hpp"
#include "kr/firmware/player/tick_loop.hpp"
#include "kr/hal/sim/sim_audio_output.hpp"
#include "kr/hal/sim/sim_clock.hpp"

namespace {

using kr::core::micros;
using kr::player::player_state;

const char* const rig_text = R"({"keyrig_rig": 1, "rate_hz": 100, "devices": [{"name": "bench", "type": "sim"}],
    "outputs": [{"channel": "neck", "device": "bench", "register": 10, "map": {"in": [0, 100], "out": [0, 10000]},
                 "limits": {"min": 0, "max": 100}, "safe": 0, "max_speed": 40, "max_acceleration": 400, "estop": "hold"}]})";
const char* const up_text = R"({"keyrig": 1, "channels": [{"name": "neck", "type": "scalar", "interp": "linear",
    "keys": [{"t": 0, "v": 0}, {"t": 1, "v": 20}, {"t": 2, "v": 0}]}]})";
const char* const high_text = R"({"keyrig": 1, "channels": [{"name": "neck", "type": "scalar", "interp": "step",
    "keys": [{"t": 0, "v": 30}, {"t": 1, "v": 30}]}]})";

class ServeSession : public testing::Test {
protected:
    void SetUp() override {
        auto rig = kr::rig::load_rig_text(rig_text, "bench.rig.json");
        ASSERT_TRUE(rig.rig) << rig.problems[0].to_string();
        m_rig = std::move(*rig.rig);
        m_device = kr::player::simulate_device(m_rig, "bench", m_clock);
        rebuild({});
    }
    /// A new session over the shows "up" and "high", its options and io as SetUp makes them
    /// and then as `tweak` says.
    void rebuild(const std::function<void(kr::player::serve_session_options&, kr::player::serve_session_io&)>& tweak) {
        kr::rig::show_library library;
        library.folder = "shows";
        for (const auto& [name, text] : {std::pair{"up", up_text}, std::pair{"high", high_text}}) {
            auto s = kr::show::load_show_text(text, std::string(name) + ".json");
            ASSERT_TRUE(s.show);
            library.shows.emplace(name, std::move(*s.show));
        }
        kr::player::serve_session_io io;
        io.publish = [this](const std::string& topic, const std::string& payload, bool retain) {
            if (topic.rfind("keyrig/head/error", 0) == 0) {
                EXPECT_FALSE(retain);
                answers.emplace_back(topic, nlohmann::json::parse(payload));
            } else {
                published.emplace_back(topic, payload);
            }
        };
        io.realtime_s = [this] { return 1'800'000'000.0 + static_cast<double>(m_clock.now()) / 1e6; };
        io.loop_clock_us = [this] { return m_clock.now(); };
        io.reload = [] { return kr::rig::show_library_result{}; };
        kr::player::serve_session_options o;
        o.name = "head";
        o.busy = busy;
        if (tweak) {
            tweak(o, io);
        }
        m_session = std::make_unique<kr::player::serve_session>(
            m_rig, std::move(library), std::vector<kr::player::output_sink*>{m_device.sink.get()}, m_inputs, m_stage, o,
            io);
    }
    /// Runs `seconds` of ticks; `at[k]` is a command sent after tick k (to keyrig/head/cmd).
    void run(double seconds, const std::map<std::int64_t, std::string>& at) {
        kr::player::tick_loop loop(m_clock, m_stage, 100);
        std::atomic<bool> stop{false};
        const auto ticks = static_cast<std::int64_t>(seconds * 100);
        loop.set_after_tick([&](std::int64_t k, micros tick_time) {
            if (const auto it = at.find(k); it != at.end()) {
                // A bare show name is Home Assistant's select; anything else a command.
                const bool select = !it->second.empty() && it->second.front() != '{' && it->second != "not json";
                m_session->handle(select ? "keyrig/head/ha/show/set" : "keyrig/head/cmd", it->second);
            }
            m_session->poll();
            // Positions as keyrig serve publishes them: ten a second while a play runs.
            if (const kr::player::player* p = m_stage.current();
                publish_positions && p != nullptr && p->state() == player_state::playing && k % 10 == 0) {
                m_session->publish_position(kr::player::position_of(*p, m_stage.plays_taken(), tick_time));
            }
            states.push_back(m_stage.state());
            times.push_back(tick_time);
            show_times.push_back(m_stage.current() != nullptr ? m_stage.current()->show_time() : -1.0);
            if (k >= ticks) {
                stop = true;
            }
        });
        loop.run(stop, 0, {});
    }
    /// The register's values in order, with the tick they came at.
    [[nodiscard]] std::vector<int> values() const {
        std::vector<int> v;
        for (const auto& w : m_device.bus->writes()) {
            v.push_back(w.values[0]);
        }
        return v;
    }
    kr::player::busy_policy busy = kr::player::busy_policy::ignore;
    bool publish_positions = false; ///< run() publishes the positions, as keyrig serve does
    std::vector<std::pair<std::string, nlohmann::json>> answers;
    std::vector<std::pair<std::string, std::string>> published; ///< retained: discovery, the selected show
    std::vector<player_state> states;
    std::vector<micros> times;      ///< each tick's nominal time, with states
    std::vector<double> show_times; ///< the current player's show time after each tick (s; -1: none)
    kr::hal::sim::sim_clock m_clock{1'000'000};
    kr::rig::rig_model m_rig;
    kr::player::simulated_device m_device;
    kr::player::triggers m_inputs;
    kr::player::serve_stage m_stage{100};
    std::unique_ptr<kr::player::serve_session> m_session;
};

int peak(const std::vector<int>& v) { return v.empty() ? 0 : *std::max_element(v.begin(), v.end()); }

TEST_F(ServeSession, NothingMovesUntilAPlayThenTheShowPlaysAndThePlayerWaitsIdle) {
    run(4, {{50, R"({"cmd": "play", "show": "up"})"}});
    EXPECT_TRUE(answers.empty()) << answers.front().second.dump();
    const auto v = values();
    ASSERT_FALSE(v.empty());
    EXPECT_EQ(m_device.bus->writes().size(), v.size());
    EXPECT_NEAR(peak(v), 2000, 20) << "the show's 20 units at 1 s";
    EXPECT_EQ(v.back(), 0) << "back at its safe pose";
    EXPECT_EQ(states[40], player_state::idle) << "before the play";
    EXPECT_EQ(states[350], player_state::idle) << "after it: idle, waiting for the next, not done";
    EXPECT_EQ(m_session->current_show(), "up");
}

TEST_F(ServeSession, AParkedRigIsSentItsSafePoseOnceAtStartAndNeverStartsByItself) {
    // keyrig serve parks the rig at start (serve_stage::park): a rig whose neck has its safe pose
    // at 25 units — the first write is 2500 counts, on the first tick, and nothing more until a
    // play, which homes from there.
    kr::rig::rig_model rig = m_rig;
    rig.outputs[0].target.safe = 25;
    auto device = kr::player::simulate_device(rig, "bench", m_clock);
    kr::player::triggers inputs;
    inputs.accept_commands();
    kr::player::serve_stage stage{100};
    const kr::show::show_model& up = m_session->library().shows.at("up");
    stage.park(std::make_unique<kr::player::player>(up, rig, std::vector<kr::player::output_sink*>{device.sink.get()},
                                                    inputs, kr::player::player_options{}, 100));
    kr::player::tick_loop loop(m_clock, stage, 100);
    std::atomic<bool> stop{false};
    std::vector<player_state> seen;
    std::size_t writes_before_play = 0;
    loop.set_after_tick([&](std::int64_t k, micros) {
        seen.push_back(stage.state());
        if (k == 199) {
            writes_before_play = device.bus->writes().size();
        }
        if (k == 100) {
            inputs.command(kr::player::trigger_role::start); // a start line: not for a parked rig
        }
        if (k == 200) {
            kr::player::player_options po;
            (void)stage.offer(std::make_unique<kr::player::player>(
                                  up, rig, std::vector<kr::player::output_sink*>{device.sink.get()}, inputs, po, 100),
                              std::nullopt);
        }
        stop = k >= 260;
    });
    loop.run(stop, 0, {});
    const auto& w = device.bus->writes();
    ASSERT_FALSE(w.empty());
    EXPECT_EQ(w[0].values[0], 2500) << "the safe pose";
    EXPECT_EQ(writes_before_play, 1U) << "the park's one write, then nothing until the play";
    for (std::size_t k = 0; k < 200; ++k) {
        ASSERT_EQ(seen[k], player_state::idle) << "tick " << k << ": a parked rig never starts a play";
    }
    EXPECT_EQ(seen[230], player_state::homing) << "the play homes from 25 toward the show's 0";
    ASSERT_GT(w.size(), 2U);
    EXPECT_EQ(w[1].values[0], 2496) << "from the safe pose, at 400 units/s² (0.04 units the first tick)";
}

TEST_F(ServeSession, TheNextShowHomesFromWhereTheLastOneLeftTheAxis) {
    // "high" is e-stopped at 30 (the axis holds there), reset, and "up" played: its homing starts
    // at 30, where the axis is — a player that assumed its safe pose would send 0 at once.
    run(6, {{10, R"({"cmd": "play", "show": "high"})"},
            {150, R"({"cmd": "estop"})"},
            {200, R"({"cmd": "reset"})"},
            {250, R"({"cmd": "play", "show": "up"})"}});
    const auto v = values();
    ASSERT_GT(v.size(), 300u);
    int worst_step = 0;
    for (std::size_t i = 1; i < v.size(); ++i) {
        worst_step = std::max(worst_step, std::abs(v[i] - v[i - 1]));
    }
    EXPECT_LE(worst_step, 40 + 1) << "40 units/s = 40 counts per tick: no jump between the plays";
    EXPECT_NEAR(peak(v), 3000, 20);
    EXPECT_EQ(m_session->current_show(), "up");
    EXPECT_EQ(v.back(), 0) << "up played and ended at the safe pose";
}

TEST_F(ServeSession, APlayDuringAPlayIsRefusedWithIgnore) {
    run(3, {{10, R"({"cmd": "play", "show": "up"})"}, {60, R"({"cmd": "play", "show": "high"})"}});
    ASSERT_EQ(answers.size(), 1u);
    EXPECT_EQ(answers[0].first, "keyrig/head/error");
    EXPECT_NE(answers[0].second["error"].get<std::string>().find("busy: up is playing"), std::string::npos);
    EXPECT_LT(peak(values()), 2100) << "high (30) never played";
}

TEST_F(ServeSession, RestartStopsTheCurrentPlayAndStartsTheNew) {
    busy = kr::player::busy_policy::restart;
    SetUp();
    run(5, {{10, R"({"cmd": "play", "show": "up"})"}, {60, R"({"cmd": "play", "show": "high"})"}});
    EXPECT_TRUE(answers.empty());
    EXPECT_NEAR(peak(values()), 3000, 20) << "high played";
    EXPECT_EQ(m_session->current_show(), "high");
}

TEST_F(ServeSession, QueueStartsTheNextWhenTheCurrentEnds) {
    busy = kr::player::busy_policy::queue;
    SetUp();
    run(8, {{10, R"({"cmd": "play", "show": "up"})"}, {60, R"({"cmd": "play", "show": "high"})"}});
    EXPECT_TRUE(answers.empty());
    const auto v = values();
    // up's peak (2000) first, then high's 3000.
    const auto first_2000 = std::find_if(v.begin(), v.end(), [](int x) { return x >= 1990; });
    const auto first_3000 = std::find_if(v.begin(), v.end(), [](int x) { return x >= 2990; });
    ASSERT_NE(first_3000, v.end());
    EXPECT_LT(first_2000, first_3000);
}

TEST_F(ServeSession, AnEstopHoldsUntilAResetAndRefusesPlaysMeanwhile) {
    run(5, {{10, R"({"cmd": "play", "show": "up"})"},
            {60, R"({"cmd": "estop"})"},
            {100, R"({"cmd": "play", "show": "up"})"},
            {150, R"({"cmd": "reset"})"},
            {200, R"({"cmd": "play", "show": "high"})"}});
    EXPECT_EQ(states[80], player_state::estop);
    ASSERT_EQ(answers.size(), 1u);
    EXPECT_NE(answers[0].second["error"].get<std::string>().find("e-stopped"), std::string::npos);
    EXPECT_EQ(states[180], player_state::idle) << "a reset goes idle: it does not start the show again";
    EXPECT_NEAR(peak(values()), 3000, 20) << "plays again after the reset";
}

TEST_F(ServeSession, BadCommandsAndUnknownShowsAreAnsweredAndChangeNothing) {
    run(2, {{10, R"({"cmd": "play", "show": "nope"})"},
            {20, "not json"},
            {30, R"({"cmd": "play", "show": "up", "lop": 1})"}});
    ASSERT_EQ(answers.size(), 3u);
    EXPECT_EQ(answers[0].second["pointer"], "/show");
    EXPECT_NE(answers[0].second["error"].get<std::string>().find("high, up"), std::string::npos) << "names the shows";
    EXPECT_EQ(answers[1].second["error"], "not JSON");
    EXPECT_EQ(answers[2].second["pointer"], "/lop");
    EXPECT_TRUE(values().empty()) << "nothing was driven";
}

// The session's CLOCK_REALTIME is 1.8e9 s + the loop's clock; tick k of a run is at base + k/100
// (the first tick one period after the run starts).
double realtime_base(const kr::hal::sim::sim_clock& clock) {
    return 1'800'000'000.0 + static_cast<double>(clock.now()) / 1e6 + 0.01;
}

TEST_F(ServeSession, APlayAtAnInstantShowsItsFirstFrameOnATickAtThatInstantExactly) {
    // 1.0037 s after the run's first tick: between two ticks of the 10 ms grid, which moves so
    // that the play's first frame falls on it. The play homes from when it is taken (tick 10)
    // and holds its first frame until then.
    const double at = realtime_base(m_clock) + 1.0037;
    run(4, {{10, R"({"cmd": "play", "show": "up", "at": )" + std::to_string(at) + "}"}});
    std::size_t homing = 0;
    while (homing < states.size() && states[homing] == player_state::idle) {
        ++homing;
    }
    // A state is recorded after its tick: the tick after the first "playing" is the first frame.
    std::size_t first = homing;
    while (first < states.size() && states[first] == player_state::homing) {
        ++first;
    }
    ++first;
    ASSERT_LT(first, states.size());
    EXPECT_LE(homing, 11U) << "homing starts when the play is taken, not at the cue";
    EXPECT_EQ(states[first], player_state::playing);
    const double expected_us = (at - 1'800'000'000.0) * 1e6; // the loop's clock at that instant
    EXPECT_NEAR(static_cast<double>(times[first]), expected_us, 1.0) << "the first frame lands on the instant";
    EXPECT_DOUBLE_EQ(show_times[first], 0.0);
    int moved = 0;
    for (std::size_t i = 1; i < times.size(); ++i) {
        if (times[i] - times[i - 1] != 10'000) {
            ++moved;
            EXPECT_LE(i, first) << "the grid moved before the first frame";
            EXPECT_GE(times[i] - times[i - 1], 5'000) << "at least half a period between two ticks";
        }
    }
    EXPECT_EQ(moved, 1) << "the grid moved once";
    for (std::size_t i = first; i < times.size() && states[i] == player_state::playing; ++i) {
        EXPECT_NEAR(show_times[i], static_cast<double>(times[i]) / 1e6 - (at - 1'800'000'000.0), 1e-6)
            << "show time is the time since the cue, at tick " << i;
    }
}

TEST_F(ServeSession, APlayAlreadyLateStartsAtOnceWhereTheShowIsByNow) {
    // 0.5 s late (more than --late-start-ms): at once, the show where it would be by now, and the
    // envelope bringing the axis to it (40 units/s, 400 units/s²: it catches the moving show at
    // 1.1 s, after the peak at 1 s, which it therefore cuts at 19.6 units).
    const double base = realtime_base(m_clock);
    run(3, {{100, R"({"cmd": "play", "show": "up", "at": )" + std::to_string(base + 0.5) + "}"}});
    std::size_t playing = 0;
    while (playing < states.size() && states[playing] != player_state::playing) {
        ++playing;
    }
    ++playing; // the first frame: the tick after the one that left homing
    ASSERT_LT(playing, states.size());
    EXPECT_LE(playing, 102U) << "at once";
    EXPECT_NEAR(show_times[playing], static_cast<double>(times[playing]) / 1e6 - (base - 1'800'000'000.0 + 0.5), 1e-6)
        << "the show is where it would be by now";
    EXPECT_GT(show_times[playing], 0.5);
    std::size_t stopping = playing;
    while (stopping < states.size() && states[stopping] == player_state::playing) {
        ++stopping;
    }
    EXPECT_NEAR(static_cast<double>(stopping - playing), 150, 2) << "the last 1.5 s of the 2 s show";
    const auto v = values();
    ASSERT_FALSE(v.empty());
    EXPECT_LE(peak(v), 2000);
    EXPECT_GT(peak(v), 1900);
    for (std::size_t i = 1; i < v.size(); ++i) {
        EXPECT_LE(std::abs(v[i] - v[i - 1]), 40) << "within 40 units/s (40 counts a tick), write " << i;
    }
}

TEST_F(ServeSession, APlayLateByLessThanTheLateStartPlaysFromItsStart) {
    // 30 ms late (within --late-start-ms 50): it starts now, from its first frame, after homing.
    const double base = realtime_base(m_clock);
    run(3, {{100, R"({"cmd": "play", "show": "up", "at": )" + std::to_string(base + 1.0 - 0.03) + "}"}});
    std::size_t playing = 0;
    while (playing < states.size() && states[playing] != player_state::playing) {
        ++playing;
    }
    ++playing; // the first frame: the tick after the one that left homing
    ASSERT_LT(playing, states.size());
    EXPECT_DOUBLE_EQ(show_times[playing], 0.0);
    EXPECT_NEAR(peak(values()), 2000, 1);
}

// Home Assistant's discovery: one retained config per entity, one device for the player, the
// select listing the library, and buttons whose payloads are commands the player takes.
TEST_F(ServeSession, AnnouncesItselfToHomeAssistantWithOneDeviceAndUniqueIds) {
    m_session->announce();
    std::set<std::string> ids, components;
    for (const auto& [topic, payload] : published) {
        ASSERT_EQ(topic.rfind("homeassistant/", 0), 0u) << topic;
        ASSERT_NE(topic.find("/keyrig_head/"), std::string::npos) << topic;
        ASSERT_EQ(topic.substr(topic.size() - 7), "/config") << topic;
        const auto j = nlohmann::json::parse(payload);
        EXPECT_TRUE(ids.insert(j["unique_id"].get<std::string>()).second) << "unique: " << j["unique_id"];
        EXPECT_EQ(j["device"]["identifiers"], nlohmann::json::array({"keyrig_head"}));
        EXPECT_EQ(j["availability_topic"], "keyrig/head/availability");
        components.insert(topic.substr(14, topic.find('/', 14) - 14));
        if (j.contains("payload_press")) {
            EXPECT_EQ(j["command_topic"], "keyrig/head/cmd");
            EXPECT_TRUE(std::holds_alternative<kr::player::serve_command>(
                kr::player::parse_serve_command(j["payload_press"].get<std::string>())))
                << "a button's payload is a command: " << j["payload_press"];
        }
        if (topic.find("/select/") != std::string::npos) {
            EXPECT_EQ(j["options"], nlohmann::json::array({"high", "up"}));
            EXPECT_EQ(j["command_topic"], "keyrig/head/ha/show/set");
        }
    }
    EXPECT_EQ(published.size(), 8u) << "select, 3 buttons, 2 binary sensors, 2 sensors";
    EXPECT_EQ(components, (std::set<std::string>{"select", "button", "binary_sensor", "sensor"}));
    // Home Assistant restarted: it says so, and gets the configs again.
    published.clear();
    m_session->handle("homeassistant/status", "offline");
    EXPECT_TRUE(published.empty());
    m_session->handle("homeassistant/status", "online");
    EXPECT_EQ(published.size(), 8u);
}

TEST_F(ServeSession, HomeAssistantsSelectAndPlayButtonPlayTheSelectedShow) {
    run(4, {{5, R"({"cmd": "play"})"}, {10, "nope"}, {20, "high"}, {30, R"({"cmd": "play"})"}});
    // Tick 5: nothing selected yet; tick 10: "nope" is no show (both refused).
    ASSERT_EQ(answers.size(), 2u);
    EXPECT_EQ(answers[0].second["pointer"], "/show");
    EXPECT_NE(answers[1].second["error"].get<std::string>().find("no show \"nope\" to select"), std::string::npos);
    EXPECT_NEAR(peak(values()), 3000, 20) << "high played";
    ASSERT_FALSE(published.empty());
    EXPECT_EQ(published.back(), (std::pair<std::string, std::string>{"keyrig/head/ha/show", "high"}));
}

/// A soundtrack of silence: the simulated card plays nothing, only its clock counts.
class quiet_stream final : public kr::hal::audio_stream {
public:
    bool fill(std::int64_t, float* out, std::uint32_t count) noexcept override {
        std::fill(out, out + count * 2, 0.0f);
        return true;
    }
    [[nodiscard]] std::uint32_t channels() const noexcept override { return 2; }
    [[nodiscard]] std::uint32_t sample_rate() const noexcept override { return 48000; }
};

/// The positions published on `topic`, as JSON.
std::vector<nlohmann::json> positions_on(const std::vector<std::pair<std::string, std::string>>& published,
                                         const std::string& topic) {
    std::vector<nlohmann::json> out;
    for (const auto& [t, payload] : published) {
        if (t == topic) {
            out.push_back(nlohmann::json::parse(payload));
        }
    }
    return out;
}

TEST_F(ServeSession, AShowWithSoundFollowsTheCardAndLeadsItsGroupOnceTheCardHasLocked) {
    // "up" has a soundtrack, on a card 0.5 % fast (10 ms over the 2 s show: a show on the tick
    // clock would be that far off by its end). The player is no sync master, yet its play with
    // sound publishes the group's positions — only once the card has locked (before, the show
    // holds its first frame) — and they say where the sound is. "high", silent, after it: its
    // own positions only.
    kr::hal::sim::sim_audio_options ao;
    ao.rate_error_ppm = 5000;
    kr::hal::sim::sim_audio_output card(m_clock, ao);
    kr::player::shared_sound_card share(2, 48000);
    share.attach(card);
    std::vector<std::string> asked;
    publish_positions = true;
    rebuild([&](kr::player::serve_session_options& o, kr::player::serve_session_io& io) {
        o.groups = {"stage"};
        io.sound_for = [&](const std::string& name, const kr::show::show_model&, double,
                           std::uint32_t) -> std::variant<std::unique_ptr<kr::hal::audio_output>, std::string> {
            asked.push_back(name);
            if (name != "up") {
                return std::unique_ptr<kr::hal::audio_output>{};
            }
            return share.output_for(std::make_unique<quiet_stream>());
        };
    });
    run(6, {{10, R"({"cmd": "play", "show": "up"})"}, {400, R"({"cmd": "play", "show": "high"})"}});
    EXPECT_TRUE(answers.empty()) << answers.front().second.dump();
    EXPECT_EQ(asked, (std::vector<std::string>{"up", "high"}));

    const auto group = positions_on(published, "keyrig/group/stage/position");
    const auto own = positions_on(published, "keyrig/head/position");
    ASSERT_GE(group.size(), 10U);
    for (const auto& g : group) {
        EXPECT_EQ(g["show"], "up") << "only the play with sound leads the group";
    }
    EXPECT_GE(group.front()["play_time"].get<double>(), 0.15)
        << "nothing before the card's 16 readings (0.16 s): the show held its first frame meanwhile";
    std::size_t checked = 0;
    for (const auto& g : group) {
        // The sound at that instant: the card's true frame (the loop's clock is CLOCK_REALTIME
        // less 1.8e9 s here).
        const auto t = static_cast<micros>(std::llround((g["at"].get<double>() - 1'800'000'000.0) * 1e6));
        const double heard_s = card.true_frame_at(t) / 48000.0;
        if (g["play_time"].get<double>() > 1.0) {
            EXPECT_NEAR(g["play_time"].get<double>(), heard_s, 0.0015) << "at " << g["at"];
            ++checked;
        }
    }
    EXPECT_GE(checked, 5U);
    const bool high_positions = std::any_of(own.begin(), own.end(), [](const auto& j) { return j["show"] == "high"; });
    EXPECT_TRUE(high_positions) << "the silent play says where it is on its own topic";
    EXPECT_TRUE(share.loaded(nullptr)) << "the play with sound, retired, left the card";
}

TEST_F(ServeSession, AFollowerPlaysNoSoundtrackOfItsOwn) {
    int asked = 0;
    rebuild([&](kr::player::serve_session_options& o, kr::player::serve_session_io& io) {
        o.groups = {"stage"};
        o.follow = "stage";
        io.sound_for = [&](const std::string&, const kr::show::show_model&, double,
                           std::uint32_t) -> std::variant<std::unique_ptr<kr::hal::audio_output>, std::string> {
            ++asked;
            return std::string("a follower must not ask");
        };
    });
    run(3, {{10, R"({"cmd": "play", "show": "up"})"}});
    EXPECT_TRUE(answers.empty()) << answers.front().second.dump();
    EXPECT_EQ(asked, 0);
    EXPECT_NEAR(peak(values()), 2000, 20) << "it played (on its own clock: no master here)";
}

TEST_F(ServeSession, APlayWhoseSoundCannotBeOpenedIsRefusedAndNothingMoves) {
    rebuild([&](kr::player::serve_session_options&, kr::player::serve_session_io& io) {
        io.sound_for = [&](const std::string&, const kr::show::show_model&, double,
                           std::uint32_t) -> std::variant<std::unique_ptr<kr::hal::audio_output>, std::string> {
            return std::string("cannot open the audio \"gone.wav\": no such file");
        };
    });
    run(2, {{10, R"({"cmd": "play", "show": "up"})"}});
    ASSERT_EQ(answers.size(), 1U);
    EXPECT_EQ(answers[0].second["error"], "cannot open the audio \"gone.wav\": no such file");
    EXPECT_EQ(answers[0].second["pointer"], "/show");
    EXPECT_TRUE(values().empty()) << "nothing moved";
    EXPECT_EQ(states.back(), player_state::idle);
}

} // namespace

namespace {
TEST(ServeSubscriptions, EveryTopicTheSessionTakesMessagesFrom) {
    kr::player::serve_session_options o;
    o.name = "head";
    o.groups = {"hall", "stage"};
    o.follow = "hall";
    const std::vector<std::string> expected = {
        "keyrig/head/cmd",      "keyrig/group/hall/cmd",      "keyrig/group/stage/cmd", "keyrig/head/ha/show/set",
        "homeassistant/status", "keyrig/group/hall/position", "keyrig/head/look_at"};
    const auto topics = kr::player::serve_subscriptions(o);
    for (const std::string& t : expected) {
        EXPECT_NE(std::find(topics.begin(), topics.end(), t), topics.end()) << t;
    }
    o.ha_prefix.clear();
    o.follow.clear();
    EXPECT_EQ(kr::player::serve_subscriptions(o).size(), 4U) << "commands, groups' commands, look_at";
}
} // namespace
