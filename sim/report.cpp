#include "kr/sim/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace kr::sim {
namespace {

std::vector<tick_span> spans_where(std::size_t n, const auto& flagged) {
    std::vector<tick_span> out;
    for (std::size_t i = 0; i < n; ++i) {
        if (!flagged(i)) {
            continue;
        }
        if (!out.empty() && out.back().last + 1 == i) {
            out.back().last = i;
        } else {
            out.push_back({i, i});
        }
    }
    return out;
}

std::string fmt(double v, int digits = 4) {
    char buf[32];
    v = v == 0 ? 0.0 : v; // never "-0"
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    return buf;
}

std::string escape(const std::string& s) {
    std::string out;
    for (char c : s) {
        switch (c) {
        case '<': out += "&lt;"; break;
        case '>': out += "&gt;"; break;
        case '&': out += "&amp;"; break;
        case '"': out += "&quot;"; break;
        default: out += c;
        }
    }
    return out;
}

std::string file_name(const std::string& s) {
    std::string out;
    for (char c : s) {
        out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.') ? c : '_';
    }
    return out;
}

/// A "nice" step for about `count` ticks over `span`.
double nice_step(double span, int count) {
    const double raw = span / count;
    const double p = std::pow(10.0, std::floor(std::log10(raw)));
    for (double m : {1.0, 2.0, 5.0, 10.0}) {
        if (raw <= m * p) {
            return m * p;
        }
    }
    return 10 * p;
}

// One plot's frame: data to pixel coordinates.
struct frame {
    double w = 960, h = 240, left = 64, right = 16, top = 24, bottom = 32;
    double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
    [[nodiscard]] double px(double x) const { return left + (x - x0) / (x1 - x0) * (w - left - right); }
    [[nodiscard]] double py(double y) const { return top + (y1 - y) / (y1 - y0) * (h - top - bottom); }
};

// Min/max per pixel column keeps every peak while a 10-minute show stays a few thousand points.
std::string polyline(const frame& f, const std::vector<double>& xs, const std::vector<double>& ys, const char* color,
                     const char* extra = "") {
    std::ostringstream pts;
    const double columns = f.w - f.left - f.right;
    std::size_t i = 0;
    const std::size_t n = std::min(xs.size(), ys.size());
    while (i < n) {
        const auto column = static_cast<long>((f.px(xs[i]) - f.left) / (f.w - f.left - f.right) * columns);
        double lo = ys[i], hi = ys[i];
        std::size_t lo_i = i, hi_i = i, j = i;
        while (j < n && static_cast<long>((f.px(xs[j]) - f.left) / (f.w - f.left - f.right) * columns) == column) {
            if (ys[j] < lo)
                lo = ys[j], lo_i = j;
            if (ys[j] > hi)
                hi = ys[j], hi_i = j;
            ++j;
        }
        const std::size_t a = std::min(lo_i, hi_i), b = std::max(lo_i, hi_i);
        pts << fmt(f.px(xs[i]), 6) << ',' << fmt(f.py(ys[i]), 6) << ' ';
        if (a != i)
            pts << fmt(f.px(xs[a]), 6) << ',' << fmt(f.py(ys[a]), 6) << ' ';
        if (b != a)
            pts << fmt(f.px(xs[b]), 6) << ',' << fmt(f.py(ys[b]), 6) << ' ';
        if (j - 1 != b && j - 1 != i)
            pts << fmt(f.px(xs[j - 1]), 6) << ',' << fmt(f.py(ys[j - 1]), 6) << ' ';
        i = j;
    }
    return std::string("<polyline fill=\"none\" stroke=\"") + color + "\" stroke-width=\"1.5\" " + extra +
           " points=\"" + pts.str() + "\"/>\n";
}

std::string axes(const frame& f, const std::string& x_label, const std::string& y_label) {
    std::ostringstream s;
    s << "<rect x=\"" << f.left << "\" y=\"" << f.top << "\" width=\"" << f.w - f.left - f.right << "\" height=\""
      << f.h - f.top - f.bottom << "\" fill=\"none\" stroke=\"#999\"/>\n";
    const double xs = nice_step(f.x1 - f.x0, 10);
    for (double x = std::ceil(f.x0 / xs) * xs; x <= f.x1 + 1e-9; x += xs) {
        s << "<line x1=\"" << fmt(f.px(x), 6) << "\" y1=\"" << f.h - f.bottom << "\" x2=\"" << fmt(f.px(x), 6)
          << "\" y2=\"" << f.top << "\" stroke=\"#eee\"/>"
          << "<text x=\"" << fmt(f.px(x), 6) << "\" y=\"" << f.h - f.bottom + 14
          << "\" font-size=\"11\" text-anchor=\"middle\">" << fmt(x) << "</text>\n";
    }
    const double ys = nice_step(f.y1 - f.y0, 5);
    for (double y = std::ceil(f.y0 / ys) * ys; y <= f.y1 + 1e-9; y += ys) {
        s << "<line x1=\"" << f.left << "\" y1=\"" << fmt(f.py(y), 6) << "\" x2=\"" << f.w - f.right << "\" y2=\""
          << fmt(f.py(y), 6) << "\" stroke=\"#eee\"/>"
          << "<text x=\"" << f.left - 6 << "\" y=\"" << fmt(f.py(y) + 4, 6)
          << "\" font-size=\"11\" text-anchor=\"end\">" << fmt(y) << "</text>\n";
    }
    s << "<text x=\"" << f.w - f.right << "\" y=\"" << f.h - 4 << "\" font-size=\"11\" text-anchor=\"end\">"
      << escape(x_label) << "</text>\n";
    s << "<text x=\"4\" y=\"14\" font-size=\"11\">" << escape(y_label) << "</text>\n";
    return s.str();
}

std::string bands(const frame& f, const std::vector<double>& time, const std::vector<tick_span>& spans,
                  const char* color, const char* what) {
    std::ostringstream s;
    const double half = time.size() > 1 ? (time[1] - time[0]) / 2 : 0.005;
    auto draw = [&](double a, double b, std::size_t first, std::size_t last) {
        s << "<rect class=\"" << what << "\" x=\"" << fmt(a, 6) << "\" y=\"" << f.top << "\" width=\""
          << fmt(std::max(b - a, 1.0), 6) << "\" height=\"" << f.h - f.top - f.bottom << "\" fill=\"" << color
          << "\"><title>" << what << " " << fmt(time[first]) << "–" << fmt(time[last]) << " s</title></rect>\n";
    };
    // Bands less than a pixel apart are drawn as one, titled with the whole range: a day's run
    // has tens of thousands of spans, which would make as many rectangles that no eye can tell
    // apart (and a plot that grows with the run). A plot has at most one band per pixel.
    bool open = false;
    double run_a = 0, run_b = 0;
    std::size_t run_first = 0, run_last = 0;
    for (const tick_span& sp : spans) {
        const double a = f.px(time[sp.first] - half), b = std::max(f.px(time[sp.last] + half), a + 1.0);
        if (open && a <= run_b + 1.0) {
            run_b = std::max(run_b, b);
            run_last = sp.last;
            continue;
        }
        if (open) {
            draw(run_a, run_b, run_first, run_last);
        }
        open = true;
        run_a = a, run_b = b, run_first = sp.first, run_last = sp.last;
    }
    if (open) {
        draw(run_a, run_b, run_first, run_last);
    }
    return s.str();
}

// Where each key of a channel falls on the run's time axis (its first play).
std::vector<double> key_times(const sim_result& r, const show::show_model& show, const std::string& channel) {
    std::vector<double> out;
    const auto ch =
        std::find_if(show.channels.begin(), show.channels.end(), [&](const auto& c) { return c.name == channel; });
    if (ch == show.channels.end()) {
        return out;
    }
    for (const auto& key : ch->keys) {
        for (std::size_t i = 0; i < r.time.size(); ++i) {
            if (r.state[i] == player::player_state::playing && r.show_time[i] + 1e-9 >= key.t) {
                out.push_back(r.time[i]);
                break;
            }
        }
    }
    return out;
}

struct axis_summary {
    double peak_speed = 0;
    double peak_error = 0;
    double flagged_s = 0;
};

/// From every tick of the run (not the plotted points).
axis_summary summarize(const sim_result& r, const axis_trace& a) {
    axis_summary s;
    s.peak_speed = a.peak_speed;
    s.peak_error = a.peak_error;
    s.flagged_s = static_cast<double>(a.lagging_ticks) / r.rate_hz;
    return s;
}

std::string axis_svg(const sim_result& r, const show::show_model& show, const axis_trace& a) {
    frame f;
    f.x0 = 0;
    f.x1 = std::max(r.time.empty() ? 1.0 : r.time.back(), 1e-3);
    double lo = 1e300, hi = -1e300;
    for (const auto* v : {&a.target, &a.position, &a.modelled}) {
        for (double y : *v) {
            lo = std::min(lo, y), hi = std::max(hi, y);
        }
    }
    if (!(hi > lo)) {
        lo -= 1, hi += 1;
    }
    f.y0 = lo - 0.06 * (hi - lo);
    f.y1 = hi + 0.06 * (hi - lo);
    std::ostringstream s;
    s << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" data-output=\"" << escape(a.name)
      << "\" viewBox=\"0 0 " << f.w << ' ' << f.h << "\" width=\"" << f.w << "\" height=\"" << f.h
      << "\" font-family=\"sans-serif\">\n";
    s << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    s << bands(f, r.time, limit_spans(a), "rgba(220,40,40,0.18)", "limit");
    s << bands(f, r.time, tracking_spans(a), "rgba(255,150,0,0.30)", "tracking");
    s << axes(f, "time (s)", a.name + (a.unit.empty() ? "" : " (" + a.unit + ")"));
    for (double kt : key_times(r, show, a.channel)) {
        s << "<path class=\"key\" d=\"M" << fmt(f.px(kt), 6) << ',' << f.top
          << " l-4,-8 h8 z\" fill=\"#444\"><title>key at " << fmt(kt) << " s</title></path>\n";
    }
    s << polyline(f, r.time, a.target, "#999", "stroke-dasharray=\"4 3\" class=\"sampled\"");
    s << polyline(f, r.time, a.position, "#1f6fd1", "class=\"envelope\"");
    if (a.actuator != rig::actuator_kind::none) {
        s << polyline(f, r.time, a.modelled, "#e07b00", "class=\"actuator\"");
    }
    s << "<g font-size=\"11\"><text x=\"" << f.w - 330 << "\" y=\"14\" fill=\"#999\">- - sampled</text>"
      << "<text x=\"" << f.w - 260 << "\" y=\"14\" fill=\"#1f6fd1\">— after the envelope</text>"
      << (a.actuator != rig::actuator_kind::none
              ? "<text x=\"" + fmt(f.w - 130) + "\" y=\"14\" fill=\"#e07b00\">— modelled servo</text>"
              : std::string())
      << "</g>\n</svg>\n";
    return s.str();
}

std::string digital_svg(const sim_result& r, const digital_trace& d) {
    frame f;
    f.h = 120;
    f.x1 = std::max(r.time.empty() ? 1.0 : r.time.back(), 1e-3);
    f.y0 = -0.2;
    f.y1 = 2.4;
    std::vector<double> level(d.level.begin(), d.level.end()), modelled;
    for (auto m : d.modelled) {
        modelled.push_back(m + 1.2);
    }
    std::ostringstream s;
    s << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" data-output=\"" << escape(d.name)
      << "\" viewBox=\"0 0 " << f.w << ' ' << f.h << "\" width=\"" << f.w << "\" height=\"" << f.h
      << "\" font-family=\"sans-serif\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << bands(f, r.time, spans_where(d.mismatch.size(), [&](std::size_t i) { return d.mismatch[i] != 0; }),
               "rgba(255,150,0,0.30)", "tracking")
      << axes(f, "time (s)", d.name + ": line (lower), modelled valve (upper)")
      << polyline(f, r.time, level, "#1f6fd1", "class=\"envelope\"")
      << polyline(f, r.time, modelled, "#e07b00", "class=\"actuator\"") << "</svg>\n";
    return s.str();
}

