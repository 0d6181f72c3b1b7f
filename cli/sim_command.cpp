// keyrig sim: the show through the rig on simulated devices in virtual time, with a report.
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "kr/cli/commands.hpp"
#if defined(KR_HAVE_AUDIO)
#include "kr/formats/audio/audio_file.hpp"
#endif
#include "kr/formats/json/json_checker.hpp"
#include "kr/formats/rig/rig_loader.hpp"
#include "kr/formats/show/show_loader.hpp"
#include "kr/sim/report.hpp"
#include "kr/sim/sim_run.hpp"

namespace kr::cli {
namespace {

struct sim_cli_options {
    std::string show_file;
    std::string rig_file;
    std::string out = "sim-report";
    bool realtime = false;
    int rate_hz = 0;
    double from_s = 0;
    double speed = 1;
    int loops = 1;
    std::string numeric = "double";
    bool no_audio = false;
    bool no_fits = false;
    double audio_rate_ppm = 0;
    std::string trace = "auto";
};

/// Runs longer than this write a decimated trace unless --trace full asks otherwise.
constexpr double full_trace_up_to_s = 3600;

/// Makes `dir` (and dir/plots) a folder keyrig can write its results into, or says why it cannot.
std::optional<std::string> output_folder_problem(const std::string& dir) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::file_status st = fs::status(dir, ec);
    if (fs::exists(st) && !fs::is_directory(st)) {
        return std::string("it exists and is not a folder");
    }
    fs::create_directories(fs::path(dir) / "plots", ec);
    if (ec) {
        return "cannot create the folder: " + ec.message();
    }
    for (const char* name : {"report.html", "trace.csv", "modbus.csv"}) {
        const fs::path file = fs::path(dir) / name;
        if (fs::exists(file, ec) && !fs::is_regular_file(file, ec)) {
            return file.string() + " exists and is not a regular file";
        }
        std::ofstream probe(file, std::ios::app);
        if (!probe) {
            return "cannot write " + file.string() + ": " + std::strerror(errno);
        }
    }
    return std::nullopt;
}

int run_sim_command(const sim_cli_options& o) {
    const rig::show_and_rig loaded = rig::load_show_and_rig(o.show_file, o.rig_file);
    if (report_problems(loaded.problems, "nothing was simulated")) {
        return exit_bad_input;
    }
    const show::show_load_result& shown = loaded.show;
    std::optional<rig::rig_model> rig = loaded.rig.rig;
    if (!rig) {
        rig = sim::default_rig(*shown.show);
    }
    // (--speed, --loop, --from and --rate were range-checked with the options.)
    const double show_s = core::seconds_from_micros(show::show_end(*shown.show));
    if (o.from_s > show_s) {
        std::cerr << "keyrig sim: --from " << formats::number_text(o.from_s) << " is after the show's end ("
                  << formats::number_text(show_s) << " s)\n";
        return exit_bad_input;
    }
    if (const double virtual_s = show_s * o.loops / o.speed; virtual_s > sim::max_virtual_seconds) {
        std::cerr << "keyrig sim: --loop " << o.loops << " of this " << formats::number_text(show_s)
                  << " s show at speed " << formats::number_text(o.speed) << " is " << formats::number_text(virtual_s)
                  << " s of virtual time; a simulation runs at most " << formats::number_text(sim::max_virtual_seconds)
                  << " s (24 h)\n";
        return exit_bad_input;
    }

    const sim::trace_detail detail =
        o.trace == "none" ? sim::trace_detail::none
        : o.trace == "full" || (o.trace == "auto" && show_s * o.loops / o.speed <= full_trace_up_to_s)
            ? sim::trace_detail::full
            : sim::trace_detail::decimated;

    // Where the results go is checked before any work: a run of hours must not end in "cannot write".
    if (const auto why = output_folder_problem(o.out)) {
        std::cerr << "keyrig sim: --out " << o.out << ": " << *why << "; nothing was simulated\n";
        return exit_bad_input;
    }

    const bool fixed = o.numeric == "fixed";
    if (fixed && loaded.rig.rig) {
        // Values the Q16.16 player cannot hold are refused, as keyrig compile refuses them.
        std::vector<std::string> channels;
        for (const show::channel_model& c : loaded.show.show->channels) {
            channels.push_back(c.name);
        }
        const auto tables = player::build_rig_tables<core::q16_16>(*rig, channels);
        if (report_problems(fixed_point_diagnostics(tables.problems, loaded.rig.text, o.rig_file),
                            "nothing was simulated")) {
            return exit_bad_input;
        }
    }

    // The show's audio: its clock leads the play (a simulated card), and its envelope the report.
    std::optional<sim::audio_envelope> envelope;
    sim::sim_options so;
    if (shown.show->audio && !o.no_audio) {
#if defined(KR_HAVE_AUDIO)
        if (o.speed != 1) {
            std::cerr << "keyrig sim: --speed " << formats::number_text(o.speed)
                      << " with the show's audio: the sound plays at its own speed (give --no-audio to simulate the "
                         "motion alone at another speed)\n";
            return exit_bad_input;
        }
        auto opened = formats::open_show_audio(*shown.show->audio, o.show_file);
        if (const auto* d = std::get_if<formats::diagnostic>(&opened)) {
            report_problems({*d}, "nothing was simulated");
            return exit_bad_input;
        }
        if (auto* file = std::get_if<formats::audio_file>(&opened)) {
            envelope = sim::audio_envelope{shown.show->audio->offset, 0.01, formats::peak_envelope(*file, 0.01),
                                           shown.show->audio->file};
            so.follow_audio = true;
            so.audio_sample_rate = static_cast<std::uint32_t>(file->info().sample_rate);
            so.audio_rate_error_ppm = o.audio_rate_ppm;
        }
#else
        std::cerr << "keyrig sim: warning: built without audio (-DKEYRIG_AUDIO=OFF): the show's audio is not read; "
                     "show time follows the tick clock\n";
#endif
    }
    so.play.fixed_point = fixed;
    so.play.fits = !o.no_fits;
    so.play.from_s = o.from_s;
    so.play.speed = o.speed;
    so.play.loops = o.loops;
    so.rate_hz = o.rate_hz;
    so.realtime = o.realtime;
    // A progress bar when a person is watching and the run takes more than a second.
    const bool terminal = isatty(STDERR_FILENO) != 0;
    const auto began = std::chrono::steady_clock::now();
    bool drew = false;
    if (terminal) {
        so.progress = [&](double fraction) {
            if (std::chrono::steady_clock::now() - began < std::chrono::seconds(1) && fraction < 1) {
                return;
            }
            if (fraction >= 1 && !drew) {
                return;
            }
            const int width = 40, done = static_cast<int>(fraction * width);
            std::fprintf(stderr, "\rkeyrig sim [%s%s] %3d%%", std::string(static_cast<std::size_t>(done), '#').c_str(),
                         std::string(static_cast<std::size_t>(width - done), ' ').c_str(),
                         static_cast<int>(fraction * 100));
            drew = true;
            if (fraction >= 1) {
                std::fputc('\n', stderr);
            }
        };
    }
    // Every request the simulated Modbus slaves accept, as it arrives (streamed: bounded memory),
    // with the full trace; a decimated trace or none keeps no request log.
    const std::string bus_log = o.out + "/modbus.csv";
    const bool has_modbus = std::any_of(rig->devices.begin(), rig->devices.end(), [](const rig::device_model& d) {
        return d.type == rig::device_type::modbus_tcp || d.type == rig::device_type::modbus_rtu;
    });
    const bool log_bus = has_modbus && detail == sim::trace_detail::full;
    std::ofstream bus;
    if (log_bus) {
        bus.open(bus_log, std::ios::binary | std::ios::trunc);
        bus << "tick,t_s,device,unit,function,address,values\n";
        // Only then: a run that logs nothing makes no record of each request.
        so.bus_write = [&](std::size_t device, std::int64_t tick, double t_s, const hal::sim::recorded_write& w) {
            bus << tick << ',' << formats::number_text(t_s) << ',' << rig->devices[device].name << ','
                << static_cast<int>(w.unit) << ',' << (w.coils ? 15 : 16) << ',' << w.address << ',';
            for (std::size_t i = 0; i < w.values.size(); ++i) {
                bus << (i ? " " : "") << w.values[i];
            }
            bus << '\n';
        };
    } else {
        std::filesystem::remove(bus_log);
    }
    const std::string trace = o.out + "/trace.csv";
    std::ofstream trace_file;
    if (detail != sim::trace_detail::none) {
        trace_file.open(trace, std::ios::binary | std::ios::trunc);
        so.trace_csv = &trace_file;
    } else {
        std::filesystem::remove(trace);
    }
    so.trace = detail;
    const sim::sim_result r = sim::run_sim(*shown.show, *rig, so);
    bus.close();
    trace_file.close();
    const bool bus_failed = log_bus && !bus;
    if (bus_failed || (detail != sim::trace_detail::none && !trace_file)) {
        std::cerr << "keyrig sim: cannot write " << (bus_failed ? bus_log : trace) << ": " << std::strerror(errno)
                  << "\n";
        return exit_output_error;
    }
    const std::vector<std::string> files =
        sim::write_report(r, *shown.show, shown.show->name.empty() ? o.show_file : shown.show->name, o.out,
                          envelope ? &*envelope : nullptr);
    std::cout << "keyrig sim: " << r.ticks << " ticks (" << r.end_time << " s of virtual time), "
              << player::to_string(r.final_state) << " (" << player::to_string(r.reason) << ")\n";
    if (r.followed_audio) {
        std::cout << "  clock: a simulated sound card playing " << shown.show->audio->file << " ("
                  << formats::number_text(o.audio_rate_ppm) << " ppm), " << r.audio_clock.jumps
                  << " jump(s), the first lock included\n";
    }
    std::size_t flagged = 0;
    for (std::size_t a = 0; a < r.axes.size(); ++a) {
        const auto& c = r.axis_final[a].limits;
        const auto spans = sim::tracking_spans(r.axes[a]);
        flagged += spans.size();
        if (c.clamped + c.speed + c.acceleration + c.forced_stop > 0 || !spans.empty()) {
            std::cout << "  " << r.axes[a].name << ": limits clamped " << c.clamped << ", speed " << c.speed
                      << ", acceleration " << c.acceleration << ", forced stops " << c.forced_stop << "; "
                      << spans.size() << " span(s) where the actuator could not keep up\n";
        }
    }
    std::cout << "  report: " << files.front() << "\n  trace:  "
              << (detail == sim::trace_detail::none ? std::string("none (--trace none)")
                  : detail == sim::trace_detail::full
                      ? trace
                      : trace + " (decimated: about " + std::to_string(so.max_trace_points) + " rows per output)")
              << "\n  plots:  " << o.out << "/plots/ (" << files.size() - 1 << " SVG files)\n";
    if (log_bus) {
        std::cout << "  Modbus: " << bus_log << " (every request the simulated slaves received)\n";
    }
    return exit_ok;
}

} // namespace

