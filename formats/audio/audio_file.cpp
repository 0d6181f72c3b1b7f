#include "kr/formats/audio/audio_file.hpp"

#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace kr::formats {

struct audio_file::handle {
    SNDFILE* file = nullptr;
    ~handle() {
        if (file != nullptr) {
            sf_close(file);
        }
    }
};

namespace {

std::string format_name(int format) {
    SF_FORMAT_INFO major{};
    major.format = format & SF_FORMAT_TYPEMASK;
    SF_FORMAT_INFO minor{};
    minor.format = format & SF_FORMAT_SUBMASK;
    std::string name = sf_command(nullptr, SFC_GET_FORMAT_INFO, &major, sizeof major) == 0 && major.name != nullptr
                           ? major.name
                           : "audio";
    if (sf_command(nullptr, SFC_GET_FORMAT_INFO, &minor, sizeof minor) == 0 && minor.name != nullptr) {
        name += std::string(", ") + minor.name;
    }
    return name;
}

} // namespace

audio_file::audio_file(std::unique_ptr<handle> h, audio_info info) noexcept
    : m_handle(std::move(h)), m_info(std::move(info)) {}
audio_file::audio_file(audio_file&&) noexcept = default;
audio_file& audio_file::operator=(audio_file&&) noexcept = default;
audio_file::~audio_file() = default;

std::variant<audio_file, std::string> audio_file::open(const std::string& path) {
    SF_INFO sf{};
    auto h = std::make_unique<handle>();
    h->file = sf_open(path.c_str(), SFM_READ, &sf);
    if (h->file == nullptr) {
        return std::string(sf_strerror(nullptr));
    }
    if (sf.samplerate <= 0 || sf.channels <= 0) {
        return std::string("no sample rate or no channels");
    }
    audio_info info;
    info.frames = sf.frames;
    info.sample_rate = sf.samplerate;
    info.channels = sf.channels;
    info.format = format_name(sf.format);
    return audio_file(std::move(h), std::move(info));
}

std::int64_t audio_file::read(float* out, std::int64_t frames) noexcept {
    return sf_readf_float(m_handle->file, out, frames);
}

bool audio_file::seek(std::int64_t frame) noexcept { return sf_seek(m_handle->file, frame, SEEK_SET) == frame; }

std::string audio_file::error() const {
    return sf_error(m_handle->file) == SF_ERR_NO_ERROR ? std::string() : std::string(sf_strerror(m_handle->file));
}

std::vector<float> peak_envelope(audio_file& file, double step_s) {
    const audio_info& info = file.info();
    const auto step = std::max<std::int64_t>(1, static_cast<std::int64_t>(step_s * info.sample_rate + 0.5));
    const auto channels = static_cast<std::size_t>(info.channels);
    std::vector<float> block(static_cast<std::size_t>(step) * channels);
    std::vector<float> peaks;
    if (!file.seek(0)) {
        return peaks;
    }
    while (true) {
        const std::int64_t n = file.read(block.data(), step);
        if (n <= 0) {
            break;
        }
        float peak = 0;
        for (std::size_t i = 0; i < static_cast<std::size_t>(n) * channels; ++i) {
            peak = std::max(peak, std::abs(block[i]));
        }
        peaks.push_back(std::min(peak, 1.0f));
    }
    return peaks;
}

std::variant<audio_info, diagnostic> check_show_audio(const show::audio_model& audio, const std::string& show_file) {
    auto problem = [&](const std::string& message) {
        return diagnostic{show_file, audio.where, "/audio/file", message};
    };
    auto opened = audio_file::open(audio.path);
    if (auto* why = std::get_if<std::string>(&opened)) {
        return problem("cannot open the audio \"" + audio.path + "\": " + *why);
    }
    audio_file& file = std::get<audio_file>(opened);
    const audio_info info = file.info();
    // Decode it through: a file whose header is fine can still be cut short or corrupt.
    std::vector<float> block(static_cast<std::size_t>(4096 * info.channels));
    std::int64_t decoded = 0;
    while (true) {
        const std::int64_t n = file.read(block.data(), 4096);
        if (n <= 0) {
            break;
        }
        decoded += n;
    }
    if (const std::string e = file.error(); !e.empty()) {
        return problem("the audio \"" + audio.path + "\" cannot be decoded after " + std::to_string(decoded) +
                       " frames: " + e);
    }
    if (info.frames > 0 && decoded < info.frames) {
        return problem("the audio \"" + audio.path + "\" ends after " + std::to_string(decoded) + " of its " +
                       std::to_string(info.frames) + " frames (cut short?)");
    }
    if (decoded == 0) {
        return problem("the audio \"" + audio.path + "\" has no samples");
    }
    audio_info out = info;
    out.frames = decoded;
    return out;
}

std::variant<audio_file, diagnostic> open_show_audio(const show::audio_model& audio, const std::string& show_file) {
    const auto checked = check_show_audio(audio, show_file);
    if (const auto* d = std::get_if<diagnostic>(&checked)) {
        return *d;
    }
    auto opened = audio_file::open(audio.path);
    if (auto* why = std::get_if<std::string>(&opened)) { // it went away since the check
        return diagnostic{show_file, audio.where, "/audio/file",
                          "cannot open the audio \"" + audio.path + "\": " + *why};
    }
    return std::move(std::get<audio_file>(opened));
}

} // namespace kr::formats
