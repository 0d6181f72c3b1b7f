// keyrig play: a show through a rig on the real clock (docs/cli.md, docs/player.md).
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <optional>
#include <semaphore>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "kr/cli/commands.hpp"
#include "kr/cli/play_status.hpp"
#include "kr/firmware/boards/linux/rig_devices.hpp"
#include "kr/firmware/player/player.hpp"
#include "kr/firmware/player/tick_loop.hpp"
#include "kr/firmware/player/timecode_chase.hpp"
#if defined(KR_HAVE_AUDIO)
#include "kr/firmware/boards/linux/ltc_input.hpp"
#include "kr/formats/audio/audio_file.hpp"
#include "kr/formats/audio/ltc_reader.hpp"
#include "kr/formats/audio/soundtrack_stream.hpp"
#include "kr/hal/alsa/alsa_output.hpp"
#endif
#include "kr/formats/json/json_checker.hpp"
#include "kr/formats/rig/rig_loader.hpp"
#include "kr/formats/show/show_loader.hpp"
#include "kr/hal/newest_frame_mailbox.hpp"
#include "kr/hal/posix/posix_clock.hpp"
#include "kr/hal/posix/realtime.hpp"

namespace kr::cli {
namespace {

std::atomic<bool> g_stop_signal{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");

extern "C" void on_stop_signal(int) { g_stop_signal.store(true, std::memory_order_relaxed); }

struct play_options {
    std::string show_file;
    std::string rig_file;
    int loops = 1;
    int rate_hz = 0; // 0: the rig's
    double from_s = 0;
    double speed = 1;
    double duration_s = 0;
    std::string status; // "", "json"
    bool hold = false;
    bool realtime = false;
    int priority = 50;
    std::string audio_device = "default";
    std::optional<double> audio_latency_ms; // none: the rig's audio_latency_ms
    bool no_audio = false;
    std::string clock = "auto"; // auto: the show's audio if it has one, else the ticks; ltc
    std::string ltc_device = "default";
    std::string fps = "25";
    std::string tc_start = "00:00:00:00";
    double freewheel_ms = 1000;
};

/// "the rig's estop input: line 4 of device "pins", active low" — for people who must find the button.
std::string describe_input(const rig::input_model& in) {
    if (!in.present) {
        return "not from an input: the rig has none";
    }
    return "the rig's estop input: line " + std::to_string(in.line) + " of device \"" + in.device + "\", active " +
           (in.active_high ? "high" : "low");
}

int exit_code_for(const player::player& p) {
    if (p.state() == player::player_state::fault) {
        return exit_device_fault;
    }
    if (p.reason() == player::stop_reason::estop) {
        return exit_estop;
    }
    return exit_ok;
}

int play(const play_options& o) {
    // 1. Everything the user gave us is checked before any hardware is touched.
    const rig::show_and_rig loaded = rig::load_show_and_rig(o.show_file, o.rig_file);
    if (report_problems(loaded.problems, "nothing was played")) {
        return exit_bad_input;
    }
    const show::show_load_result& shown = loaded.show;
    const rig::rig_load_result& rigged = loaded.rig;
    const double show_end = core::seconds_from_micros(show::show_end(*shown.show));
    auto bad_argument = [](const std::string& message) {
        std::cerr << "keyrig play: " << message << "\n";
        return exit_bad_input;
    };
    if (o.from_s < 0 || o.from_s > show_end) {
        return bad_argument("--from " + formats::number_text(o.from_s) + " is outside the show (0 … " +
                            formats::number_text(show_end) + " s)");
    }
    if (!(o.speed > 0 && o.speed <= 100)) {
        return bad_argument("--speed must be in (0, 100]");
    }
    if (o.loops < 0) {
        return bad_argument("--loop=N needs N ≥ 1 (or --loop alone: forever)");
    }
    const int rate = o.rate_hz != 0 ? o.rate_hz : rigged.rig->rate_hz;
    if (rate < 1 || rate > 1000) {
        return bad_argument("--rate must be 1 … 1000 Hz");
    }
    if (o.audio_latency_ms && !(*o.audio_latency_ms >= 0 && *o.audio_latency_ms <= 2000)) {
        return bad_argument("--audio-latency-ms must be 0 … 2000");
    }
    const double latency_ms = o.audio_latency_ms.value_or(rigged.rig->audio_latency_ms);

    const bool with_ltc = o.clock == "ltc";
#if defined(KR_HAVE_AUDIO)
    player::ltc_input_options lo;
    if (with_ltc) {
        const auto rate_tc = formats::parse_timecode_rate(o.fps);
        if (!rate_tc) {
            return bad_argument("--fps must be 24, 25, 29.97df or 30, found \"" + o.fps + "\"");
        }
        const auto start_tc = formats::parse_timecode(o.tc_start, *rate_tc);
        if (!start_tc) {
            return bad_argument("--tc-start must be HH:MM:SS:FF at " + o.fps + " fps, found \"" + o.tc_start + "\"");
        }
        if (!(o.freewheel_ms >= 0 && o.freewheel_ms <= 60000)) {
            return bad_argument("--freewheel-ms must be 0 … 60000");
        }
        if (o.speed != 1) {
            return bad_argument("--speed with --clock ltc: the timecode sets the pace");
        }
        lo.device = o.ltc_device;
        lo.rate = *rate_tc;
        lo.tc_start_s = *start_tc;
        lo.freewheel_us = static_cast<core::micros>(std::llround(o.freewheel_ms * 1000));
        lo.tick_rate_hz = rate;
    }
#else
    if (with_ltc) {
        std::cerr << "keyrig play: this keyrig was built without audio (-DKEYRIG_AUDIO=OFF): no timecode input\n";
        return exit_device_error;
    }
#endif
    // The soundtrack: decoded through once before anything moves (a bad file is the user's).
    const bool with_audio = shown.show->audio.has_value() && !o.no_audio && !with_ltc;
    if (shown.show->audio && with_ltc) {
        std::cerr << "keyrig play: warning: --clock ltc: the show's audio is not played (the timecode leads)\n";
    }
    if (shown.show->audio && o.no_audio) {
        std::cerr << "keyrig play: warning: --no-audio: the show's audio is not played; show time follows the tick "
                     "clock\n";
    }
#if defined(KR_HAVE_AUDIO)
    std::unique_ptr<formats::soundtrack_stream> soundtrack;
    if (with_audio) {
        if (o.speed != 1) {
            return bad_argument("--speed " + formats::number_text(o.speed) +
                                " with the show's audio: the sound plays at its own speed (give --no-audio to play "
                                "the motion alone at another speed)");
        }
        auto opened = formats::open_show_audio(*shown.show->audio, o.show_file);
        if (const auto* d = std::get_if<formats::diagnostic>(&opened)) {
            report_problems({*d}, "nothing was played");
            return exit_bad_input;
        }
        soundtrack = std::make_unique<formats::soundtrack_stream>(std::move(std::get<formats::audio_file>(opened)),
                                                                  shown.show->audio->offset, o.from_s, show_end,
                                                                  static_cast<std::uint32_t>(o.loops));
    }
#else
    if (with_audio) {
        std::cerr << "keyrig play: this keyrig was built without audio (-DKEYRIG_AUDIO=OFF): give --no-audio to play "
                     "the motion on the tick clock\n";
        return exit_device_error;
    }
#endif

    // 2. Devices. A device that cannot be opened stops us before the first tick.
    hal::posix::posix_clock clock;
    player::triggers trig;
    player::opened_devices devices;
    if (!open_devices(*rigged.rig, o.rig_file, clock, trig, devices, "keyrig play", "nothing was played")) {
        return exit_device_error;
    }
#if defined(KR_HAVE_AUDIO)
    // The sound card: none is a device error like any other (before the first tick).
    std::unique_ptr<hal::alsa::alsa_output> card;
    if (soundtrack) {
        hal::alsa::alsa_options ao;
        ao.device = o.audio_device;
        auto opened = hal::alsa::alsa_output::open(ao, *soundtrack);
        if (auto* why = std::get_if<std::string>(&opened)) {
            std::cerr << "keyrig play: " << *why << "\n"
                      << "keyrig play: no sound card to play the show's audio; nothing was played (--audio-device "
                         "NAME picks another, --no-audio plays the motion on the tick clock)\n";
            devices.release_all();
            return exit_device_error;
        }
        card = std::move(std::get<std::unique_ptr<hal::alsa::alsa_output>>(opened));
    }
    hal::audio_output* const card_used = card.get();
    std::unique_ptr<player::ltc_input> timecode;
    if (with_ltc) {
        auto opened = player::ltc_input::open(lo);
        if (auto* why = std::get_if<std::string>(&opened)) {
            std::cerr << "keyrig play: " << *why << "\n"
                      << "keyrig play: no timecode input; nothing was played (--ltc-device NAME picks another)\n";
            devices.release_all();
            return exit_device_error;
        }
        timecode = std::move(std::get<std::unique_ptr<player::ltc_input>>(opened));
    }
    const timecode_input* const timecode_used = timecode.get();
#else
    hal::audio_output* const card_used = nullptr;
    const timecode_input* const timecode_used = nullptr;
#endif
    if (o.realtime) {
        const hal::posix::realtime_result rt = hal::posix::enable_realtime(o.priority);
        if (!rt.warning.empty()) {
            std::cerr << "keyrig play: warning: " << rt.warning << "; playing with normal scheduling\n";
        }
    }

    player::player_options po;
    po.from_s = o.from_s;
    po.speed = o.speed;
    po.loops = o.loops;
    po.hold_at_end = o.hold;
    player::player p(*shown.show, *rigged.rig, devices.sink_pointers(), trig, po, rate);
    if (card_used != nullptr) {
        player::audio_clock_options co;
        co.tick_rate_hz = rate;
        co.latency_us = static_cast<core::micros>(std::llround(latency_ms * 1000));
        p.follow_audio(*card_used, co);
    }
#if defined(KR_HAVE_AUDIO)
    if (timecode) {
        p.follow_clock(*timecode);
    }
#endif

    // 3. Status lines: the loop hands a snapshot over once a second without waiting; this thread
    //    prints them (--status json) and says on stderr when the e-stop holds the show — else a
    //    play that starts with the e-stop pressed would sit silent.
    auto mailbox = std::make_unique<hal::newest_frame_mailbox<status_snapshot>>();
    std::binary_semaphore fresh{0};
    std::atomic<bool> loop_done{false};
    const bool json_status = o.status == "json";
    const std::string estop_input = describe_input(rigged.rig->inputs.estop);
    std::thread printer([&] {
        bool in_estop = false;
        while (!loop_done.load()) {
            (void)fresh.try_acquire_for(std::chrono::milliseconds(100));
            if (!mailbox->take() || loop_done.load()) {
                continue;
            }
            const status_snapshot& s = mailbox->front();
            const bool now_estop = s.state == player::player_state::estop;
            if (now_estop != in_estop) {
                in_estop = now_estop;
                if (now_estop) {
                    std::cerr << "keyrig play: E-STOP active (" << estop_input
                              << "): every output has taken its e-stop action; release it and give a reset to "
                                 "go on, or stop keyrig (Ctrl-C)"
                              << std::endl;
                } else {
                    std::cerr << "keyrig play: e-stop reset; " << player::to_string(s.state) << std::endl;
                }
            }
            if (json_status) {
                nlohmann::ordered_json j = to_json(s, p, "status");
                if (now_estop) {
                    j["estop_input"] = estop_input;
                }
                std::cout << j.dump() << std::endl;
            }
        }
    });

    struct sigaction action {};
    action.sa_handler = on_stop_signal;
    sigemptyset(&action.sa_mask);
    // SIGINT, SIGTERM and SIGHUP (the terminal closed) all ask for the stop ramp; a second one
    // during the ramp changes nothing — the ramp is the safe way down. A closed stdout (`--status
    // json | head -1`) is no reason to stop: writes to it fail quietly and the show goes on.
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
    sigaction(SIGHUP, &action, nullptr);
    std::signal(SIGPIPE, SIG_IGN);

    player::tick_loop loop(clock, p, rate);
    const auto duration = core::micros_from_seconds(o.duration_s);
    loop.run(g_stop_signal, duration, [&](const player::loop_stats& stats) {
        take_snapshot(p, stats, mailbox->back(), card_used, timecode_used);
        mailbox->back().audio_latency_ms = latency_ms;
        mailbox->publish();
        fresh.release();
    });
    loop_done = true;
    if (printer.joinable()) {
        fresh.release();
        printer.join();
    }

    // 4. Let go of the hardware, then say what happened.
    p.release_devices();
    auto final_snapshot = std::make_unique<status_snapshot>();
    take_snapshot(p, loop.stats(), *final_snapshot, card_used, timecode_used);
    final_snapshot->audio_latency_ms = latency_ms;
    const int code = exit_code_for(p);
    if (json_status) {
        nlohmann::ordered_json j = to_json(*final_snapshot, p, "summary");
        // Each device's own counters: frames published = written + dropped, and why each drop.
        for (std::size_t i = 0; i < p.device_names().size(); ++i) {
            for (const auto& [name, count] : devices.detail_counts(i)) {
                j["devices"][p.device_names()[i]]["detail"][name] = count;
            }
        }
        j["exit_code"] = code;
        std::cout << j.dump() << std::endl;
    }
    // People read stderr: the summary goes there too, with --status json when the play failed.
    if (!json_status || code != exit_ok) {
        std::cerr << "keyrig play: " << player::to_string(p.state()) << " (" << player::to_string(p.reason())
                  << ") after " << loop.stats().ticks << " ticks; show time " << p.show_time() << " s, "
                  << loop.stats().late << " late, " << loop.stats().missed << " missed, max lateness "
                  << loop.stats().max_lateness << " µs\n";
        if (final_snapshot->timecode) {
            const auto& c = final_snapshot->chase_stats;
            std::cerr << "  timecode: " << player::to_string(final_snapshot->chase) << ", " << c.frames << " frames ("
                      << c.invalid << " invalid), " << c.dropouts << " dropouts, " << c.relocations
                      << " relocations, rate " << (c.rate_ratio - 1) * 1e6 << " ppm, last error " << c.last_error
                      << " µs, " << final_snapshot->capture_overruns << " capture overruns\n";
        }
        if (final_snapshot->audio) {
            const auto& a = final_snapshot->audio_clock;
            std::cerr << "  audio: locked to the sound card, " << a.jumps << " jump" << (a.jumps == 1 ? "" : "s")
                      << " (the first lock included), rate " << (a.rate_ratio - 1) * 1e6 << " ppm, last error "
                      << a.last_error << " µs, " << final_snapshot->audio_card.underruns << " underruns\n";
        }
        for (std::size_t i = 0; i < p.device_names().size(); ++i) {
            const auto d = p.device(i);
            std::cerr << "  device " << p.device_names()[i] << ": " << d.frames.written << " frames written, "
                      << d.frames.dropped << " dropped, " << d.frames.errors << " errors"
                      << (d.losses ? ", lost " + std::to_string(d.losses) + "×" : std::string()) << "\n";
            if (const std::string more = devices.details(i); !more.empty()) {
                std::cerr << "    " << more << "\n";
            }
        }
        for (std::size_t i = 0; i < p.axis_names().size(); ++i) {
            const auto c = p.axis(i).limits;
            if (c.clamped + c.speed + c.acceleration + c.forced_stop > 0) {
                std::cerr << "  limits " << p.axis_names()[i] << ": clamped " << c.clamped << ", speed " << c.speed
                          << ", acceleration " << c.acceleration << ", forced stops " << c.forced_stop << "\n";
            }
        }
    }
    return code;
}

} // namespace

void add_play_command(CLI::App& app, std::function<int()>& run) {
    auto o = std::make_shared<play_options>();
    CLI::App* cmd = app.add_subcommand("play", "Play a show through a rig on the real clock");
    cmd->add_option("SHOW", o->show_file, "Show file (JSON)")->required();
    cmd->add_option("--rig", o->rig_file, "Rig file (JSON): the devices and what each channel drives")->required();
    auto loop_text = std::make_shared<std::string>();
    CLI::Option* loop =
        cmd->add_option("--loop", *loop_text, "Play the show N times (--loop=N), or forever (--loop)")->expected(0, 1);
    cmd->add_option("--rate", o->rate_hz, "Ticks per second, 1…1000 (default: the rig's rate_hz)")
        ->check(CLI::Range(1, 1000));
    cmd->add_option("--from", o->from_s, "Start this many seconds into the show")->check(finite_number(0, 86400));
    cmd->add_option("--speed", o->speed, "Playback speed scale, (0, 100] (1 = as written)")
        ->check(finite_number(0, 100, true));
    cmd->add_option("--duration", o->duration_s, "Stop (with the stop ramp) after this many seconds, > 0")
        ->check(finite_number(0, 1e9, true));
    cmd->add_option("--status", o->status, "json: one status line per second on stdout, and a summary")
        ->check(CLI::IsMember({"json"}));
    cmd->add_flag("--hold", o->hold, "At the end of the show hold the last frame (until stopped)");
    cmd->add_option("--audio-device", o->audio_device,
                    "ALSA device that plays the show's audio, whose clock the show follows (default: default)");
    cmd->add_option("--audio-latency-ms", o->audio_latency_ms,
                    "How long after the card plays a sample it is heard (DAC, amplifier): the motion waits as much "
                    "(default: the rig's audio_latency_ms, else 0)");
    cmd->add_flag("--no-audio", o->no_audio, "Do not play the show's audio: show time follows the tick clock");
    cmd->add_option("--clock", o->clock,
                    "ltc: chase SMPTE timecode from --ltc-device (default: the show's audio, or ticks)")
        ->check(CLI::IsMember({"auto", "ltc"}));
    cmd->add_option("--ltc-device", o->ltc_device, "ALSA capture device with the LTC (48 kHz; default: default)");
    cmd->add_option("--fps", o->fps, "The timecode's frame rate: 24, 25, 29.97df or 30 (default 25)");
    cmd->add_option("--tc-start", o->tc_start, "The timecode of show time 0, HH:MM:SS:FF (default 00:00:00:00)");
    cmd->add_option("--freewheel-ms", o->freewheel_ms,
                    "How long the show runs on when the timecode drops out before it stops (default 1000)");
    cmd->add_flag("--realtime", o->realtime, "mlockall and SCHED_FIFO (warns if not permitted)");
    cmd->add_option("--priority", o->priority, "SCHED_FIFO priority with --realtime (1…99)")->check(CLI::Range(1, 99));
    cmd->callback([&run, o, loop, loop_text] {
        run = [o, loop, loop_text] {
            if (loop->count() > 0) {
                if (loop_text->empty()) {
                    o->loops = 0; // forever
                } else {
                    char* end = nullptr;
                    const long n = std::strtol(loop_text->c_str(), &end, 10);
                    if (*end != '\0' || n < 1 || n > 1'000'000) {
                        std::cerr << "keyrig play: --loop takes a count ≥ 1 written --loop=N (found \"" << *loop_text
                                  << "\"), or nothing for forever\n";
                        return exit_bad_input;
                    }
                    o->loops = static_cast<int>(n);
                }
            }
            const int code = play(*o);
            if (code == exit_device_error && o->status == "json") {
                // Nothing played, but a --status json reader is promised a summary line at exit.
                nlohmann::ordered_json j;
                j["type"] = "summary";
                j["state"] = "idle";
                j["reason"] = "device error";
                j["ticks"] = 0;
                j["exit_code"] = code;
                std::cout << j.dump() << std::endl;
            }
            return code;
        };
    });
}

} // namespace kr::cli
