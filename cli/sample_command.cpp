// keyrig sample: the show's channels at chosen times, as CSV.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "kr/cli/commands.hpp"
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
};

struct sample_time {
    core::micros t;
    std::string text; ///< printed in the t column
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

std::optional<double> parse_seconds(const std::string& text) {
    double v = 0;
    const char* end = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(text.data(), end, v);
    if (ec != std::errc{} || ptr != end || !std::isfinite(v) || std::fabs(v) > 1e9) {
        return std::nullopt;
    }
    return v;
}

/// Exact decimal seconds of a µs time: 250000 → "0.25".
std::string seconds_text(core::micros t) {
    const bool negative = t < 0;
    const auto mag = static_cast<unsigned long long>(negative ? -t : t);
    std::string s = std::to_string(mag / 1000000);
    unsigned long long frac = mag % 1000000;
    if (frac != 0) {
        std::string digits = std::to_string(frac);
        digits.insert(0, 6 - digits.size(), '0');
        while (digits.back() == '0') {
            digits.pop_back();
        }
        s += "." + digits;
    }
    return negative ? "-" + s : s;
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
    const double d = core::to_double(v);
    const int n = std::snprintf(buf, sizeof buf, std::is_same_v<T, double> ? "%.17g" : "%.9g", d);
    out.append(buf, static_cast<std::size_t>(n));
}

template <typename V>
std::string render(const show::show_model& show, const std::vector<std::size_t>& selected,
                   const std::vector<sample_time>& times, bool raw = false) {
    const show::clip_storage<V> clip = show::build_clip<V>(show);
    const core::clip_view<V> view = clip.view();
    std::vector<core::track_cursor> cursors(clip.tracks.size());
    std::vector<core::channel_sample<V>> values(clip.tracks.size());
    std::string out = "t";
    for (std::size_t c : selected) {
        const std::string& name = clip.names[c];
        switch (clip.tracks[c].type) {
        case core::channel_type::scalar: out += "," + name; break;
        case core::channel_type::vec3: out += "," + name + ".x," + name + ".y," + name + ".z"; break;
        case core::channel_type::quat: out += "," + name + ".w," + name + ".x," + name + ".y," + name + ".z"; break;
        }
    }
    out += "\n";
    for (const sample_time& st : times) {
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
    }
    return out;
}

int bad(const std::string& message) {
    std::cerr << "keyrig sample: " << message << "\n";
    return exit_bad_input;
}

int run_sample(const sample_options& o) {
    // Times first: argument errors need no file.
    std::vector<sample_time> times;
    const bool have_range = !o.from.empty() || !o.to.empty() || !o.step.empty();
    if (o.at.empty() == !have_range) {
        return bad("give either --at T1,T2,… or all of --from, --to and --step");
    }
    constexpr std::size_t max_rows = 10'000'000;
    if (!o.at.empty()) {
        for (const std::string& token : split(o.at, ',')) {
            const auto s = parse_seconds(token);
            if (!s) {
                return bad("--at: \"" + token + "\" is not a time in seconds");
            }
            times.push_back({core::micros_from_seconds(*s), token});
        }
    } else {
        if (o.from.empty() || o.to.empty() || o.step.empty()) {
            return bad("--from, --to and --step go together");
        }
        const auto from = parse_seconds(o.from), to = parse_seconds(o.to), step = parse_seconds(o.step);
        if (!from || !to || !step) {
            return bad("--from, --to and --step must be times in seconds");
        }
        const core::micros a = core::micros_from_seconds(*from), b = core::micros_from_seconds(*to),
                           d = core::micros_from_seconds(*step);
        if (d <= 0) {
            return bad("--step must be at least 1 µs (0.000001)");
        }
        if (b < a) {
            return bad("--to must not be before --from");
        }
        if (static_cast<std::size_t>((b - a) / d) + 1 > max_rows) {
            return bad("that is more than " + std::to_string(max_rows) + " rows; use a larger --step");
        }
        for (core::micros t = a; t <= b; t += d) {
            times.push_back({t, seconds_text(t)});
        }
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
    std::string csv;
    if (o.numeric == "fixed") {
        csv = render<core::q16_16>(*r.show, selected, times, o.raw);
    } else if (o.numeric == "float") {
        csv = render<float>(*r.show, selected, times);
    } else {
        csv = render<double>(*r.show, selected, times);
    }
    std::fwrite(csv.data(), 1, csv.size(), stdout);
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
    cmd->callback([&run, o] { run = [o] { return run_sample(*o); }; });
}

} // namespace kr::cli