void add_sim_command(CLI::App& app, std::function<int()>& run) {
    auto o = std::make_shared<sim_cli_options>();
    CLI::App* cmd =
        app.add_subcommand("sim", "Run a show through a rig on simulated devices in virtual time and write a report");
    cmd->add_option("SHOW", o->show_file, "Show file (JSON)")->required();
    cmd->add_option("--rig", o->rig_file, "Rig file (JSON); without one every channel goes to one simulated device");
    cmd->add_option("--out", o->out, "Directory for report.html, trace.csv and plots/ (default: sim-report)");
    cmd->add_flag("--realtime", o->realtime, "Pace the ticks to the wall clock instead of running as fast as possible");
    cmd->add_option("--trace", o->trace,
                    "trace.csv (and modbus.csv): full (every tick), decimated (about 20,000 rows per output, "
                    "no modbus.csv), none; auto (default): full up to 1 h of virtual time, else decimated")
        ->check(CLI::IsMember({"auto", "full", "decimated", "none"}));
    cmd->add_option("--rate", o->rate_hz, "Ticks per second, 1…1000 (default: the rig's rate_hz)")
        ->check(CLI::Range(1, 1000));
    cmd->add_option("--from", o->from_s, "Start this many seconds into the show")->check(finite_number(0, 86400));
    cmd->add_option("--speed", o->speed, "Playback speed scale, (0, 100]")->check(finite_number(0, 100, true));
    cmd->add_option("--loop", o->loops, "Play the show N times (at most 24 h of virtual time in all)")
        ->check(CLI::Range(1, 100'000'000));
    cmd->add_option("--numeric", o->numeric,
                    "double (default), or fixed: the player in Q16.16 as a microcontroller without an FPU runs it "
                    "(the words of `keyrig compile --rig`'s firmware)")
        ->check(CLI::IsMember({"double", "fixed"}));
    cmd->add_flag("--no-audio", o->no_audio, "Ignore the show's audio: show time follows the tick clock");
    cmd->add_flag(
        "--no-fits", o->no_fits,
        "Sample every segment exactly, without the certified fits (as firmware from `keyrig compile --no-fits` does)");
    cmd->add_option("--audio-rate-ppm", o->audio_rate_ppm,
                    "The simulated sound card's clock error (+ runs fast), as a cheap card's might be (default 0)")
        ->check(CLI::Range(-10000.0, 10000.0));
    cmd->callback([&run, o] { run = [o] { return run_sim_command(*o); }; });
}

} // namespace kr::cli
