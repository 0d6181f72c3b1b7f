// The keyrig subcommands. Each registers its options on the CLI11 app and runs when chosen.
// Exit codes (docs/cli.md): 0 success, 2 bad input (show file or arguments), 3–5 from play.
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include "kr/firmware/boards/linux/rig_devices.hpp"
#include "kr/firmware/player/rig_tables_builder.hpp"
#include "kr/formats/json/diagnostic.hpp"

namespace kr::cli {

inline constexpr const char* keyrig_version = "0.1.0";

inline constexpr int exit_ok = 0;
inline constexpr int exit_bad_input = 2;
inline constexpr int exit_device_error = 3;    ///< a device could not be opened at start
inline constexpr int exit_estop = 4;           ///< the e-stop tripped (and was not reset)
inline constexpr int exit_device_fault = 5;    ///< a device was lost and its policy stopped the show
inline constexpr int exit_output_error = 74;   ///< an output could not be written (EX_IOERR): stdout closed, disk full
inline constexpr int exit_internal_error = 70; ///< a bug in keyrig (EX_SOFTWARE of sysexits.h)

/// An option's number must be finite and within [lo, hi] (or (lo, hi] with `lo_open`): CLI11's
/// own range checks let NaN through (every comparison with it is false).
inline CLI::Validator finite_number(double lo, double hi, bool lo_open = false) {
    const std::string range = (lo_open ? "(" : "[") + CLI::detail::to_string(lo) + ", " +
                              CLI::detail::to_string(hi) + "]";
    return CLI::Validator(
        [lo, hi, lo_open, range](std::string& text) -> std::string {
            char* end = nullptr;
            const double v = std::strtod(text.c_str(), &end);
            if (text.empty() || end == nullptr || *end != '\0' || !std::isfinite(v)) {
                return "\"" + text + "\" is not a finite number";
            }
            if (v < lo || v > hi || (lo_open && v == lo)) {
                return text + " is outside " + range;
            }
            return {};
        },
        "NUMBER in " + range);
}

/// Prints each problem (FILE:LINE:COL: POINTER: message) and the count with what it means for
/// the command ("nothing was played"); returns whether there were any.
inline bool report_problems(const std::vector<formats::diagnostic>& problems, const char* consequence = nullptr) {
    for (const auto& p : problems) {
        std::cerr << p.to_string() << "\n";
    }
    if (problems.empty()) {
        return false;
    }
    std::cerr << problems.size() << " problem" << (problems.size() == 1 ? "" : "s")
              << (consequence ? std::string("; ") + consequence : std::string()) << "\n";
    return true;
}

/// Opens every device of the rig (play, serve). When one cannot be opened, prints why and
/// `command: a device could not be opened; consequence`, lets go of the others and returns
/// false: the caller exits with exit_device_error before anything moved.
inline bool open_devices(const rig::rig_model& rig, const std::string& rig_file, const hal::monotonic_clock& clock,
                         player::triggers& trig, player::opened_devices& out, const char* command,
                         const char* consequence) {
    out = player::open_rig_devices(rig, rig_file, clock, trig);
    if (out.problems.empty()) {
        return true;
    }
    for (const auto& p : out.problems) {
        std::cerr << p << "\n";
    }
    std::cerr << command << ": a device could not be opened; " << consequence << "\n";
    out.release_all();
    return false;
}

/// The rig values a fixed-point player cannot hold (rig_tables_builder) as diagnostics in the
/// rig file (compile, sim --numeric fixed).
[[nodiscard]] std::vector<formats::diagnostic>
fixed_point_diagnostics(const std::vector<player::table_problem>& problems, const std::string& rig_text,
                        const std::string& rig_file);

/// Adds the subcommand; `run` is set to the function that executes it once parsed.
void add_check_command(CLI::App& app, std::function<int()>& run);
void add_sample_command(CLI::App& app, std::function<int()>& run);
void add_compile_command(CLI::App& app, std::function<int()>& run);
void add_play_command(CLI::App& app, std::function<int()>& run);
void add_sim_command(CLI::App& app, std::function<int()>& run);
#if defined(KR_HAVE_AUDIO)
void add_jaw_command(CLI::App& app, std::function<int()>& run);
#endif
#if defined(KR_HAVE_MQTT)
void add_serve_command(CLI::App& app, std::function<int()>& run);
#endif

} // namespace kr::cli
