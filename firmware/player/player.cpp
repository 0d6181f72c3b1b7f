#include "kr/firmware/player/player.hpp"

#include <algorithm>

#include "kr/core/assert.hpp"
#include "kr/firmware/player/rig_tables_builder.hpp"
#include "kr/formats/show/clip_builder.hpp"

namespace kr::player {

/// `sinks` with one entry per device of `rig` (null where none was given).
template <typename T>
std::vector<output_sink*> one_per_device(std::vector<output_sink*> sinks, const rig_table_storage<T>& rig) {
    sinks.resize(rig.devices.size(), nullptr);
    return sinks;
}

/// Everything one player_core<T> works on, in one place that never moves (held by pointer).
template <typename T>
struct player_engine {
    show::clip_storage<T> clip;
    rig_table_storage<T> rig;
    std::vector<core::track_cursor> cursors;
    std::vector<core::channel_sample<T>> samples;
    std::vector<axis_state<T>> axes;
    std::vector<output_state<T>> outputs;
    std::vector<device_watch> devices;
    std::vector<core::lookahead_ring<T>> rings;
    std::vector<T> ring_storage;
    std::vector<output_sink*> sinks;
    player_core<T> core;

    player_engine(const show::show_model& show, const rig::rig_model& rig_model, std::vector<output_sink*> sinks_in,
                  triggers& inputs, const player_options& options, int rate_hz)
        : clip(show::build_clip<T>(show, {options.fits})), rig(build_rig_tables<T>(rig_model, clip.names, rate_hz)),
          cursors(clip.tracks.size()), samples(clip.tracks.size()), axes(rig.axes.size()), outputs(rig.outputs.size()),
          devices(rig.devices.size()), rings(rig.axes.size() + rig.outputs.size()),
          ring_storage(lookahead_slots(rig.view())), sinks(one_per_device(std::move(sinks_in), rig)),
          core(clip.view(), show::show_end(show), rig.view(),
               {cursors, samples, axes, outputs, devices, rings, ring_storage}, sinks, inputs, options) {
        for (const output_entry<T>& o : rig.outputs) {
            // check_rig_against_show reports a missing channel to the user; reaching here with
            // one is a caller's bug, a programming error.
            KR_ASSERT(o.track < clip.names.size());
        }
    }
};

namespace {

template <typename T>
double as_double(T v) noexcept {
    return core::to_double(v);
}

} // namespace

std::vector<unsigned> player::line_offsets(const rig::rig_model& rig, const std::string& device) {
    std::vector<unsigned> offsets;
    for (const rig::output_model& o : rig.outputs) {
        if (o.kind == rig::output_kind::line && o.device == device) {
            offsets.push_back(static_cast<unsigned>(o.line));
        }
    }
    return offsets;
}

player::player(const show::show_model& show, const rig::rig_model& rig, std::vector<output_sink*> sinks,
               triggers& inputs, const player_options& options, int rate_hz) {
    const int rate = rate_hz > 0 ? rate_hz : core::default_rate_hz;
    auto describe = [&](const auto& engine) {
        m_axis_names = engine->rig.axis_names;
        for (const auto& o : engine->rig.outputs) {
            m_axes_of.emplace_back(o.first_axis, o.axis_count);
        }
    };
    if (options.fixed_point) {
        auto e = std::make_unique<player_engine<core::q16_16>>(show, rig, std::move(sinks), inputs, options, rate);
        describe(e);
        m_engine = std::move(e);
    } else {
        auto e = std::make_unique<player_engine<double>>(show, rig, std::move(sinks), inputs, options, rate);
        describe(e);
        m_engine = std::move(e);
    }
    for (const rig::device_model& d : rig.devices) {
        m_device_names.push_back(d.name);
    }
}

player::~player() = default;

void player::tick(std::int64_t k, core::micros now) noexcept {
    std::visit(
        [&](auto& e) {
            auto& core = e->core;
            if (m_audio && core.state() == player_state::playing) {
                m_audio->on_tick(k - core.play_first_tick(), now); // this tick's show time, from the card
            }
            if (m_clock != nullptr && core.state() == player_state::playing) {
                m_clock->on_tick(k - core.play_first_tick(), now);
                if (m_clock->ended()) {
                    core.request_stop(); // the timecode stopped: so does the show (its stop ramp)
                }
            }
            if (m_aims && m_aims->take()) {
                using U = core::unit_t<std::decay_t<decltype(core.axis(0).target)>>;
                for (const live_aims::aim& a : m_aims->front().aims) {
                    if (a.aimed) {
                        core.aim(a.output,
                                 core::quat<U>{core::from_double<U>(a.w), core::from_double<U>(a.x),
                                               core::from_double<U>(a.y), core::from_double<U>(a.z)},
                                 a.until);
                    }
                }
            }
            core.tick(k, now);
            if (m_card != nullptr) {
                const bool playing = core.state() == player_state::playing;
                if (playing && !m_card_playing) { // a play begins next tick: so does its sound
                    m_audio->restart();
                    (void)m_card->start();
                } else if (!playing && m_card_playing) {
                    m_card->stop();
                }
                m_card_playing = playing;
            }
        },
        m_engine);
}

void player::follow_clock(outside_clock& clock) {
    m_clock = &clock;
    std::visit([&](auto& e) { e->core.set_timebase(&clock.timebase()); }, m_engine);
}

void player::follow_clock(std::unique_ptr<outside_clock> clock) {
    m_owned_clock = std::move(clock);
    follow_clock(*m_owned_clock);
}

void player::follow_audio(hal::audio_output& card, const audio_clock_options& options) {
    m_card = &card;
    m_audio = std::make_unique<audio_clock>(card, options);
    std::visit([&](auto& e) { e->core.set_timebase(m_audio.get()); }, m_engine);
}
void player::follow_audio(std::unique_ptr<hal::audio_output> card, const audio_clock_options& options) {
    m_owned_card = std::move(card);
    follow_audio(*m_owned_card, options);
}

void player::request_start() noexcept {
    std::visit([](auto& e) { e->core.request_start(); }, m_engine);
}
void player::park() noexcept {
    std::visit([](auto& e) { e->core.park(); }, m_engine);
}
void player::cue_at(std::int64_t k) noexcept {
    std::visit([k](auto& e) { e->core.cue_at(k); }, m_engine);
}
void player::request_stop() noexcept {
    std::visit([](auto& e) { e->core.request_stop(); }, m_engine);
}
player_state player::state() const noexcept {
    return std::visit([](const auto& e) { return e->core.state(); }, m_engine);
}
stop_reason player::reason() const noexcept {
    return std::visit([](const auto& e) { return e->core.reason(); }, m_engine);
}
bool player::finished() const noexcept {
    return std::visit([](const auto& e) { return e->core.finished(); }, m_engine);
}
void player::start_where(const player& previous) noexcept {
    std::visit(
        [&](auto& mine) {
            using T = std::decay_t<decltype(mine->core.axis(0).limiter.position())>;
            std::visit(
                [&](const auto& theirs) {
                    const std::size_t n = std::min(mine->axes.size(), theirs->axes.size());
                    for (std::size_t i = 0; i < n; ++i) {
                        const auto& a = theirs->core.axis(i);
                        if (a.known) { // an axis the previous player never drove stays as it was
                            mine->core.place_axis(i,
                                                  core::scalar_traits<T>::from_double(as_double(a.limiter.position())));
                        }
                    }
                },
                previous.m_engine);
        },
        m_engine);
}

double player::show_time() const noexcept {
    return std::visit([](const auto& e) { return core::seconds_from_micros(e->core.show_us()); }, m_engine);
}
core::micros player::play_time_us() const noexcept {
    return std::visit([](const auto& e) { return e->core.play_time_us(); }, m_engine);
}
std::int64_t player::play_first_tick() const noexcept {
    return std::visit([](const auto& e) { return e->core.play_first_tick(); }, m_engine);
}
std::uint32_t player::plays_completed() const noexcept {
    return std::visit([](const auto& e) { return e->core.plays_completed(); }, m_engine);
}
std::uint32_t player::lookahead_primes() const noexcept {
    return std::visit([](const auto& e) { return e->core.lookahead_primes(); }, m_engine);
}
bool player::estop_tripped() const noexcept {
    return std::visit([](const auto& e) { return e->core.estop_tripped(); }, m_engine);
}

hal::modbus::encoded_words player::words(std::size_t i) const noexcept {
    return std::visit([i](const auto& e) { return e->core.axis(i).written.words; }, m_engine);
}

axis_status player::axis(std::size_t i) const noexcept {
    return std::visit(
        [i](const auto& e) {
            const auto& a = e->core.axis(i);
            return axis_status{as_double(a.limiter.position()), as_double(a.limiter.velocity()), a.limiter.counters()};
        },
        m_engine);
}

axis_detail player::detail(std::size_t i) const noexcept {
    return std::visit(
        [i](const auto& e) {
            const auto& a = e->core.axis(i);
            const auto& entry = e->rig.axes[i];
            return axis_detail{as_double(a.target), as_double(a.limiter.position()),
                               hal::modbus::decode(a.written.words, entry.format, entry.order),
                               static_cast<std::size_t>(entry.output)};
        },
        m_engine);
}

digital_detail player::digital(std::size_t output) const noexcept {
    return std::visit(
        [output](const auto& e) {
            const auto& o = e->core.output(output);
            return digital_detail{as_double(o.value), o.level};
        },
        m_engine);
}

device_status player::device(std::size_t i) const noexcept {
    return std::visit(
        [i](const auto& e) {
            device_status d;
            if (i < e->sinks.size() && e->sinks[i] != nullptr) {
                d.frames = e->sinks[i]->counters();
            }
            if (i < e->devices.size()) {
                d.lost = e->devices[i].lost;
                d.losses = e->devices[i].losses;
            }
            return d;
        },
        m_engine);
}

void player::release_devices() noexcept {
    std::visit([](auto& e) { e->core.release_devices(); }, m_engine);
}

} // namespace kr::player
