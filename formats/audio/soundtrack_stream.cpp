#include "kr/formats/audio/soundtrack_stream.hpp"

#include <algorithm>
#include <cmath>

namespace kr::formats {

soundtrack_stream::soundtrack_stream(audio_file file, double offset_s, double from_s, double end_s, std::uint32_t loops)
    : m_file(std::move(file)), m_loops(loops) {
    const double rate = m_file.info().sample_rate;
    m_offset = std::llround(offset_s * rate);
    m_from = std::llround(from_s * rate);
    m_length = std::max<std::int64_t>(0, std::llround((end_s - from_s) * rate));
}

bool soundtrack_stream::fill(std::int64_t first, float* out, std::uint32_t count) noexcept {
    const auto ch = static_cast<std::size_t>(m_file.info().channels);
    const std::int64_t file_frames = m_file.info().frames;
    bool good = true;
    std::uint32_t done = 0;
    while (done < count) {
        const std::int64_t n = first + done;
        float* dst = out + static_cast<std::size_t>(done) * ch;
        const std::int64_t play = m_length > 0 ? n / m_length : 0;
        const bool over = m_length <= 0 || (m_loops != 0 && play >= static_cast<std::int64_t>(m_loops));
        // The run up to the end of this play, and the file frame it starts at.
        const std::int64_t in_play = m_length > 0 ? n % m_length : 0;
        std::int64_t run = over ? count - done : std::min<std::int64_t>(count - done, m_length - in_play);
        const std::int64_t f = m_from + in_play - m_offset;
        if (over || f >= file_frames || f + run <= 0) {
            std::fill(dst, dst + static_cast<std::size_t>(run) * ch, 0.0f); // no sound here
        } else if (f < 0) {
            run = -f; // silence up to the file's first frame
            std::fill(dst, dst + static_cast<std::size_t>(run) * ch, 0.0f);
        } else {
            run = std::min(run, file_frames - f);
            if (f != m_next_file_frame && !m_file.seek(f)) {
                good = false;
            }
            const std::int64_t got = m_file.read(dst, run);
            m_next_file_frame = f + std::max<std::int64_t>(got, 0);
            if (got < run) {
                std::fill(dst + static_cast<std::size_t>(std::max<std::int64_t>(got, 0)) * ch,
                          dst + static_cast<std::size_t>(run) * ch, 0.0f);
                good = false;
            }
        }
        done += static_cast<std::uint32_t>(run);
    }
    return good;
}

} // namespace kr::formats
