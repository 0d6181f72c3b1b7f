#include "kr/firmware/boards/linux/serve_sound.hpp"

#include <filesystem>

#include "kr/formats/audio/audio_file.hpp"
#include "kr/formats/audio/soundtrack_stream.hpp"

namespace kr::player {
namespace {

std::string format_text(sound_format f) {
    return std::to_string(f.sample_rate) + " Hz, " + std::to_string(f.channels) + " channel" +
           (f.channels == 1 ? "" : "s");
}

} // namespace

sound_check check_library_sound(const rig::show_library& library, std::optional<sound_format> card, bool card_allowed) {
    sound_check out;
    out.format = card;
    std::string set_by = "the serve's card";
    for (const auto& [name, show] : library.shows) {
        if (!show.audio) {
            continue;
        }
        const std::string file = (std::filesystem::path(library.folder) / (name + ".json")).string();
        auto problem = [&](const std::string& message) {
            out.problems.push_back({file, show.audio->where, "/audio/file", message});
        };
        if (!card_allowed) {
            problem("the show has audio, and this serve has no sound card (no show had audio when it started): "
                    "restart keyrig serve to play its sound, or give it --no-audio");
            continue;
        }
        const auto checked = formats::check_show_audio(*show.audio, file);
        if (const auto* d = std::get_if<formats::diagnostic>(&checked)) {
            out.problems.push_back(*d);
            continue;
        }
        const auto& info = std::get<formats::audio_info>(checked);
        const sound_format f{static_cast<std::uint32_t>(info.channels), static_cast<std::uint32_t>(info.sample_rate)};
        if (!out.format) {
            out.format = f;
            set_by = "show " + name;
        } else if (f.channels != out.format->channels || f.sample_rate != out.format->sample_rate) {
            problem("the audio \"" + show.audio->path + "\" is " + format_text(f) +
                    ", and the serve's one card plays " + format_text(*out.format) + " (" + set_by +
                    "): every soundtrack of a serve needs the same rate and channels");
        }
    }
    return out;
}

std::variant<std::unique_ptr<serve_sound>, std::string> serve_sound::open(const std::string& device,
                                                                          sound_format format) {
    auto sound = std::make_unique<serve_sound>(format);
    hal::alsa::alsa_options ao;
    ao.device = device;
    auto opened = hal::alsa::alsa_output::open(ao, sound->m_share);
    if (auto* why = std::get_if<std::string>(&opened)) {
        return *why;
    }
    sound->m_card = std::move(std::get<std::unique_ptr<hal::alsa::alsa_output>>(opened));
    sound->m_share.attach(*sound->m_card);
    return sound;
}

std::variant<std::unique_ptr<hal::audio_output>, std::string>
serve_sound::sound_for(const show::show_model& show, double from_s, std::uint32_t loops) {
    if (!show.audio) {
        return std::unique_ptr<hal::audio_output>{};
    }
    // Checked (decoded through) at start or reload: only opened here, so a cue is not kept waiting.
    auto opened = formats::audio_file::open(show.audio->path);
    if (auto* why = std::get_if<std::string>(&opened)) {
        return "cannot open the audio \"" + show.audio->path + "\": " + *why;
    }
    formats::audio_file& file = std::get<formats::audio_file>(opened);
    const sound_format f{static_cast<std::uint32_t>(file.info().channels),
                         static_cast<std::uint32_t>(file.info().sample_rate)};
    if (f.channels != m_share.channels() || f.sample_rate != m_share.sample_rate()) {
        return "the audio \"" + show.audio->path + "\" is now " + format_text(f) + ", and the card plays " +
               format_text(format()) + " (changed since it was checked: reload)";
    }
    const double end_s = core::seconds_from_micros(show::show_end(show));
    return m_share.output_for(
        std::make_unique<formats::soundtrack_stream>(std::move(file), show.audio->offset, from_s, end_s, loops));
}

} // namespace kr::player
