// The Modbus backend against an independent slave: pymodbus 3.0 (tests/support/modbus_slave.py),
// over TCP on 127.0.0.1 and over RTU across a socat pty pair. Each test starts its own slave
// process (fresh port, readiness checked, stopped by PID) because several kill and restart it.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "kr/hal/libmodbus/modbus_master.hpp"
#include "kr/hal/modbus/modbus_output.hpp"
#include "kr/hal/posix/posix_clock.hpp"

namespace {
using namespace std::chrono_literals;
using namespace kr::hal;
using namespace kr::hal::modbus;

const std::string slave_script = KR_MODBUS_SLAVE_SCRIPT;

// A child process, killed and reaped on destruction.
class child_process {
public:
    explicit child_process(std::vector<std::string> argv) {
        m_pid = fork();
        if (m_pid == 0) {
            const int devnull = open("/dev/null", O_WRONLY);
            dup2(devnull, STDOUT_FILENO);
            dup2(devnull, STDERR_FILENO);
            std::vector<char*> args;
            for (auto& a : argv) {
                args.push_back(a.data());
            }
            args.push_back(nullptr);
            execv(args[0], args.data());
            _exit(127);
        }
    }
    ~child_process() { stop(); }
    child_process(const child_process&) = delete;
    child_process& operator=(const child_process&) = delete;
    void stop() {
        if (m_pid > 0) {
            kill(m_pid, SIGKILL);
            waitpid(m_pid, nullptr, 0);
            m_pid = -1;
        }
    }
    [[nodiscard]] bool running() const { return m_pid > 0 && waitpid(m_pid, nullptr, WNOHANG) == 0; }

private:
    pid_t m_pid = -1;
};

int free_port() {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
    socklen_t len = sizeof addr;
    getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
    close(fd);
    return ntohs(addr.sin_port);
}

bool port_accepts(int port) {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    const bool ok = connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
    close(fd);
    return ok;
}

template <typename Pred>
bool wait_for(Pred pred, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
        if (pred()) {
            return true;
        }
        std::this_thread::sleep_for(10ms);
    }
    return pred();
}

struct logged_write {
    int fc;
    int address;
    std::vector<int> values;
};

std::vector<logged_write> read_log(const std::filesystem::path& path) {
    std::vector<logged_write> out;
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line)) {
        const auto j = nlohmann::json::parse(line);
        out.push_back({j["fc"].get<int>(), j["address"].get<int>(), j["values"].get<std::vector<int>>()});
    }
    return out;
}