// The head's aim: tilt over pan, as the envelope sent it and as the servos got there.
std::string aim_svg(const axis_trace& pan, const axis_trace& tilt, const std::string& name) {
    frame f;
    f.w = 480;
    f.h = 360;
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (std::size_t i = 0; i < pan.position.size(); ++i) {
        for (double x : {pan.position[i], pan.modelled[i]})
            x0 = std::min(x0, x), x1 = std::max(x1, x);
        for (double y : {tilt.position[i], tilt.modelled[i]})
            y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
    if (!(x1 > x0))
        x0 -= 1, x1 += 1;
    if (!(y1 > y0))
        y0 -= 1, y1 += 1;
    f.x0 = x0 - 0.05 * (x1 - x0), f.x1 = x1 + 0.05 * (x1 - x0);
    f.y0 = y0 - 0.05 * (y1 - y0), f.y1 = y1 + 0.05 * (y1 - y0);
    std::ostringstream pts_env, pts_mod;
    const std::size_t step = std::max<std::size_t>(1, pan.position.size() / 3000);
    for (std::size_t i = 0; i < pan.position.size(); i += step) {
        pts_env << fmt(f.px(pan.position[i]), 6) << ',' << fmt(f.py(tilt.position[i]), 6) << ' ';
        pts_mod << fmt(f.px(pan.modelled[i]), 6) << ',' << fmt(f.py(tilt.modelled[i]), 6) << ' ';
    }
    std::ostringstream s;
    s << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot aim\" data-output=\"" << escape(name)
      << "\" viewBox=\"0 0 " << f.w << ' ' << f.h << "\" width=\"" << f.w << "\" height=\"" << f.h
      << "\" font-family=\"sans-serif\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << axes(f, "pan (deg)", name + ": tilt (deg) over pan")
      << "<polyline class=\"envelope\" fill=\"none\" stroke=\"#1f6fd1\" stroke-width=\"1.5\" points=\"" << pts_env.str()
      << "\"/>\n"
      << "<polyline class=\"actuator\" fill=\"none\" stroke=\"#e07b00\" stroke-width=\"1\" points=\"" << pts_mod.str()
      << "\"/>\n"
      << "</svg>\n";
    return s.str();
}

// The audio's peak level at each tick: what the card played then (silent unless playing).
std::string audio_svg(const sim_result& r, const audio_envelope& a) {
    frame f;
    f.h = 140;
    f.x1 = std::max(r.time.empty() ? 1.0 : r.time.back(), 1e-3);
    f.y0 = 0;
    f.y1 = 1.05;
    std::vector<double> level(r.time.size(), 0.0);
    for (std::size_t i = 0; i < r.time.size(); ++i) {
        if (r.state[i] != player::player_state::playing || a.peak.empty() || !(a.step_s > 0)) {
            continue;
        }
        const double at = (r.show_time[i] - a.offset_s) / a.step_s;
        if (at >= 0 && at < static_cast<double>(a.peak.size())) {
            level[i] = a.peak[static_cast<std::size_t>(at)];
        }
    }
    std::ostringstream s;
    s << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" data-output=\"audio\" viewBox=\"0 0 " << f.w << ' '
      << f.h << "\" width=\"" << f.w << "\" height=\"" << f.h << "\" font-family=\"sans-serif\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << axes(f, "time (s)", "audio: " + a.file + " (peak level)")
      << polyline(f, r.time, level, "#6a3d9a", "class=\"audio\"") << "</svg>\n";
    return s.str();
}

} // namespace

