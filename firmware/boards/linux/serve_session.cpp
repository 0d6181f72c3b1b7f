#include "kr/firmware/boards/linux/serve_session.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "kr/firmware/boards/linux/look_at.hpp"

namespace kr::player {

serve_session::serve_session(const rig::rig_model& rig, rig::show_library library, std::vector<output_sink*> sinks,
                             triggers& inputs, serve_stage& stage, serve_session_options options, serve_session_io io)
    : m_rig(rig), m_library(std::move(library)), m_sinks(std::move(sinks)), m_inputs(inputs), m_stage(stage),
      m_options(std::move(options)), m_io(std::move(io)) {
    m_inputs.accept_commands(); // plays start on command and go idle after the show, not done
    m_ha = {m_options.ha_prefix, m_options.name, m_options.version};
    if (!m_options.follow.empty()) {
        m_follow_topic = "keyrig/group/" + m_options.follow + "/position";
    }
    m_look_at_topic = "keyrig/" + m_options.name + "/look_at";
}

std::vector<std::string> serve_subscriptions(const serve_session_options& options) {
    const std::string base = "keyrig/" + options.name;
    std::vector<std::string> topics = {base + "/cmd"};
    for (const std::string& g : options.groups) {
        topics.push_back("keyrig/group/" + g + "/cmd");
    }
    if (!options.ha_prefix.empty()) {
        const ha_player ha{options.ha_prefix, options.name, ""};
        topics.push_back(ha_select_topic(ha));
        topics.push_back(ha_status_topic(ha));
    }
    if (!options.follow.empty()) {
        topics.push_back("keyrig/group/" + options.follow + "/position");
    }
    topics.push_back(base + "/look_at");
    return topics;
}

// {"x": 1.2, "y": 0.4, "z": 1.6, "frame": "room", "ttl_ms": 2000}: every live pan-tilt of the
// rig aims there until the time to live is over (its own ttl_ms unless the point gives one).
void serve_session::look_at(const std::string& topic, const std::string& payload) {
    const nlohmann::json j = nlohmann::json::parse(payload, nullptr, false);
    if (j.is_discarded()) {
        refuse(topic, payload, "", "not JSON");
        return;
    }
    if (!j.is_object()) {
        refuse(topic, payload, "", "a point is an object like {\"x\": 1.2, \"y\": 0.4, \"z\": 1.6}");
        return;
    }
    for (const auto& [key, value] : j.items()) {
        if (key != "x" && key != "y" && key != "z" && key != "frame" && key != "ttl_ms") {
            refuse(topic, payload, "/" + key,
                   "unknown member \"" + key + "\" (a point takes x, y, z, frame and ttl_ms)");
            return;
        }
    }
    core::vec3<double> p{};
    for (auto [name, out] : {std::pair{"x", &p.x}, std::pair{"y", &p.y}, std::pair{"z", &p.z}}) {
        if (!j.contains(name) || !j[name].is_number() || !std::isfinite(j[name].get<double>()) ||
            std::abs(j[name].get<double>()) > 1e4) {
            refuse(topic, payload, std::string("/") + name,
                   std::string("\"") + name + "\" must be a number of metres, -10000 … 10000");
            return;
        }
        *out = j[name].get<double>();
    }
    point_frame frame = point_frame::room;
    if (j.contains("frame")) {
        if (j["frame"] == "mount") {
            frame = point_frame::mount;
        } else if (j["frame"] != "room") {
            refuse(topic, payload, "/frame",
                   "\"frame\" must be \"room\" (the default) or \"mount\" (the head's own axes)");
            return;
        }
    }
    std::optional<double> ttl_ms;
    if (j.contains("ttl_ms")) {
        if (!j["ttl_ms"].is_number() || !(j["ttl_ms"].get<double>() >= 10 && j["ttl_ms"].get<double>() <= 3.6e6)) {
            refuse(topic, payload, "/ttl_ms", "\"ttl_ms\" must be a number of milliseconds, 10 … 3600000");
            return;
        }
        ttl_ms = j["ttl_ms"].get<double>();
    }
    live_aims aims;
    std::size_t n = 0;
    const core::micros now = m_io.loop_clock_us();
    for (std::size_t i = 0; i < m_rig.outputs.size() && n < live_aims::capacity; ++i) {
        const rig::output_model& o = m_rig.outputs[i];
        if (o.kind != rig::output_kind::pan_tilt || !o.live) {
            continue;
        }
        const auto q = look_at_orientation(o, p, frame);
        if (!q) {
            refuse(topic, payload, "", "the point is at the pivot of " + o.channel + ": no direction to look in");
            return;
        }
        const double ttl_us = ttl_ms.value_or(o.ttl_ms) * 1000;
        aims.aims[n++] = {true, i, q->w, q->x, q->y, q->z, now + static_cast<core::micros>(std::llround(ttl_us))};
    }
    if (n == 0) {
        refuse(topic, payload, "", "the rig has no live pan-tilt output (\"live\": true) to aim");
        return;
    }
    m_aims->back() = aims;
    m_aims->publish();
    ++m_look_at_points;
}

double realtime_minus_loop_us(const serve_session_io& io) {
    double offset = 0;
    core::micros best = INT64_MAX;
    for (int attempt = 0; attempt < 8 && best > 2; ++attempt) {
        const core::micros before = io.loop_clock_us();
        const double realtime_us = io.realtime_s() * 1e6;
        const core::micros after = io.loop_clock_us();
        if (after - before < best) {
            best = after - before;
            offset = realtime_us - (static_cast<double>(before) + static_cast<double>(after)) / 2;
        }
    }
    return offset;
}

play_position position_of(const player& p, std::uint32_t play, core::micros tick_at) noexcept {
    play_position pos{play, tick_at, p.play_time_us(), p.show_time()};
    pos.audio = p.audio() != nullptr;
    pos.settled = !pos.audio || p.audio()->stats().locked;
    return pos;
}

void serve_session::publish_position(const play_position& p) {
    // Before its card has locked a play with sound holds its first frame: it says where it is
    // once its clock is set (its followers, cued alike, run on their own clocks meanwhile).
    if (p.play != m_taken || m_current_show.empty() || !p.settled) {
        return;
    }
    // The tick's deadline on CLOCK_REALTIME.
    const double at = (static_cast<double>(p.tick_at) + realtime_minus_loop_us(m_io)) / 1e6;
    nlohmann::ordered_json j;
    j["player"] = m_options.name;
    j["show"] = m_current_show;
    j["play_time"] = static_cast<double>(p.play_time_us) / 1e6;
    j["show_time"] = p.show_time_s;
    j["at"] = at;
    const std::string payload = j.dump();
    m_io.publish("keyrig/" + m_options.name + "/position", payload, false);
    if (m_options.sync_master || p.audio) {
        for (const std::string& g : m_options.groups) {
            m_io.publish("keyrig/group/" + g + "/position", payload, false);
        }
    }
}

// A position of the followed group's master, for the current play's follower (the newest
// wins). What is not a position is dropped quietly: the topic is the master's, not a command.
void serve_session::take_position(const std::string& payload) {
    const nlohmann::json j = nlohmann::json::parse(payload, nullptr, false);
    if (!j.is_object() || !j.contains("show") || !j["show"].is_string() || !j.contains("play_time") ||
        !j["play_time"].is_number() || !j.contains("at") || !j["at"].is_number()) {
        return;
    }
    if (j.contains("player") && j["player"] == m_options.name) {
        return; // its own (a player cannot follow itself)
    }
    const double at_s = j["at"].get<double>();
    const double play_time_s = j["play_time"].get<double>();
    if (!std::isfinite(at_s) || !std::isfinite(play_time_s)) {
        return;
    }
    // Onto the loop's clock.
    const double at_us = at_s * 1e6 - realtime_minus_loop_us(m_io);
    group_position& box = m_positions->back();
    box.show_key = show_key(j["show"].get<std::string>());
    box.at = static_cast<core::micros>(std::llround(at_us));
    box.play_time_us = static_cast<core::micros>(std::llround(play_time_s * 1e6));
    m_positions->publish();
    ++m_positions_in;
}

void serve_session::announce() {
    if (m_options.ha_prefix.empty()) {
        return;
    }
    for (const auto& [topic, payload] : ha_configs(m_ha, m_library.names())) {
        m_io.publish(topic, payload, true);
    }
    if (!m_selected.empty()) {
        m_io.publish(ha_selected_topic(m_ha), m_selected, true);
    }
}

void serve_session::refuse(const std::string& topic, const std::string& payload, const std::string& pointer,
                           const std::string& message) {
    m_io.publish("keyrig/" + m_options.name + "/error", error_answer({pointer, message}, topic, payload), false);
}

bool serve_session::busy() const noexcept {
    const player_state s = m_stage.state();
    return !m_queue.empty() || m_stage.offer_waiting() || s == player_state::homing || s == player_state::playing ||
           s == player_state::stopping;
}

void serve_session::handle(const std::string& topic, const std::string& payload) {
    if (!m_follow_topic.empty() && topic == m_follow_topic) {
        take_position(payload);
        return;
    }
    if (topic == m_look_at_topic) {
        look_at(topic, payload);
        return;
    }
    if (!m_options.ha_prefix.empty() && topic == ha_status_topic(m_ha)) {
        if (payload == "online") {
            announce(); // Home Assistant (re)started: it needs the configs again
        }
        return;
    }
    if (!m_options.ha_prefix.empty() && topic == ha_select_topic(m_ha)) {
        if (m_library.find(payload) == nullptr) {
            refuse(topic, payload, "", "no show \"" + payload + "\" to select");
            return;
        }
        m_selected = payload;
        m_io.publish(ha_selected_topic(m_ha), m_selected, true);
        return;
    }
    auto parsed = parse_serve_command(payload);
    if (auto* e = std::get_if<command_error>(&parsed)) {
        refuse(topic, payload, e->pointer, e->message);
        return;
    }
    serve_command c = std::get<serve_command>(parsed);
    switch (c.verb) {
    case serve_verb::play: {
        if (c.show.empty()) {
            if (m_selected.empty()) {
                refuse(topic, payload, "/show",
                       "play needs \"show\" (or a show selected on " + ha_select_topic(m_ha) + ")");
                return;
            }
            c.show = m_selected;
        }
        if (m_library.find(c.show) == nullptr) {
            std::string names;
            for (const std::string& n : m_library.names()) {
                names += (names.empty() ? "" : ", ") + n;
            }
            refuse(topic, payload, "/show", "no show \"" + c.show + "\" in " + m_library.folder + " (" + names + ")");
            return;
        }
        if (m_estopped || m_stage.state() == player_state::estop) {
            refuse(topic, payload, "/cmd", "e-stopped: a reset first");
            return;
        }
        if (busy()) {
            switch (m_options.busy) {
            case busy_policy::ignore:
                refuse(topic, payload, "/cmd",
                       "busy: " + (m_current_show.empty() ? std::string("a play") : m_current_show) +
                           " is playing (--busy ignore)");
                return;
            case busy_policy::restart:
                m_queue.clear();
                m_inputs.command(trigger_role::stop); // its stop ramp, then the new play
                break;
            case busy_policy::queue: break;
            }
        }
        m_queue.push_back({c, topic, payload});
        break;
    }
    case serve_verb::stop:
        m_queue.clear();
        m_inputs.command(trigger_role::stop);
        break;
    case serve_verb::estop:
        m_queue.clear();
        m_estopped = true;
        m_inputs.command(trigger_role::estop);
        break;
    case serve_verb::reset:
        m_estopped = false;
        m_inputs.command(trigger_role::reset);
        break;
    case serve_verb::reload: {
        rig::show_library_result r = m_io.reload();
        if (!r.library) {
            refuse(topic, payload, "",
                   "reload: " + std::to_string(r.problems.size()) + " problem(s), the shows stay as they were: " +
                       (r.problems.empty() ? std::string() : r.problems.front().to_string()));
            return;
        }
        m_library = std::move(*r.library);
        if (m_library.find(m_selected) == nullptr) {
            m_selected.clear();
        }
        announce(); // the select's options
        break;
    }
    }
    poll();
}

void serve_session::poll() {
    (void)m_stage.take_retired(); // destroyed here, off the tick thread
    for (const std::uint32_t taken = m_stage.plays_taken(); m_taken < taken && !m_offered.empty(); ++m_taken) {
        m_current_show = m_offered.front();
        m_offered.pop_front();
    }
    if (m_queue.empty() || m_stage.offer_waiting()) {
        return;
    }
    const queued_play q = m_queue.front();
    const serve_command& c = q.command;
    m_queue.pop_front();
    const show::show_model* show = m_library.find(c.show);
    if (show == nullptr) {
        return; // reloaded away since it was queued
    }
    // A cue on the loop's clock: ahead, or late by more than late_start_us (then the show is
    // where it would be by now). Late by less, it starts now from its start, uncued.
    std::optional<core::micros> cue;
    if (c.at) {
        const double offset_us = realtime_minus_loop_us(m_io);
        const core::micros now = m_io.loop_clock_us();
        const double ahead_us = *c.at * 1e6 - offset_us - static_cast<double>(now);
        if (ahead_us >= 0 || ahead_us < -static_cast<double>(m_options.late_start_us)) {
            cue = now + static_cast<core::micros>(std::llround(ahead_us));
        } else if (m_io.note) {
            char line[160];
            std::snprintf(line, sizeof line,
                          "play of \"%s\" taken %.1f ms after its cue: it starts now, from its start", c.show.c_str(),
                          -ahead_us / 1000);
            m_io.note(line);
        }
    }
    player_options po;
    po.from_s = c.from_s;
    po.loops = c.loops;
    po.fixed_point = m_options.fixed_point;
    po.speed = 1 + m_options.drift_ppm * 1e-6;
    // Its sound on the card, unless it follows a group (then the master's sound is the clock).
    std::unique_ptr<hal::audio_output> sound;
    if (m_io.sound_for && m_follow_topic.empty()) {
        auto made = m_io.sound_for(c.show, *show, c.from_s, static_cast<std::uint32_t>(c.loops));
        if (auto* why = std::get_if<std::string>(&made)) {
            refuse(q.topic, q.payload, "/show", *why);
            return;
        }
        sound = std::move(std::get<std::unique_ptr<hal::audio_output>>(made));
    }
    auto next = std::make_unique<player>(*show, m_rig, m_sinks, m_inputs, po, m_options.rate_hz);
    next->take_aims_from(m_aims);
    if (sound) {
        audio_clock_options ao;
        ao.tick_rate_hz = m_options.rate_hz;
        ao.latency_us = m_options.audio_latency_us;
        next->follow_audio(std::move(sound), ao);
    }
    if (!m_follow_topic.empty()) {
        group_follow_options fo;
        fo.tick_rate_hz = m_options.rate_hz;
        fo.show_key = show_key(c.show);
        fo.from_us = core::micros_from_seconds(c.from_s);
        next->follow_clock(std::make_unique<group_follower>(fo, m_positions));
    }
    if (m_stage.offer(std::move(next), cue)) {
        m_offered.push_back(c.show);
    }
}

} // namespace kr::player
