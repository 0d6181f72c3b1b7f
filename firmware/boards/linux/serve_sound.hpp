// keyrig serve's sound: one ALSA card for the whole serve, opened at start over a
// shared_sound_card, and each play of a show with audio given an output on it that plays that
// show's soundtrack (soundtrack_stream) — the play's show time follows it (audio_clock).
//
// The card is set up once, for one rate and channel count: those of the library's first show
// with audio (by name). Every soundtrack is checked at start and on reload — decoded through,
// as `keyrig play` does, and of the card's rate and channels — so a play never finds a bad
// file, and a show that the card cannot play is a problem at its /audio/file.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "kr/firmware/boards/linux/shared_sound_card.hpp"
#include "kr/formats/json/diagnostic.hpp"
#include "kr/formats/rig/show_library.hpp"
#include "kr/hal/alsa/alsa_output.hpp"

namespace kr::player {

/// What the card plays: every soundtrack of a serve has it.
struct sound_format {
    std::uint32_t channels = 0;
    std::uint32_t sample_rate = 0;
};

struct sound_check {
    std::optional<sound_format> format; ///< none: no show of the library has audio
    std::vector<formats::diagnostic> problems;
};

/// Checks every soundtrack of `library` (its shows' files are FOLDER/NAME.json): decoded
/// through, and all of one format — `card`'s when the serve's card is open (a reload), else
/// the first one's (at start). `card_allowed` false: the serve has no card and will not open
/// one (a reload after a start with no show with audio), so any show with audio is a problem.
[[nodiscard]] sound_check check_library_sound(const rig::show_library& library, std::optional<sound_format> card,
                                              bool card_allowed);

class serve_sound {
public:
    /// Opens ALSA's `device` for `format` (rate, channels, 16-bit); the reason in words when it
    /// cannot. Nothing plays until a play starts.
    static std::variant<std::unique_ptr<serve_sound>, std::string> open(const std::string& device, sound_format format);
    /// An output that plays `show`'s soundtrack from `from_s`, `loops` times (0: for ever), for
    /// serve_session_io::sound_for: null when the show has no audio; the reason when its file
    /// cannot be opened (or is no longer of the card's format).
    [[nodiscard]] std::variant<std::unique_ptr<hal::audio_output>, std::string>
    sound_for(const show::show_model& show, double from_s, std::uint32_t loops);

    [[nodiscard]] const hal::audio_output& card() const noexcept { return *m_card; }
    [[nodiscard]] const std::string& description() const noexcept { return m_card->description(); }
    [[nodiscard]] sound_format format() const noexcept { return {m_share.channels(), m_share.sample_rate()}; }
    [[nodiscard]] std::uint64_t silent_fills() const noexcept { return m_share.silent_fills(); }

    explicit serve_sound(sound_format format) noexcept : m_share(format.channels, format.sample_rate) {}

private:
    shared_sound_card m_share; // before m_card: the card's thread reads it until the card is closed
    std::unique_ptr<hal::alsa::alsa_output> m_card;
};

} // namespace kr::player