std::vector<tick_span> tracking_spans(const axis_trace& a) {
    if (a.actuator == rig::actuator_kind::none) {
        return {};
    }
    return spans_where(a.worst_error.size(), [&](std::size_t i) { return a.worst_error[i] > a.tracking_threshold; });
}

std::vector<tick_span> limit_spans(const axis_trace& a) {
    return spans_where(a.limit_hit.size(), [&](std::size_t i) { return a.limit_hit[i] != 0; });
}

std::vector<std::string> write_report(const sim_result& r, const show::show_model& show, const std::string& show_name,
                                      const std::string& dir, const audio_envelope* audio) {
    namespace fs = std::filesystem;
    fs::create_directories(fs::path(dir) / "plots");
    std::vector<std::string> written;
    std::ostringstream html;
    html << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>keyrig sim: " << escape(show_name)
         << "</title>\n<style>body{font-family:sans-serif;margin:24px;color:#222}table{border-collapse:collapse}"
            "td,th{border:1px solid #ccc;padding:4px "
            "8px;text-align:right}th{background:#f4f4f4}td:first-child{text-align:left}"
            ".warn{background:#fff1dc}section{margin:24px 0}svg{max-width:100%;height:auto}</style></head><body>\n";
    html << "<h1>keyrig sim: " << escape(show_name) << "</h1>\n<p>" << r.ticks << " ticks at " << r.rate_hz
         << " Hz (" << fmt(r.end_time, 6) << " s, virtual time); ended " << player::to_string(r.final_state) << " ("
         << player::to_string(r.reason) << ").</p>\n";
    if (r.stride > 1) {
        html << "<p>The plots show one point per " << r.stride << " ticks (the last of each " << r.stride
             << "); the bands mark a limit hit or a lagging actuator in any of its ticks, and the summary's figures "
                "are from every tick.</p>\n";
    }
    html
        << "<p>Plots: <span style=\"color:#999\">dashed grey</span> what the show (or homing, or the stop ramp) asked; "
           "<span style=\"color:#1f6fd1\">blue</span> after the safety envelope, as sent; "
           "<span style=\"color:#e07b00\">orange</span> the modelled actuator. Red bands: a limit changed the output; "
           "orange bands: the actuator was further behind than its threshold. Triangles: keys.</p>\n";
    html << "<h2>Summary</h2>\n<table id=\"summary\"><tr><th>output</th><th>actuator</th><th>clamped</th><th>speed</th>"
            "<th>acceleration</th><th>forced stops</th><th>peak speed (/s)</th><th>peak tracking error</th>"
            "<th>threshold</th><th>flagged (s)</th></tr>\n";
    for (std::size_t i = 0; i < r.axes.size(); ++i) {
        const axis_trace& a = r.axes[i];
        const auto& c = r.axis_final[i].limits;
        const axis_summary s = summarize(r, a);
        const char* kind = a.actuator == rig::actuator_kind::servo ? "servo" : "none";
        html << "<tr" << (s.flagged_s > 0 ? " class=\"warn\"" : "") << "><td>" << escape(a.name) << "</td><td>" << kind
             << "</td><td>" << c.clamped << "</td><td>" << c.speed << "</td><td>" << c.acceleration << "</td><td>"
             << c.forced_stop << "</td><td>" << fmt(s.peak_speed) << "</td><td>" << fmt(s.peak_error) << "</td><td>"
             << fmt(a.tracking_threshold) << "</td><td>" << fmt(s.flagged_s) << "</td></tr>\n";
    }
    for (const digital_trace& d : r.digitals) {
        const auto mismatched = d.mismatched_ticks;
        html << "<tr><td>" << escape(d.name) << "</td><td>valve</td><td colspan=\"7\"></td><td>"
             << fmt(static_cast<double>(mismatched) / r.rate_hz) << "</td></tr>\n";
    }
    html << "</table>\n<p>Late ticks " << r.loop.late << ", missed " << r.loop.missed << ". Devices: ";
    for (std::size_t d = 0; d < r.device_names.size(); ++d) {
        html << escape(r.device_names[d]) << " " << r.devices[d].frames.written << " frames"
             << (d + 1 < r.device_names.size() ? ", " : "");
    }
    html << ".</p>\n";
    if (r.followed_audio) {
        html << "<p>Show time followed the simulated sound card playing the show's audio (" << r.audio_clock.jumps
             << " jump" << (r.audio_clock.jumps == 1 ? "" : "s") << ", the first lock included; last error "
             << r.audio_clock.last_error << " µs).</p>\n";
    }
    std::set<std::string> used_files; // names that differ may sanitise alike ("a b", "a_b")
    auto emit = [&](const std::string& name, const std::string& svg) {
        html << "<section><h2>" << escape(name) << "</h2>\n" << svg << "</section>\n";
        std::string file = file_name(name);
        for (int n = 2; !used_files.insert(file).second; ++n) {
            file = file_name(name) + "-" + std::to_string(n);
        }
        const std::string path = (fs::path(dir) / "plots" / (file + ".svg")).string();
        std::ofstream(path) << svg;
        written.push_back(path);
    };
    if (audio != nullptr) {
        emit("audio", audio_svg(r, *audio));
    }
    for (const axis_trace& a : r.axes) {
        emit(a.name, axis_svg(r, show, a));
    }
    for (const auto& [pan, tilt] : r.pan_tilt) {
        std::string head = r.axes[pan].name.substr(0, r.axes[pan].name.rfind('.'));
        emit(head + " aim", aim_svg(r.axes[pan], r.axes[tilt], head));
    }
    for (const digital_trace& d : r.digitals) {
        emit(d.name, digital_svg(r, d));
    }
    html << "</body></html>\n";
    const std::string path = (fs::path(dir) / "report.html").string();
    std::ofstream(path) << html.str();
    written.insert(written.begin(), path);
    return written;
}

} // namespace kr::sim
