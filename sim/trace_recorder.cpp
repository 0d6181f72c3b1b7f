#include "kr/sim/trace_recorder.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "kr/sim/sim_run.hpp"

namespace kr::sim {

trace_recorder::trace_recorder(sim_result& r, std::size_t max_points, std::ostream* csv, trace_detail detail,
                               std::int64_t csv_every)
    : m_r(r), m_max_points(max_points), m_csv(detail == trace_detail::none ? nullptr : csv), m_detail(detail),
      m_csv_every(csv_every > 0 ? csv_every : 1), m_axes(r.axes.size()), m_digitals(r.digitals.size()), m_bucket_axes(r.axes.size()),
      m_bucket_worst_error(r.axes.size(), 0.0), m_bucket_digitals(r.digitals.size()),
      m_bucket_mismatch(r.digitals.size(), false), m_previous_position(r.axes.size(), 0.0) {
    // Room for every point there will ever be: no allocation while the run goes on.
    const std::size_t room = max_points > 0 ? 2 * max_points + 1 : 0;
    r.time.reserve(room);
    r.show_time.reserve(room);
    r.state.reserve(room);
    for (axis_trace& a : r.axes) {
        for (auto* v : {&a.target, &a.position, &a.device, &a.modelled, &a.worst_error}) {
            v->reserve(room);
        }
        a.limit_hit.reserve(room);
    }
    for (digital_trace& d : r.digitals) {
        d.value.reserve(room);
        d.level.reserve(room);
        d.modelled.reserve(room);
        d.mismatch.reserve(room);
    }
    if (m_csv != nullptr) {
        *m_csv << "tick,time_s,show_time_s,state,output,sampled,envelope,device,actuator\n";
    }
}

void trace_recorder::record(std::int64_t tick, double time_s, double show_time_s, player::player_state state) {
    const double dt = 1.0 / m_r.rate_hz;
    // The whole run's figures, from every tick.
    for (std::size_t a = 0; a < m_axes.size(); ++a) {
        const axis_tick& v = m_axes[a];
        axis_trace& tr = m_r.axes[a];
        if (!m_first) {
            tr.peak_speed = std::max(tr.peak_speed, std::abs(v.position - m_previous_position[a]) / dt);
        }
        m_previous_position[a] = v.position;
        const double error = std::abs(v.modelled - v.position);
        tr.peak_error = std::max(tr.peak_error, error);
        if (tr.actuator != rig::actuator_kind::none && error > tr.tracking_threshold) {
            ++tr.lagging_ticks;
        }
        m_bucket_worst_error[a] = std::max(m_bucket_worst_error[a], error);
        const bool hit = m_bucket_axes[a].limit_hit || v.limit_hit;
        m_bucket_axes[a] = v;
        m_bucket_axes[a].limit_hit = hit;
    }
    for (std::size_t d = 0; d < m_digitals.size(); ++d) {
        const digital_tick& v = m_digitals[d];
        if (v.level != v.modelled) {
            ++m_r.digitals[d].mismatched_ticks;
            m_bucket_mismatch[d] = true;
        }
        m_bucket_digitals[d] = v;
    }
    m_first = false;
    m_tick = tick;
    m_time = time_s;
    m_show_time = show_time_s;
    m_state = state;
    ++m_r.ticks;
    m_r.end_time = time_s;
    if (m_detail == trace_detail::full || (m_detail == trace_detail::decimated && tick % m_csv_every == 0)) {
        write_row(tick, time_s, show_time_s, state);
    }
    if (++m_in_bucket >= m_r.stride) {
        keep_point();
    }
}

void trace_recorder::finish() {
    if (m_in_bucket > 0) {
        keep_point();
    }
}

void trace_recorder::keep_point() {
    m_r.time.push_back(m_time);
    m_r.show_time.push_back(m_show_time);
    m_r.state.push_back(m_state);
    for (std::size_t a = 0; a < m_bucket_axes.size(); ++a) {
        axis_trace& tr = m_r.axes[a];
        const axis_tick& v = m_bucket_axes[a];
        tr.target.push_back(v.target);
        tr.position.push_back(v.position);
        tr.device.push_back(v.device);
        tr.modelled.push_back(v.modelled);
        tr.limit_hit.push_back(v.limit_hit ? 1 : 0);
        tr.worst_error.push_back(m_bucket_worst_error[a]);
        m_bucket_axes[a].limit_hit = false;
        m_bucket_worst_error[a] = 0;
    }
    for (std::size_t d = 0; d < m_bucket_digitals.size(); ++d) {
        digital_trace& tr = m_r.digitals[d];
        const digital_tick& v = m_bucket_digitals[d];
        tr.value.push_back(v.value);
        tr.level.push_back(v.level ? 1 : 0);
        tr.modelled.push_back(v.modelled ? 1 : 0);
        tr.mismatch.push_back(m_bucket_mismatch[d] ? 1 : 0);
        m_bucket_mismatch[d] = false;
    }
    m_in_bucket = 0;
    if (m_max_points > 0 && m_r.time.size() >= 2 * m_max_points) {
        halve();
    }
}

void trace_recorder::halve() {
    // Point j becomes the merge of 2j and 2j + 1: the later one's values, and what is carried
    // (limit hits, the worst tracking error, a mismatch) from both.
    const std::size_t n = m_r.time.size();
    const std::size_t kept = (n + 1) / 2;
    auto take_later = [n](auto& v) {
        for (std::size_t j = 0; 2 * j < n; ++j) {
            v[j] = v[std::min(2 * j + 1, n - 1)];
        }
    };
    auto take_either = [n](auto& v) {
        for (std::size_t j = 0; 2 * j < n; ++j) {
            v[j] = std::max(v[2 * j], v[std::min(2 * j + 1, n - 1)]);
        }
    };
    take_later(m_r.time);
    take_later(m_r.show_time);
    take_later(m_r.state);
    for (axis_trace& a : m_r.axes) {
        take_later(a.target);
        take_later(a.position);
        take_later(a.device);
        take_later(a.modelled);
        take_either(a.limit_hit);
        take_either(a.worst_error);
    }
    for (digital_trace& d : m_r.digitals) {
        take_later(d.value);
        take_later(d.level);
        take_later(d.modelled);
        take_either(d.mismatch);
    }
    auto shrink = [kept](auto& v) { v.resize(kept); };
    shrink(m_r.time);
    shrink(m_r.show_time);
    shrink(m_r.state);
    for (axis_trace& a : m_r.axes) {
        for (auto* v : {&a.target, &a.position, &a.device, &a.modelled, &a.worst_error}) {
            shrink(*v);
        }
        shrink(a.limit_hit);
    }
    for (digital_trace& d : m_r.digitals) {
        shrink(d.value);
        shrink(d.level);
        shrink(d.modelled);
        shrink(d.mismatch);
    }
    m_r.stride *= 2;
}

void trace_recorder::write_row(std::int64_t tick, double time_s, double show_time_s, player::player_state state) {
    if (m_csv == nullptr) {
        return;
    }
    char buf[256];
    const char* name = player::to_string(state);
    for (std::size_t a = 0; a < m_axes.size(); ++a) {
        const axis_tick& v = m_axes[a];
        std::snprintf(buf, sizeof buf, "%lld,%.6f,%.6f,%s,%s,%.9g,%.9g,%.9g,%.9g\n", static_cast<long long>(tick),
                      time_s, show_time_s, name, m_r.axes[a].name.c_str(), v.target + 0.0, v.position + 0.0,
                      v.device + 0.0, v.modelled + 0.0);
        *m_csv << buf;
    }
    for (std::size_t d = 0; d < m_digitals.size(); ++d) {
        const digital_tick& v = m_digitals[d];
        std::snprintf(buf, sizeof buf, "%lld,%.6f,%.6f,%s,%s,%.9g,%d,%d,%d\n", static_cast<long long>(tick), time_s,
                      show_time_s, name, m_r.digitals[d].name.c_str(), v.value + 0.0, v.level ? 1 : 0, v.level ? 1 : 0,
                      v.modelled ? 1 : 0);
        *m_csv << buf;
    }
}

} // namespace kr::sim
