// A player's connection to an MQTT broker (mosquitto, through libmosquitto): what `keyrig serve`
// hears commands on and publishes its status to. The connection lives on a thread of its own —
// connecting, reading, writing, and reconnecting after a lost broker with a backoff of 0.5 s
// doubling to 30 s — so nothing that calls it ever waits on the network, and a lost broker
// never stops or stalls a show.
//
// On every connect it subscribes to its topics (QoS 1) and publishes "online", retained, to its
// availability topic; the broker publishes the last will "offline" (retained) there when the
// connection dies without a goodbye (a kill -9, a cable), and close() says "offline" itself.
// Messages that arrive wait in a bounded inbox for whoever serves them (not the tick).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <variant>
#include <vector>

struct mosquitto;
struct mosquitto_message;

namespace kr::player {

struct mqtt_options {
    std::string host = "localhost";
    int port = 1883;
    std::string client_id;           ///< unique per player (the broker drops a second one)
    std::string availability_topic;  ///< "online" / "offline", retained (empty: none)
    std::vector<std::string> topics; ///< subscribed at every connect, QoS 1 (wildcards allowed)
    int keepalive_s = 5;             ///< 5 … 65535: the broker declares us gone after 1.5 × this of silence
    std::size_t inbox_capacity = 256;
    /// Called on the link's thread after every connect (to republish what is retained):
    /// it may publish, and must not block.
    std::function<void()> on_connect;
};

struct mqtt_message {
    std::string topic;
    std::string payload;
};

struct mqtt_counters {
    std::uint32_t connects = 0;         ///< successful connects (the first included)
    std::uint32_t connect_failures = 0; ///< attempts that found no broker (or were refused)
    std::uint32_t disconnects = 0;      ///< connections lost (a goodbye of ours not counted)
    std::uint64_t received = 0;         ///< messages put in the inbox
    std::uint64_t inbox_dropped = 0;    ///< messages dropped, the inbox full (the oldest go)
    std::uint64_t published = 0;        ///< messages handed to the library
    std::uint64_t publish_failed = 0;   ///< refused by the library (no memory, too large)
    std::string last_failure;           ///< why the last connect failed (empty: none yet)
};

class mqtt_link {
public:
    /// Starts the link's thread; it connects when it can (a broker that is down is retried).
    /// Fails only on what retrying cannot mend (the library, an empty client id).
    [[nodiscard]] static std::variant<std::unique_ptr<mqtt_link>, std::string> open(const mqtt_options& options);
    ~mqtt_link();
    mqtt_link(const mqtt_link&) = delete;
    mqtt_link& operator=(const mqtt_link&) = delete;

    /// Queues a message for the broker and returns at once (while disconnected, QoS 1 messages
    /// wait in the library and go out after the reconnect). Any thread but the tick's.
    bool publish(const std::string& topic, const std::string& payload, int qos, bool retain);
    /// The next message, waiting up to `timeout` for one.
    [[nodiscard]] std::optional<mqtt_message> next(std::chrono::milliseconds timeout);
    [[nodiscard]] bool connected() const noexcept { return m_connected.load(); }
    /// Waits up to `timeout` until the broker has acknowledged every QoS 1 message published so
    /// far (before a close that must not lose them); false if it has not.
    bool flush(std::chrono::milliseconds timeout);
    [[nodiscard]] mqtt_counters counters() const;
    /// Says "offline" (retained), disconnects and stops the thread. Also done by the destructor.
    void close();

private:
    explicit mqtt_link(const mqtt_options& options);
    void run();
    static void connected_cb(mosquitto*, void* self, int rc);
    static void disconnected_cb(mosquitto*, void* self, int rc);
    static void message_cb(mosquitto*, void* self, const mosquitto_message* m);
    static void published_cb(mosquitto*, void* self, int mid);
    void say_goodbye();

    mqtt_options m_options;
    mosquitto* m_mosq = nullptr;
    std::thread m_thread;
    std::atomic<bool> m_quit{false};
    std::atomic<bool> m_connected{false};
    std::atomic<int> m_acked_mid{0}; ///< the newest message the broker acknowledged
    mutable std::mutex m_mutex;      // the inbox and the counters
    std::condition_variable m_arrived;
    std::deque<mqtt_message> m_inbox;
    std::set<int> m_awaiting;    ///< message ids of publish()'s QoS 1 messages not yet acknowledged
    std::set<int> m_acked_early; ///< acknowledged before publish() had noted them (or the link's own)
    mqtt_counters m_counters;
};

} // namespace kr::player