class ModbusTcp : public ::testing::Test {
protected:
    std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("keyrig-modbus-" + std::to_string(getpid()) + "-" +
                                                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::path log = dir / "slave.jsonl";
    int port = free_port();

    void SetUp() override {
        std::filesystem::remove_all(dir);
        std::filesystem::create_directories(dir);
    }
    void TearDown() override { std::filesystem::remove_all(dir); }

    std::unique_ptr<child_process> start_slave(std::vector<std::string> extra = {}) {
        std::vector<std::string> argv = {"/usr/bin/python3", slave_script, "--tcp", std::to_string(port),
                                         "--unit",           "1",          "--log", log.string()};
        argv.insert(argv.end(), extra.begin(), extra.end());
        auto p = std::make_unique<child_process>(argv);
        EXPECT_TRUE(wait_for([&] { return port_accepts(port); }, 10s)) << "the pymodbus slave did not start";
        return p;
    }

    link_settings tcp(std::chrono::microseconds timeout = 50ms) const {
        link_settings s;
        s.type = link_settings::kind::tcp;
        s.host = "127.0.0.1";
        s.port = port;
        s.response_timeout = timeout;
        return s;
    }
};

void expect_all_accounted(const output_counters& c) {
    EXPECT_EQ(c.written + c.dropped(), c.published)
        << "written " << c.written << " replaced " << c.dropped_replaced << " timeout " << c.dropped_timeout
        << " exception " << c.dropped_exception << " disconnected " << c.dropped_disconnected << " io "
        << c.dropped_io_error << " at stop " << c.dropped_at_stop;
}

TEST_F(ModbusTcp, MasterWritesWhatTheSlaveReceives) {
    const auto slave = start_slave();
    modbus_master master(tcp());
    ASSERT_EQ(master.connect(), status::ok) << master.error().message;
    const std::uint16_t values[] = {1000, 1500, 2000};
    register_bus& bus = master;
    EXPECT_EQ(bus.write_registers(1, 10, values), status::ok);
    const bool coils[] = {true, false, true};
    EXPECT_EQ(bus.write_coils(1, 5, coils), status::ok);
    const auto writes = read_log(log);
    ASSERT_EQ(writes.size(), 2u);
    EXPECT_EQ(writes[0].fc, 16);
    EXPECT_EQ(writes[0].address, 10);
    EXPECT_EQ(writes[0].values, (std::vector<int>{1000, 1500, 2000}));
    EXPECT_EQ(writes[1].fc, 15);
    EXPECT_EQ(writes[1].values, (std::vector<int>{1, 0, 1}));
}

TEST_F(ModbusTcp, FramesArriveInOrderInTheFewestRequests) {
    const auto slave = start_slave();
    modbus_master master(tcp());
    posix::posix_clock clock;
    modbus_output out(master, clock);
    out.start();
    ASSERT_TRUE(wait_for([&] { return out.link_up(); }, 5s));
    constexpr int frames = 30;
    for (int n = 1; n <= frames; ++n) {
        output_frame& f = out.frame();
        f.clear();
        // Registers 10, 11, 12 (one FC16), 40 (another), and coil 3: three requests a frame.
        f.add_register(1, 12, static_cast<std::uint16_t>(n + 2));
        f.add_register(1, 10, static_cast<std::uint16_t>(n));
        f.add_register(1, 11, static_cast<std::uint16_t>(n + 1));
        f.add_register(1, 40, static_cast<std::uint16_t>(100 + n));
        f.add_coil(1, 3, n % 2 == 1);
        out.publish();
        std::this_thread::sleep_for(10ms);
    }
    ASSERT_TRUE(wait_for([&] { return out.counters().written + out.counters().dropped() == frames; }, 5s));
    out.stop();
    const output_counters c = out.counters();
    expect_all_accounted(c);
    EXPECT_GE(c.written, static_cast<std::uint64_t>(frames) - 3); // a frame may be replaced, rarely
    const auto writes = read_log(log);
    int last = 0;
    for (const auto& w : writes) {
        if (w.fc == 16 && w.address == 10) {
            ASSERT_EQ(w.values.size(), 3u);
            EXPECT_GT(w.values[0], last); // in order, never a stale frame after a newer one
            last = w.values[0];
            EXPECT_EQ(w.values[1], w.values[0] + 1);
            EXPECT_EQ(w.values[2], w.values[0] + 2);
        }
    }
    EXPECT_EQ(last, frames); // the newest frame always arrives
    EXPECT_EQ(c.requests, 3 * c.written);
}

TEST_F(ModbusTcp, ExceptionReplyIsCountedAndTheLinkStays) {
    const auto slave = start_slave({"--illegal", "100-199"});
    modbus_master master(tcp());
    ASSERT_EQ(master.connect(), status::ok);
    register_bus& bus = master;
    const std::uint16_t v[] = {7};
    EXPECT_EQ(bus.write_registers(1, 150, v), status::exception_reply);
    EXPECT_NE(master.error().message.find("address"), std::string::npos) << master.error().message;
    EXPECT_TRUE(master.connected());
    EXPECT_EQ(bus.write_registers(1, 10, v), status::ok);
}

TEST_F(ModbusTcp, SilentSlaveTimesOutAtTheConfiguredTimeout) {
    // The slave serves unit 1 only: a request for unit 2 is never answered.
    const auto slave = start_slave();
    modbus_master master(tcp(80ms));
    ASSERT_EQ(master.connect(), status::ok);
    register_bus& bus = master;
    const std::uint16_t v[] = {1};
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(bus.write_registers(2, 10, v), status::timeout);
    const auto waited = std::chrono::steady_clock::now() - t0;
    EXPECT_GE(waited, 70ms);
    EXPECT_LT(waited, 450ms); // the configured 80 ms, not libmodbus's 500 ms default
    EXPECT_EQ(bus.write_registers(1, 10, v), status::ok);
}

TEST_F(ModbusTcp, LateReplyDoesNotPoisonLaterRequests) {
    // The first write is answered after 150 ms, past the 50 ms timeout; the late reply must not
    // be taken as the answer to the next request.
    const auto slave = start_slave({"--delay-ms", "150", "--delay-first", "1"});
    modbus_master master(tcp(50ms));
    ASSERT_EQ(master.connect(), status::ok);
    register_bus& bus = master;
    const std::uint16_t a[] = {11}, b[] = {22}, c[] = {33};
    EXPECT_EQ(bus.write_registers(1, 10, a), status::timeout);
    std::this_thread::sleep_for(200ms); // the late reply arrives meanwhile
    EXPECT_EQ(bus.write_registers(1, 11, b), status::ok) << master.error().message;
    EXPECT_EQ(bus.write_registers(1, 12, c), status::ok) << master.error().message;
}

TEST_F(ModbusTcp, SlaveKilledAndRestartedMidRun) {
    auto slave = start_slave();
    modbus_master master(tcp());
    posix::posix_clock clock;
    modbus_output out(master, clock, backoff_settings{10ms, 100ms});
    out.start();
    ASSERT_TRUE(wait_for([&] { return out.link_up(); }, 5s));
    std::uint16_t n = 0;
    auto publish_for = [&](std::chrono::milliseconds span) {
        const auto end = std::chrono::steady_clock::now() + span;
        std::chrono::steady_clock::duration longest{};
        while (std::chrono::steady_clock::now() < end) {
            const auto t0 = std::chrono::steady_clock::now();
            output_frame& f = out.frame();
            f.clear();
            f.add_register(1, 10, ++n);
            out.publish();
            longest = std::max(longest, std::chrono::steady_clock::now() - t0);
            std::this_thread::sleep_for(5ms);
        }
        return longest;
    };
    publish_for(300ms);
    slave->stop(); // killed mid-run
    const auto longest_while_down = publish_for(400ms);
    slave = start_slave(); // back on the same port
    publish_for(600ms);
    ASSERT_TRUE(
        wait_for([&] { return out.counters().written + out.counters().dropped() == out.counters().published; }, 5s));
    out.stop();
    const output_counters c = out.counters();
    expect_all_accounted(c);
    EXPECT_GE(c.reconnects, 1u);
    EXPECT_GT(c.dropped_disconnected + c.dropped_replaced, 0u); // frames lost while the slave was gone
    // Publishing never waited for the dead device (a blocking write would take ≥ the timeout).
    EXPECT_LT(longest_while_down, 40ms);
    const auto writes = read_log(log);
    ASSERT_FALSE(writes.empty());
    EXPECT_EQ(writes.back().values.at(0), n); // after the restart, up to the newest frame
}

TEST(ModbusRtu, FramesCrossASerialLine) {
    // A socat pty pair: the master on one end, the pymodbus RTU slave on the other.
    const auto dir = std::filesystem::temp_directory_path() / ("keyrig-rtu-" + std::to_string(getpid()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    const auto a = dir / "ttyA", b = dir / "ttyB", log = dir / "slave.jsonl";
    child_process socat({"/usr/bin/socat", "pty,raw,echo=0,link=" + a.string(), "pty,raw,echo=0,link=" + b.string()});
    ASSERT_TRUE(wait_for([&] { return std::filesystem::exists(a) && std::filesystem::exists(b); }, 5s));
    child_process slave({"/usr/bin/python3", slave_script, "--rtu", b.string(), "--unit", "3", "--log", log.string()});
    link_settings s;
    s.type = link_settings::kind::rtu;
    s.device = a.string();
    s.baud = 115200;
    s.response_timeout = 100ms;
    modbus_master master(s);
    ASSERT_EQ(master.connect(), status::ok) << master.error().message;
    register_bus& bus = master;
    const std::uint16_t v[] = {1234, 4321};
    // The slave needs a moment to open its end: retry until it answers.
    ASSERT_TRUE(wait_for([&] { return bus.write_registers(3, 20, v) == status::ok; }, 10s)) << master.error().message;
    const bool illegal_unit_ok = bus.write_registers(4, 20, v) == status::ok;
    EXPECT_FALSE(illegal_unit_ok); // nobody serves unit 4: timeout
    const auto writes = read_log(log);
    ASSERT_FALSE(writes.empty());
    EXPECT_EQ(writes.back().address, 20);
    EXPECT_EQ(writes.back().values, (std::vector<int>{1234, 4321}));
    master.disconnect();
    std::filesystem::remove_all(dir);
}

} // namespace
