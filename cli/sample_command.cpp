// keyrig sample: the show's channels at chosen times, as CSV.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "kr/cli/commands.hpp"
#include "kr/cli/sample_schedule.hpp"
#include "kr/formats/show/clip_builder.hpp"
#include "kr/formats/show/show_loader.hpp"

namespace kr::cli {
namespace {

struct sample_options {
    std::string file;
    std::string at;
    std::string from;
    std::string to;
    std::string step;
    std::string numeric = "double";
    std::string channels;
    bool raw = false;
    bool no_fits = false;
};

std::vector<std::string> split(const std::string& s, char sep) {
    std::vector<std::string> out;
    std::string cur;
    for (char c : s) {
        if (c == sep) {
            out.push_back(cur);
            cur.clear();
        } else if (c != ' ') {
            cur += c;
        }
    }
    out.push_back(cur);
    return out;
}

template <typename T>
void append_number(std::string& out, T v, bool raw) {
    if constexpr (core::is_fixed_v<T>) {
        if (raw) { // the fixed-point word itself: what firmware prints, bit for bit
            out += std::to_string(v.raw());
            return;
        }
    }
    char buf[64];
    const double d = core::to_double(v) + 0.0; // -0 prints as 0
    const int n = std::snprintf(buf, sizeof buf, std::is_same_v<T, double> ? "%.17g" : "%.9g", d);
    out.append(buf, static_cast<std::size_t>(n));
}

/// Writes the CSV row by row, in blocks of about 64 KiB: memory does not grow with the output.
/// Returns false when stdout refuses the output (a full disk, a closed pipe).
template <typename V>
bool render(const show::show_model& show, const std::vector<std::size_t>& selected, const sample_schedule& times,
            const show::clip_options& clip_options, bool raw = false) {
    const show::clip_storage<V> clip = show::build_clip<V>(show, clip_options);
    const core::clip_view<V> view = clip.view();
    std::vector<core::track_cursor> cursors(clip.tracks.size());
    std::vector<core::channel_sample<V>> values(clip.tracks.size());
    constexpr std::size_t block = 64 * 1024;
    std::string out = "t";
    auto flush = [&out] {
        const bool ok = std::fwrite(out.data(), 1, out.size(), stdout) == out.size();
        out.clear();
        return ok;
    };
    for (std::size_t c : selected) {
        const std::string& name = clip.names[c];
        switch (clip.tracks[c].type) {
        case core::channel_type::scalar: out += "," + name; break;
        case core::channel_type::vec3: out += "," + name + ".x," + name + ".y," + name + ".z"; break;
        case core::channel_type::quat: out += "," + name + ".w," + name + ".x," + name + ".y," + name + ".z"; break;
        }
    }
    out += "\n";
    for (std::size_t i = 0; i < times.size(); ++i) {
        const sample_time st = times.row(i);
        core::sample_clip(view, st.t, std::span(cursors), std::span(values));
        out += st.text;
        for (std::size_t c : selected) {
            const auto& v = values[c];
            auto put = [&](auto x) {
                out += ',';
                append_number(out, x, raw);
            };
            switch (clip.tracks[c].type) {
            case core::channel_type::scalar: put(v.scalar); break;
            case core::channel_type::vec3: put(v.vec.x), put(v.vec.y), put(v.vec.z); break;
            case core::channel_type::quat: put(v.rot.w), put(v.rot.x), put(v.rot.y), put(v.rot.z); break;
            }
        }
        out += "\n";
        if (out.size() >= block && !flush()) {
            return false;
        }
    }
    return flush() && std::fflush(stdout) == 0;
}

int bad(const std::string& message) {
    std::cerr << "keyrig sample: " << message << "\n";
    return exit_bad_input;
}

int run_sample(const sample_options& o) {
    // Times first: argument errors need no file.
    const sample_schedule::parsed times = sample_schedule::parse(o.at, o.from, o.to, o.step);
    if (!times.schedule) {
        return bad(times.error);
    }
    if (o.numeric != "double" && o.numeric != "float" && o.numeric != "fixed") {
        return bad("--numeric must be double, float or fixed");
    }
    if (o.raw && o.numeric != "fixed") {
        return bad("--raw prints fixed-point words: it needs --numeric fixed");
    }
    const show::show_load_result r = show::load_show_file(o.file);
    if (!r.show) {
        for (const auto& p : r.problems) {
            std::cerr << p.to_string() << "\n";
        }
        return exit_bad_input;
    }
    std::vector<std::size_t> selected;
    if (o.channels.empty()) {
        for (std::size_t c = 0; c < r.show->channels.size(); ++c) {
            selected.push_back(c);
        }
    } else {
        for (const std::string& name : split(o.channels, ',')) {
            std::size_t c = 0;
            while (c < r.show->channels.size() && r.show->channels[c].name != name) {
                ++c;
            }
            if (c == r.show->channels.size()) {
                return bad("--channels: the show has no channel \"" + name + "\"");
            }
            selected.push_back(c);
        }
    }
    bool written = false;
    const show::clip_options clip_options{!o.no_fits};
    if (o.numeric == "fixed") {
        written = render<core::q16_16>(*r.show, selected, *times.schedule, clip_options, o.raw);
    } else if (o.numeric == "float") {
        written = render<float>(*r.show, selected, *times.schedule, clip_options);
    } else {
        written = render<double>(*r.show, selected, *times.schedule, clip_options);
    }
    if (!written) {
        std::cerr << "keyrig sample: cannot write the CSV to stdout: " << std::strerror(errno) << "\n";
        return exit_output_error;
    }
    return exit_ok;
}

} // namespace

void add_sample_command(CLI::App& app, std::function<int()>& run) {
    auto o = std::make_shared<sample_options>();
    CLI::App* cmd = app.add_subcommand("sample", "Print the show's channel values at chosen times as CSV");
    cmd->add_option("SHOW", o->file, "Show file (JSON)")->required();
    cmd->add_option("--at", o->at, "Comma-separated times in seconds, e.g. 0,0.5,1.25");
    cmd->add_option("--from", o->from, "First time of a range (seconds)");
    cmd->add_option("--to", o->to, "Last time of a range (seconds, inclusive)");
    cmd->add_option("--step", o->step, "Step of the range (seconds, ≥ 1 µs)");
    cmd->add_option("--numeric", o->numeric,
                    "Number type of the core: double (default), float or fixed "
                    "(Q16.16 values, Q3.29 rotations, as on a microcontroller)");
    cmd->add_flag("--raw", o->raw, "With --numeric fixed: the raw words (Q16.16 values, Q3.29 quaternion components)");
    cmd->add_option("--channels", o->channels, "Comma-separated channel names (default: all, in show order)");
    cmd->add_flag(
        "--no-fits", o->no_fits,
        "Sample every segment exactly, without the certified fits (as firmware from `keyrig compile --no-fits` does)");
    cmd->callback([&run, o] { run = [o] { return run_sample(*o); }; });
}

} // namespace kr::cli
