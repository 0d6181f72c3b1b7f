// The MQTT link (firmware/boards/linux/mqtt_link.hpp) against the real broker: mosquitto on the
// loopback address, started by the test on a free port, and mosquitto's own clients
// (mosquitto_sub, mosquitto_pub) as the other side — what Home Assistant or a show controller
// would be. Waits are "until it happens, at most N s": nothing here measures time.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>

#include "kr/firmware/boards/linux/mqtt_link.hpp"

namespace {

using namespace std::chrono_literals;
using kr::player::mqtt_link;
using kr::player::mqtt_options;

int free_port() {
    const int s = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
    socklen_t n = sizeof a;
    ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &n);
    ::close(s);
    return ntohs(a.sin_port);
}

bool accepts(int port) {
    const int s = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    const bool ok = ::connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    ::close(s);
    return ok;
}

bool eventually(const std::function<bool()>& what, std::chrono::milliseconds at_most) {
    const auto until = std::chrono::steady_clock::now() + at_most;
    while (std::chrono::steady_clock::now() < until) {
        if (what()) {
            return true;
        }
        std::this_thread::sleep_for(20ms);
    }
    return what();
}

// mosquitto on 127.0.0.1:port, no persistence (a restart forgets retained messages, as a broker
// that lost its disk would).
class broker {
public:
    broker()
        : m_port(free_port()), m_dir(std::filesystem::temp_directory_path() / ("kr-mqtt-" + std::to_string(getpid()))) {
        std::filesystem::create_directories(m_dir);
        std::ofstream(m_dir / "broker.conf") << "listener " << m_port << " 127.0.0.1\nallow_anonymous true\n"
                                             << "persistence false\nlog_dest none\n";
        start();
    }
    ~broker() {
        stop();
        std::filesystem::remove_all(m_dir);
    }
    void start() {
        m_pid = fork();
        if (m_pid == 0) {
            const std::string conf = (m_dir / "broker.conf").string();
            execl("/usr/sbin/mosquitto", "mosquitto", "-c", conf.c_str(), static_cast<char*>(nullptr));
            _exit(127);
        }
        ASSERT_TRUE(eventually([&] { return accepts(m_port); }, 10s)) << "mosquitto did not start";
    }
    void stop() {
        if (m_pid > 0) {
            kill(m_pid, SIGTERM);
            waitpid(m_pid, nullptr, 0);
            m_pid = -1;
        }
    }
    [[nodiscard]] int port() const { return m_port; }

    // mosquitto_sub: the first message on `topic` (a retained one at once), or "" after 5 s.
    [[nodiscard]] std::string first_on(const std::string& topic) const {
        return run("mosquitto_sub -h 127.0.0.1 -p " + std::to_string(m_port) + " -t '" + topic + "' -C 1 -W 5");
    }
    bool publish(const std::string& topic, const std::string& payload) const {
        return std::system(("mosquitto_pub -h 127.0.0.1 -p " + std::to_string(m_port) + " -q 1 -t '" + topic +
                            "' -m '" + payload + "'")
                               .c_str()) == 0;
    }

private:
    static std::string run(const std::string& command) {
        std::string out;
        if (FILE* p = popen(command.c_str(), "r")) {
            std::array<char, 256> buf{};
            while (fgets(buf.data(), buf.size(), p) != nullptr) {
                out += buf.data();
            }
            pclose(p);
        }
        while (!out.empty() && out.back() == '\n') {
            out.pop_back();
        }
        return out;
    }
    int m_port;
    std::filesystem::path m_dir;
    pid_t m_pid = -1;
};

mqtt_options options_for(const broker& b, const std::string& name) {
    mqtt_options o;
    o.host = "127.0.0.1";
    o.port = b.port();
    o.client_id = "keyrig-" + name;
    o.availability_topic = "keyrig/" + name + "/availability";
    o.topics = {"keyrig/" + name + "/cmd", "keyrig/group/+/cmd"};
    return o;
}

std::unique_ptr<mqtt_link> open_link(const mqtt_options& o) {
    auto opened = mqtt_link::open(o);
    if (auto* why = std::get_if<std::string>(&opened)) {
        ADD_FAILURE() << *why;
        return nullptr;
    }
    return std::move(std::get<std::unique_ptr<mqtt_link>>(opened));
}

