#include "kr/firmware/boards/linux/mqtt_link.hpp"

#include <mosquitto.h>

#include <algorithm>
#include <cstring>

namespace kr::player {

namespace {

std::once_flag g_library;

} // namespace

std::variant<std::unique_ptr<mqtt_link>, std::string> mqtt_link::open(const mqtt_options& options) {
    if (options.client_id.empty()) {
        return std::string("an MQTT client id is needed (the player's name)");
    }
    if (options.keepalive_s < 5 || options.keepalive_s > 65535) {
        return std::string("MQTT keepalive must be 5 … 65535 s (libmosquitto's range)");
    }
    std::call_once(g_library, [] { mosquitto_lib_init(); });
    std::unique_ptr<mqtt_link> link(new mqtt_link(options));
    link->m_mosq = mosquitto_new(options.client_id.c_str(), true, link.get());
    if (link->m_mosq == nullptr) {
        return std::string("libmosquitto could not make a client: ") + std::strerror(errno);
    }
    mosquitto_threaded_set(link->m_mosq, true); // publish() comes from other threads than the loop
    mosquitto_connect_callback_set(link->m_mosq, &mqtt_link::connected_cb);
    mosquitto_disconnect_callback_set(link->m_mosq, &mqtt_link::disconnected_cb);
    mosquitto_message_callback_set(link->m_mosq, &mqtt_link::message_cb);
    mosquitto_publish_callback_set(link->m_mosq, &mqtt_link::published_cb);
    if (!options.availability_topic.empty()) {
        const char offline[] = "offline";
        if (const int rc = mosquitto_will_set(link->m_mosq, options.availability_topic.c_str(),
                                              static_cast<int>(std::strlen(offline)), offline, 1, true);
            rc != MOSQ_ERR_SUCCESS) {
            return std::string("MQTT last will on ") + options.availability_topic + ": " + mosquitto_strerror(rc);
        }
    }
    link->m_thread = std::thread([l = link.get()] { l->run(); });
    return link;
}

mqtt_link::mqtt_link(const mqtt_options& options) : m_options(options) {}

mqtt_link::~mqtt_link() {
    close();
    if (m_mosq != nullptr) {
        mosquitto_destroy(m_mosq);
    }
}

void mqtt_link::close() {
    m_quit = true;
    if (m_thread.joinable()) {
        m_thread.join();
    }
}

void mqtt_link::run() {
    using std::chrono::milliseconds;
    constexpr milliseconds first_backoff{500}, longest_backoff{30'000};
    milliseconds backoff = first_backoff;
    bool ever = false;   // connected once: from then on mosquitto_reconnect (same session)
    bool socket = false; // a TCP connection (its CONNACK may still be due)
    auto wait = [&] {    // the backoff, cut short by close()
        const auto until = std::chrono::steady_clock::now() + backoff;
        while (!m_quit && std::chrono::steady_clock::now() < until) {
            std::this_thread::sleep_for(milliseconds(20));
        }
        backoff = std::min(backoff * 2, longest_backoff);
    };
    while (!m_quit) {
        if (!socket) {
            const int rc =
                ever ? mosquitto_reconnect(m_mosq)
                     : mosquitto_connect(m_mosq, m_options.host.c_str(), m_options.port, m_options.keepalive_s);
            if (rc != MOSQ_ERR_SUCCESS) {
                {
                    std::lock_guard lock(m_mutex);
                    ++m_counters.connect_failures;
                    m_counters.last_failure = rc == MOSQ_ERR_ERRNO ? std::strerror(errno) : mosquitto_strerror(rc);
                }
                wait();
                continue;
            }
            ever = true;
            socket = true;
        }
        if (mosquitto_loop(m_mosq, 50, 1) != MOSQ_ERR_SUCCESS) {
            socket = false;
            m_connected = false;
            wait();
        } else if (m_connected) {
            backoff = first_backoff;
        }
    }
    if (socket && m_connected) {
        say_goodbye();
    }
}

void mqtt_link::say_goodbye() {
    // "offline" ourselves (a clean disconnect does not fire the last will), waited for up to 1 s.
    int mid = 0;
    if (!m_options.availability_topic.empty() && mosquitto_publish(m_mosq, &mid, m_options.availability_topic.c_str(),
                                                                   7, "offline", 1, true) == MOSQ_ERR_SUCCESS) {
        const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(1);
        while (m_acked_mid.load() != mid && std::chrono::steady_clock::now() < until) {
            if (mosquitto_loop(m_mosq, 20, 1) != MOSQ_ERR_SUCCESS) {
                break;
            }
        }
    }
    mosquitto_disconnect(m_mosq);
    (void)mosquitto_loop(m_mosq, 20, 1);
    m_connected = false;
}

bool mqtt_link::flush(std::chrono::milliseconds timeout) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < until) {
        {
            std::lock_guard lock(m_mutex);
            if (m_awaiting.empty()) {
                return true;
            }
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::lock_guard lock(m_mutex);
    return m_awaiting.empty();
}

bool mqtt_link::publish(const std::string& topic, const std::string& payload, int qos, bool retain) {
    int mid = 0;
    const int rc =
        mosquitto_publish(m_mosq, &mid, topic.c_str(), static_cast<int>(payload.size()), payload.data(), qos, retain);
    std::lock_guard lock(m_mutex);
    // Without a connection QoS 1 and 2 messages wait in the library (MOSQ_ERR_NO_CONN for QoS 0).
    const bool queued = rc == MOSQ_ERR_SUCCESS || (rc == MOSQ_ERR_NO_CONN && qos > 0);
    ++(queued ? m_counters.published : m_counters.publish_failed);
    // Its acknowledgement may have come (on the link's thread) before this call returned.
    if (queued && qos > 0 && m_acked_early.erase(mid) == 0) {
        m_awaiting.insert(mid);
    }
    return queued;
}

std::optional<mqtt_message> mqtt_link::next(std::chrono::milliseconds timeout) {
    std::unique_lock lock(m_mutex);
    if (!m_arrived.wait_for(lock, timeout, [&] { return !m_inbox.empty(); })) {
        return std::nullopt;
    }
    mqtt_message m = std::move(m_inbox.front());
    m_inbox.pop_front();
    return m;
}

mqtt_counters mqtt_link::counters() const {
    std::lock_guard lock(m_mutex);
    return m_counters;
}

void mqtt_link::connected_cb(mosquitto* mosq, void* self, int rc) {
    auto* l = static_cast<mqtt_link*>(self);
    if (rc != 0) { // refused (bad id, not authorised): the loop retries with backoff
        std::lock_guard lock(l->m_mutex);
        ++l->m_counters.connect_failures;
        l->m_counters.last_failure = mosquitto_connack_string(rc);
        return;
    }
    for (const std::string& topic : l->m_options.topics) {
        (void)mosquitto_subscribe(mosq, nullptr, topic.c_str(), 1);
    }
    if (!l->m_options.availability_topic.empty()) {
        (void)mosquitto_publish(mosq, nullptr, l->m_options.availability_topic.c_str(), 6, "online", 1, true);
    }
    {
        std::lock_guard lock(l->m_mutex);
        ++l->m_counters.connects;
    }
    l->m_connected = true;
    if (l->m_options.on_connect) {
        l->m_options.on_connect();
    }
}

void mqtt_link::disconnected_cb(mosquitto*, void* self, int rc) {
    auto* l = static_cast<mqtt_link*>(self);
    l->m_connected = false;
    if (rc != 0) { // 0: our own goodbye
        std::lock_guard lock(l->m_mutex);
        ++l->m_counters.disconnects;
    }
}

void mqtt_link::message_cb(mosquitto*, void* self, const mosquitto_message* m) {
    auto* l = static_cast<mqtt_link*>(self);
    {
        std::lock_guard lock(l->m_mutex);
        if (l->m_inbox.size() >= l->m_options.inbox_capacity) {
            l->m_inbox.pop_front();
            ++l->m_counters.inbox_dropped;
        }
        std::string payload;
        if (m->payload != nullptr && m->payloadlen > 0) {
            payload.assign(static_cast<const char*>(m->payload), static_cast<std::size_t>(m->payloadlen));
        }
        l->m_inbox.push_back({m->topic, std::move(payload)});
        ++l->m_counters.received;
    }
    l->m_arrived.notify_one();
}

void mqtt_link::published_cb(mosquitto*, void* self, int mid) {
    auto* l = static_cast<mqtt_link*>(self);
    l->m_acked_mid = mid;
    std::lock_guard lock(l->m_mutex);
    if (l->m_awaiting.erase(mid) == 0) {
        if (l->m_acked_early.size() > 64) {
            l->m_acked_early.clear(); // the link's own "online"s: never awaited
        }
        l->m_acked_early.insert(mid);
    }
}

} // namespace kr::player
