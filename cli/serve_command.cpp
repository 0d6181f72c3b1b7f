// keyrig serve: a long-running player on MQTT (docs/mqtt.md). The rig's devices stay open; the
// shows of a folder are played on command. Three threads: the tick loop (serve_stage: a player
// per play), the MQTT link's own, and this one, which acts on the commands (serve_session) and
// publishes the status. Neither of the last two can hold up a tick.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "kr/cli/commands.hpp"
#include "kr/cli/play_status.hpp"
#include "kr/firmware/boards/linux/ha_discovery.hpp"
#include "kr/firmware/boards/linux/mqtt_link.hpp"
#include "kr/firmware/boards/linux/rig_devices.hpp"
#include "kr/firmware/boards/linux/serve_session.hpp"
#include "kr/firmware/boards/linux/serve_stage.hpp"
#if defined(KR_HAVE_AUDIO)
#include "kr/firmware/boards/linux/serve_sound.hpp"
#endif
#include "kr/firmware/player/tick_loop.hpp"
#include "kr/formats/rig/show_library.hpp"
#include "kr/hal/newest_frame_mailbox.hpp"
#include "kr/hal/posix/posix_clock.hpp"
#include "kr/hal/posix/realtime.hpp"

namespace kr::cli {
namespace {

std::atomic<bool> g_serve_stop{false};

extern "C" void on_serve_signal(int) { g_serve_stop.store(true, std::memory_order_relaxed); }

struct serve_options {
    std::string rig_file;
    std::string shows_dir;
    std::string mqtt = "localhost";
    std::string name;
    std::vector<std::string> groups;
    std::string busy = "ignore";
    double late_start_ms = 50;
    bool realtime = false;
    int priority = 50;
    std::string ha_prefix = "homeassistant"; // "none": no discovery
    bool ha_remove = false;
    bool sync_master = false;
    std::string follow;
    double drift_ppm = 0;
    std::string audio_device = "default";
    std::optional<double> audio_latency_ms; // none: the rig's audio_latency_ms
    bool no_audio = false;
};

bool any_show_has_audio(const rig::show_library& library) {
    return std::any_of(library.shows.begin(), library.shows.end(), [](const auto& s) { return s.second.audio; });
}

/// The first frame of a play, from the tick thread: when the loop actually woke for it.
struct first_frame_note {
    std::uint32_t play = 0;
    core::micros due = 0;  ///< the tick's deadline (the loop's clock)
    core::micros woke = 0; ///< when the loop woke for it
};

/// A name fit for a topic level: letters, digits, '-' and '_' (no '/', '+', '#').
bool topic_safe(const std::string& s) {
    return !s.empty() && std::all_of(s.begin(), s.end(),
                                     [](unsigned char c) { return std::isalnum(c) != 0 || c == '-' || c == '_'; });
}

std::string host_name() {
    char buf[256] = {};
    if (gethostname(buf, sizeof buf - 1) != 0) {
        return "keyrig";
    }
    std::string s(buf);
    std::replace_if(
        s.begin(), s.end(), [](unsigned char c) { return std::isalnum(c) == 0 && c != '-'; }, '_');
    return s.empty() ? "keyrig" : s;
}

// --ha-remove: the player's Home Assistant configs published empty (retained), which makes
// Home Assistant delete its entities; nothing is opened or played.
int remove_from_home_assistant(player::mqtt_options mo, const player::ha_player& ha) {
    mo.client_id += "-remove";
    auto opened = player::mqtt_link::open(mo);
    if (auto* why = std::get_if<std::string>(&opened)) {
        std::cerr << "keyrig serve: " << *why << "\n";
        return exit_bad_input;
    }
    auto& link = *std::get<std::unique_ptr<player::mqtt_link>>(opened);
    for (int i = 0; i < 100 && !link.connected(); ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    if (!link.connected()) {
        std::cerr << "keyrig serve: no broker at " << mo.host << ":" << mo.port << " within 10 s ("
                  << link.counters().last_failure << "); nothing was removed\n";
        return exit_device_error;
    }
    for (const auto& [topic, payload] : player::ha_configs(ha, {})) {
        (void)link.publish(topic, "", 1, true);
    }
    if (!link.flush(std::chrono::seconds(10))) {
        std::cerr << "keyrig serve: the broker did not acknowledge the removal within 10 s\n";
        return exit_device_error;
    }
    link.close();
    std::cerr << "keyrig serve: " << ha.name << " removed from Home Assistant (" << ha.prefix << ")\n";
    return exit_ok;
}

int serve(serve_options o) {
    auto bad_argument = [](const std::string& message) {
        std::cerr << "keyrig serve: " << message << "\n";
        return exit_bad_input;
    };
    // 1. What the user gave: the rig, every show of the folder, the options. Nothing is opened yet.
    const rig::rig_load_result rigged = rig::load_rig_file(o.rig_file);
    if (report_problems(rigged.problems, "nothing was served")) {
        return exit_bad_input;
    }
    rig::show_library_result library = rig::load_show_library(o.shows_dir, rigged, o.rig_file);
    if (report_problems(library.problems, "nothing was served")) {
        return exit_bad_input;
    }
    if (o.name.empty()) {
        o.name = host_name();
    }
    if (!topic_safe(o.name)) {
        return bad_argument("--name " + o.name + ": letters, digits, '-' and '_' only (it is a topic level)");
    }
    for (const std::string& g : o.groups) {
        if (!topic_safe(g)) {
            return bad_argument("--group " + g + ": letters, digits, '-' and '_' only (it is a topic level)");
        }
    }
    if (o.sync_master && o.groups.empty()) {
        return bad_argument("--sync-master: publishes for its groups, and it has none (--group G)");
    }
    if (!o.follow.empty()) {
        if (!topic_safe(o.follow)) {
            return bad_argument("--follow " + o.follow + ": letters, digits, '-' and '_' only (it is a topic level)");
        }
        if (o.sync_master && std::find(o.groups.begin(), o.groups.end(), o.follow) != o.groups.end()) {
            return bad_argument("--follow " + o.follow + " with --sync-master of that group: it would follow itself");
        }
    }
    if (!(std::abs(o.drift_ppm) <= 50000)) {
        return bad_argument("--drift-ppm must be -50000 … 50000");
    }
    player::mqtt_options mo;
    mo.host = o.mqtt;
    if (const auto colon = o.mqtt.rfind(':'); colon != std::string::npos) {
        mo.host = o.mqtt.substr(0, colon);
        const std::string port = o.mqtt.substr(colon + 1);
        char* end = nullptr;
        const long p = std::strtol(port.c_str(), &end, 10);
        if (port.empty() || *end != '\0' || p < 1 || p > 65535) {
            return bad_argument("--mqtt " + o.mqtt + ": HOST[:PORT], the port 1 … 65535");
        }
        mo.port = static_cast<int>(p);
    }
    if (mo.host.empty()) {
        return bad_argument("--mqtt " + o.mqtt + ": HOST[:PORT]");
    }
    if (!(o.late_start_ms >= 0 && o.late_start_ms <= 60000)) {
        return bad_argument("--late-start-ms must be 0 … 60000");
    }
    if (o.audio_latency_ms && !(*o.audio_latency_ms >= 0 && *o.audio_latency_ms <= 2000)) {
        return bad_argument("--audio-latency-ms must be 0 … 2000");
    }
    // The sound: the shows' soundtracks play on one card, unless this player follows a group
    // (the master's sound is the clock) or is told not to. Checked now, before anything moves.
    const bool with_sound = !o.no_audio && o.follow.empty() && any_show_has_audio(*library.library);
    if (!o.no_audio && !o.follow.empty() && any_show_has_audio(*library.library)) {
        std::cerr << "keyrig serve: --follow " << o.follow
                  << ": the shows' soundtracks are not played here; the group's master plays its sound and this "
                     "player's show time follows it\n";
    }
#if defined(KR_HAVE_AUDIO)
    std::optional<player::sound_format> sound_format;
    if (with_sound) {
        const player::sound_check checked = player::check_library_sound(*library.library, std::nullopt, true);
        if (report_problems(checked.problems, "nothing was served")) {
            return exit_bad_input;
        }
        sound_format = checked.format;
    }
#else
    if (with_sound) {
        std::cerr << "keyrig serve: this keyrig was built without audio (-DKEYRIG_AUDIO=OFF): give --no-audio to "
                     "play the shows' motion on the tick clock\n";
        return exit_device_error;
    }
#endif
    player::serve_session_options so;
    so.name = o.name;
    so.audio_latency_us =
        static_cast<core::micros>(std::llround(o.audio_latency_ms.value_or(rigged.rig->audio_latency_ms) * 1000));
    so.busy = o.busy == "restart" ? player::busy_policy::restart
                                  : (o.busy == "queue" ? player::busy_policy::queue : player::busy_policy::ignore);
    so.late_start_us = static_cast<core::micros>(o.late_start_ms * 1000);
    so.rate_hz = rigged.rig->rate_hz;
    so.ha_prefix = o.ha_prefix == "none" ? "" : o.ha_prefix;
    so.version = keyrig_version;
    so.groups = o.groups;
    so.sync_master = o.sync_master;
    so.follow = o.follow;
    so.drift_ppm = o.drift_ppm;
    if (o.ha_prefix != "none" && !topic_safe(o.ha_prefix)) {
        return bad_argument("--ha-prefix " + o.ha_prefix + ": letters, digits, '-' and '_' only, or none");
    }
    const std::string base = "keyrig/" + o.name;
    mo.client_id = "keyrig-" + o.name;
    if (o.ha_remove) {
        return remove_from_home_assistant(mo, {o.ha_prefix == "none" ? "homeassistant" : o.ha_prefix, o.name, ""});
    }

    // 2. The devices: one that cannot be opened stops us before anything moves.
    hal::posix::posix_clock clock;
    player::triggers trig;
    player::opened_devices devices;
    if (!open_devices(*rigged.rig, o.rig_file, clock, trig, devices, "keyrig serve", "nothing was served")) {
        return exit_device_error;
    }
    // The sound card, for the whole serve (before the stage: its players' outputs are on it).
#if defined(KR_HAVE_AUDIO)
    std::unique_ptr<player::serve_sound> sound;
    if (sound_format) {
        auto opened = player::serve_sound::open(o.audio_device, *sound_format);
        if (auto* why = std::get_if<std::string>(&opened)) {
            std::cerr << "keyrig serve: " << *why << "\n"
                      << "keyrig serve: no sound card to play the shows' audio; nothing was served (--audio-device "
                         "NAME picks another, --no-audio plays the motion on the tick clock)\n";
            devices.release_all();
            return exit_device_error;
        }
        sound = std::move(std::get<std::unique_ptr<player::serve_sound>>(opened));
        std::cerr << "keyrig serve: sound on " << sound->description() << "\n";
    }
    const hal::audio_output* const card_used = sound ? &sound->card() : nullptr;
#else
    const hal::audio_output* const card_used = nullptr;
#endif
    // The names of the rig's axes and devices, for the status (every player of the rig has them).
    std::vector<std::string> axis_names, device_names;
    {
        player::triggers none;
        const player::player probe(library.library->shows.begin()->second, *rigged.rig, {}, none, {},
                                   rigged.rig->rate_hz);
        axis_names = probe.axis_names();
        device_names = probe.device_names();
    }

    // 3. The broker: retried in the background, so a broker that is down is no reason to stop.
    std::mutex status_mutex;
    std::string last_status; // republished at every connect (a broker that restarted forgot it)
    std::unique_ptr<player::mqtt_link> link;
    mo.availability_topic = base + "/availability";
    mo.topics = player::serve_subscriptions(so);
    std::atomic<bool> announce_due{false};
    mo.on_connect = [&] {
        announce_due = true; // Home Assistant's configs, from the command thread
        std::lock_guard lock(status_mutex);
        if (!last_status.empty() && link) {
            (void)link->publish(base + "/status", last_status, 1, true);
        }
    };
    auto opened = player::mqtt_link::open(mo);
    if (auto* why = std::get_if<std::string>(&opened)) {
        devices.release_all();
        return bad_argument(*why);
    }
    link = std::move(std::get<std::unique_ptr<player::mqtt_link>>(opened));

    player::serve_stage stage(so.rate_hz);
    player::serve_session_io io;
    io.publish = [&](const std::string& topic, const std::string& payload, bool retain) {
        (void)link->publish(topic, payload, 1, retain);
        if (topic == base + "/error") {
            std::cerr << "keyrig serve: refused: " << payload << "\n";
        }
    };
    io.realtime_s = [] {
        return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    };
    io.loop_clock_us = [&] { return clock.now(); };
    io.note = [](const std::string& line) { std::cerr << "keyrig serve: " << line << std::endl; };
    io.reload = [&] {
        rig::show_library_result r = rig::load_show_library(o.shows_dir, rigged, o.rig_file);
#if defined(KR_HAVE_AUDIO)
        if (r.library && !o.no_audio && o.follow.empty()) {
            const std::optional<player::sound_format> card =
                sound ? std::optional<player::sound_format>(sound->format()) : std::nullopt;
            player::sound_check checked = player::check_library_sound(*r.library, card, sound != nullptr);
            if (!checked.problems.empty()) {
                r.library.reset(); // all or nothing: the shows stay as they were
                r.problems = std::move(checked.problems);
            }
        }
#endif
        return r;
    };
#if defined(KR_HAVE_AUDIO)
    if (sound) {
        io.sound_for = [&](const std::string&, const show::show_model& show, double from_s, std::uint32_t loops) {
            return sound->sound_for(show, from_s, loops);
        };
    }
#endif
    player::serve_session session(*rigged.rig, std::move(*library.library), devices.sink_pointers(), trig, stage, so,
                                  io);
    // At start the rig is parked: the safe pose sent once on the first tick (the first play
    // homes from there), rather than left as the devices were found.
    stage.park(std::make_unique<player::player>(session.library().shows.begin()->second, *rigged.rig,
                                                devices.sink_pointers(), trig, player::player_options{},
                                                rigged.rig->rate_hz));

    // 4. The tick loop, on its own thread for the whole serve. After every tick it hands a status
    //    snapshot over when the state changed, and once a second while a play runs.
    struct sigaction action {};
    action.sa_handler = on_serve_signal;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
    sigaction(SIGHUP, &action, nullptr); // the terminal closed: the same safe stop
    std::signal(SIGPIPE, SIG_IGN);       // a broker gone mid-write is an error code, not a signal
    auto mailbox = std::make_unique<hal::newest_frame_mailbox<status_snapshot>>();
    auto positions = std::make_unique<hal::newest_frame_mailbox<player::play_position>>();
    auto first_frames = std::make_unique<hal::newest_frame_mailbox<first_frame_note>>();
    std::atomic<bool> ticker_done{false};
    std::thread ticker([&] {
        if (o.realtime) {
            const hal::posix::realtime_result rt = hal::posix::enable_realtime(o.priority);
            if (!rt.warning.empty()) {
                std::cerr << "keyrig serve: warning: " << rt.warning << "; ticking with normal scheduling\n";
            }
        }
        player::tick_loop loop(clock, stage, so.rate_hz);
        player::player_state last = player::player_state::done; // not a state before the first play
        std::int64_t next_report = 0;
        const std::int64_t position_every = std::max(1, so.rate_hz / 10); // positions at 10 Hz
        std::uint32_t first_frame_of = 0;                                 // the play whose first frame was noted last
        // A state is the one a tick leaves: a tick ran as playing when the one before left it
        // playing (the tick that leaves homing still shows homing's pose).
        std::uint32_t before_play = 0;
        player::player_state before = player::player_state::idle;
        loop.set_after_tick([&](std::int64_t k, core::micros tick_at) {
            const player::player* p = stage.current();
            if (p == nullptr) {
                return;
            }
            const std::uint32_t play = stage.plays_taken();
            const bool ran_playing = before_play == play && before == player::player_state::playing;
            before_play = play;
            before = p->state();
            if (ran_playing) {
                if (first_frame_of != play) {
                    first_frame_of = play;
                    first_frames->back() = {play, tick_at, loop.last_wake()};
                    first_frames->publish();
                }
                if (k % position_every == 0) {
                    positions->back() = player::position_of(*p, play, tick_at);
                    positions->publish();
                }
            }
            if (p->state() == last && k < next_report) {
                return;
            }
            last = p->state();
            next_report = k + so.rate_hz;
            take_snapshot(*p, loop.stats(), mailbox->back(), card_used);
            mailbox->back().audio_latency_ms = static_cast<double>(so.audio_latency_us) / 1000;
            mailbox->publish();
        });
        loop.run(g_serve_stop, 0, {});
        ticker_done = true;
    });
    std::cerr << "keyrig serve: " << o.name << " serving " << session.library().shows.size() << " show(s) from "
              << o.shows_dir << " on " << mo.host << ":" << mo.port << "\n";

    // 5. Commands and status until the loop has ended: after a signal the current play ramps to
    //    its safe pose first, and an e-stop still reaches it meanwhile.
    double first_frame_at = 0; // CLOCK_REALTIME of the current play's first frame
    auto publish_status = [&] {
        nlohmann::ordered_json j = to_json(mailbox->front(), axis_names, device_names, "status");
        j["show"] = session.current_show();
        j["shows"] = session.library().names();
        j["estopped"] = session.estopped();
        if (first_frame_at > 0) {
            j["first_frame_at"] = first_frame_at;
        }
        j["look_at_points"] = session.look_at_points();
        const player::mqtt_counters c = link->counters();
        j["broker"] = {{"connected", link->connected()}, {"connects", c.connects}, {"disconnects", c.disconnects}};
        std::lock_guard lock(status_mutex);
        last_status = j.dump();
        (void)link->publish(base + "/status", last_status, 1, true);
    };
    while (!ticker_done.load()) {
        if (announce_due.exchange(false)) {
            session.announce();
        }
        if (auto m = link->next(std::chrono::milliseconds(50))) {
            session.handle(m->topic, m->payload);
        }
        session.poll();
        if (positions->take()) {
            session.publish_position(positions->front());
        }
        if (first_frames->take()) {
            // When the loop woke for it, on CLOCK_REALTIME: what players that start together
            // compare — not the deadline, which is exact by construction.
            const first_frame_note& f = first_frames->front();
            const double offset_us = player::realtime_minus_loop_us(io);
            const double woke = (static_cast<double>(f.woke) + offset_us) / 1e6;
            const double due = (static_cast<double>(f.due) + offset_us) / 1e6;
            char line[160];
            std::snprintf(line, sizeof line, "first frame at %.6f (due %.6f, woke %+lld us)", woke, due,
                          static_cast<long long>(f.woke - f.due));
            std::cerr << "keyrig serve: play " << f.play << " \"" << session.current_show() << "\" " << line << "\n";
            first_frame_at = woke;
        }
        if (mailbox->take()) {
            publish_status();
        }
    }
    ticker.join();
    if (mailbox->take()) {
        publish_status();
    }
    devices.release_all();
    link->close(); // "offline", then goodbye
    std::cerr << "keyrig serve: stopped\n";
    return exit_ok;
}

} // namespace

void add_serve_command(CLI::App& app, std::function<int()>& run) {
    auto o = std::make_shared<serve_options>();
    CLI::App* cmd = app.add_subcommand("serve", "Serve a folder of shows on MQTT (docs/mqtt.md)");
    cmd->add_option("--rig", o->rig_file, "Rig file (JSON): the devices, kept open while serving")->required();
    cmd->add_option("--shows", o->shows_dir, "Folder of shows: every DIR/*.json, named by its file name")->required();
    cmd->add_option("--mqtt", o->mqtt, "The broker, HOST[:PORT] (default localhost:1883)");
    cmd->add_option("--name", o->name, "This player's name: its topics are keyrig/NAME/… (default: the host name)");
    cmd->add_option("--group", o->groups, "A group whose commands (keyrig/group/G/cmd) it takes; repeatable");
    cmd->add_option("--busy", o->busy, "A play during a play: ignore (refused), restart, queue (default ignore)")
        ->check(CLI::IsMember({"ignore", "restart", "queue"}));
    cmd->add_option("--late-start-ms", o->late_start_ms,
                    "A play whose \"at\" passed longer ago than this starts where the show is by now (default 50)");
    cmd->add_flag("--realtime", o->realtime, "SCHED_FIFO for the tick thread and locked memory (needs privileges)");
    cmd->add_option("--priority", o->priority, "SCHED_FIFO priority with --realtime, 1…99 (default 50)");
    cmd->add_option("--ha-prefix", o->ha_prefix,
                    "Home Assistant's MQTT discovery prefix (default homeassistant), or none for no discovery");
    cmd->add_flag("--sync-master", o->sync_master,
                  "Publish its plays' positions on keyrig/group/G/position for each --group G (10 Hz)");
    cmd->add_option("--follow", o->follow, "Slave its plays' show time to the positions of group G's sync master");
    cmd->add_option("--drift-ppm", o->drift_ppm,
                    "Run its show clock this many ppm fast (negative: slow), to rehearse followers (default 0)");
    cmd->add_option("--audio-device", o->audio_device,
                    "The ALSA device the shows' soundtracks play on (default \"default\"), opened at start");
    cmd->add_option(
        "--audio-latency-ms", o->audio_latency_ms,
        "Output latency after the card (DAC, amplifier), 0 … 2000 ms (default: the rig's audio_latency_ms)");
    cmd->add_flag("--no-audio", o->no_audio, "Play no soundtrack: every show's motion runs on the tick clock");
    cmd->add_flag("--ha-remove", o->ha_remove,
                  "Remove this player from Home Assistant (its discovery configs published empty), then exit");
    cmd->callback([o, &run] { run = [o] { return serve(*o); }; });
}

} // namespace kr::cli