TEST(MqttLink, SaysOnlineRetainedWhenConnectedAndOfflineWhenClosed) {
    broker b;
    auto link = open_link(options_for(b, "head"));
    ASSERT_TRUE(link);
    ASSERT_TRUE(eventually([&] { return link->connected(); }, 10s)) << link->counters().last_failure;
    EXPECT_EQ(b.first_on("keyrig/head/availability"), "online") << "retained: a client that comes later sees it";
    for (int i = 0; i < 20; ++i) {
        ASSERT_TRUE(link->publish("keyrig/head/n", std::to_string(i), 1, true));
    }
    EXPECT_TRUE(link->flush(5s)) << "every QoS 1 message acknowledged";
    EXPECT_EQ(b.first_on("keyrig/head/n"), "19");
    link->close();
    EXPECT_EQ(b.first_on("keyrig/head/availability"), "offline");
    EXPECT_EQ(link->counters().connects, 1u);
}

TEST(MqttLink, HandsOverTheCommandsOfItsOwnTopicAndItsGroups) {
    broker b;
    auto link = open_link(options_for(b, "head"));
    ASSERT_TRUE(link);
    ASSERT_TRUE(eventually([&] { return link->connected(); }, 10s));
    std::this_thread::sleep_for(200ms); // the SUBACK: subscriptions follow the CONNACK
    ASSERT_TRUE(b.publish("keyrig/head/cmd", R"({"cmd": "stop"})"));
    ASSERT_TRUE(b.publish("keyrig/group/hall/cmd", R"({"cmd": "play", "show": "greeting"})"));
    ASSERT_TRUE(b.publish("keyrig/other/cmd", R"({"cmd": "estop"})")); // not ours: never seen
    const auto first = link->next(5s);
    ASSERT_TRUE(first);
    EXPECT_EQ(first->topic, "keyrig/head/cmd");
    EXPECT_EQ(first->payload, R"({"cmd": "stop"})");
    const auto second = link->next(5s);
    ASSERT_TRUE(second);
    EXPECT_EQ(second->topic, "keyrig/group/hall/cmd");
    EXPECT_FALSE(link->next(500ms)) << "another player's topic";
}

TEST(MqttLink, TheBrokerSaysOfflineForAPlayerKilledWithoutAGoodbye) {
    broker b;
    const mqtt_options o = options_for(b, "prop");
    const pid_t child = fork();
    if (child == 0) { // a player that will be killed -9
        auto opened = mqtt_link::open(o);
        while (true) {
            pause();
        }
    }
    ASSERT_GT(child, 0);
    EXPECT_EQ(b.first_on("keyrig/prop/availability"), "online");
    kill(child, SIGKILL);
    waitpid(child, nullptr, 0);
    EXPECT_EQ(b.first_on("keyrig/prop/availability"), "offline") << "the last will";
}

TEST(MqttLink, ReconnectsWhenTheBrokerComesBackAndSubscribesAgain) {
    broker b;
    auto link = open_link(options_for(b, "head"));
    ASSERT_TRUE(link);
    ASSERT_TRUE(eventually([&] { return link->connected(); }, 10s));
    b.stop();
    ASSERT_TRUE(eventually([&] { return !link->connected(); }, 10s)) << "the lost broker is noticed";
    EXPECT_TRUE(link->publish("keyrig/head/status", R"({"state": "playing"})", 1, true))
        << "QoS 1 waits for the broker, it does not fail";
    b.start();
    ASSERT_TRUE(eventually([&] { return link->connected(); }, 20s)) << "back after the backoff";
    EXPECT_EQ(link->counters().connects, 2u);
    EXPECT_GE(link->counters().disconnects, 1u);
    EXPECT_EQ(b.first_on("keyrig/head/availability"), "online") << "said again after the reconnect";
    EXPECT_EQ(b.first_on("keyrig/head/status"), R"({"state": "playing"})") << "what waited went out";
    std::this_thread::sleep_for(200ms);
    ASSERT_TRUE(b.publish("keyrig/head/cmd", R"({"cmd": "reset"})"));
    const auto m = link->next(5s);
    ASSERT_TRUE(m) << "subscribed again";
    EXPECT_EQ(m->payload, R"({"cmd": "reset"})");
}

TEST(MqttLink, WaitsForABrokerThatIsNotThereYet) {
    broker b;
    b.stop();
    auto link = open_link(options_for(b, "late"));
    ASSERT_TRUE(link);
    ASSERT_TRUE(eventually([&] { return link->counters().connect_failures >= 1; }, 10s));
    EXPECT_FALSE(link->connected());
    b.start();
    ASSERT_TRUE(eventually([&] { return link->connected(); }, 20s));
    EXPECT_EQ(b.first_on("keyrig/late/availability"), "online");
}

TEST(MqttLink, RefusesToOpenWithoutAClientId) {
    mqtt_options o;
    auto opened = mqtt_link::open(o);
    ASSERT_TRUE(std::holds_alternative<std::string>(opened));
    EXPECT_NE(std::get<std::string>(opened).find("client id"), std::string::npos);
}

} // namespace
