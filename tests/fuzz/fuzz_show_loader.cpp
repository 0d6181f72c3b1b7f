// The show loader on arbitrary bytes. Properties: it never crashes, hangs or runs out of
// memory (libFuzzer's -rss_limit_mb and -timeout catch those); a refused show comes with at least
// one problem, each naming the file, a position inside the text and a message; an accepted show
// has no problem, builds into clips for every number type, and samples in double to finite
// values — at each scalar key's own time exactly that key's value, unit quaternions everywhere.
#include <cmath>
#include <span>
#include <vector>

#include "fuzz/fuzz_support.hpp"
#include "kr/core/number/fixed.hpp"
#include "kr/formats/show/clip_builder.hpp"
#include "kr/formats/show/show_loader.hpp"

namespace {

using namespace kr;

void check_problems(const std::vector<formats::diagnostic>& problems, std::string_view text) {
    KR_FUZZ_CHECK(!problems.empty());
    int lines = 1;
    for (char c : text) {
        lines += c == '\n' ? 1 : 0;
    }
    for (const auto& p : problems) {
        KR_FUZZ_CHECK(p.file == "fuzz.json");
        KR_FUZZ_CHECK(!p.message.empty());
        KR_FUZZ_CHECK(p.to_string().starts_with("fuzz.json:"));
        if (p.has_position) {
            KR_FUZZ_CHECK(p.where.line >= 1 && p.where.line <= lines);
            KR_FUZZ_CHECK(p.where.column >= 1);
        }
    }
}

template <typename V>
show::clip_storage<V> sample_everywhere(const show::show_model& s, std::span<const core::micros> times) {
    show::clip_storage<V> clip = show::build_clip<V>(s);
    const core::clip_view<V> view = clip.view();
    std::vector<core::track_cursor> cursors(clip.tracks.size());
    std::vector<core::channel_sample<V>> values(clip.tracks.size());
    for (core::micros t : times) {
        core::sample_clip(view, t, std::span(cursors), std::span(values));
        if constexpr (std::is_same_v<V, double>) {
            for (std::size_t c = 0; c < clip.tracks.size(); ++c) {
                const auto& v = values[c];
                switch (clip.tracks[c].type) {
                case core::channel_type::scalar: KR_FUZZ_CHECK(std::isfinite(v.scalar)); break;
                case core::channel_type::vec3:
                    KR_FUZZ_CHECK(std::isfinite(v.vec.x) && std::isfinite(v.vec.y) && std::isfinite(v.vec.z));
                    break;
                case core::channel_type::quat: {
                    const double n = v.rot.w * v.rot.w + v.rot.x * v.rot.x + v.rot.y * v.rot.y + v.rot.z * v.rot.z;
                    KR_FUZZ_CHECK(std::fabs(n - 1.0) < 1e-6);
                    break;
                }
                }
            }
        }
    }
    return clip;
}

/// At a scalar key's own time the channel is that key's value (docs/show-format.md), except in
/// a bezier_n channel, whose curve passes through its end keys only.
void keys_are_hit(const show::show_model& s, const show::clip_storage<double>& clip) {
    const core::clip_view<double> view = clip.view();
    std::vector<core::track_cursor> cursors(clip.tracks.size());
    std::vector<core::channel_sample<double>> values(clip.tracks.size());
    for (std::size_t c = 0; c < s.channels.size(); ++c) {
        const auto& ch = s.channels[c];
        if (ch.type != core::channel_type::scalar || ch.mode == core::interp::bezier_n) {
            continue;
        }
        for (const auto& k : ch.keys) {
            core::sample_clip(view, core::micros_from_seconds(k.t), std::span(cursors), std::span(values));
            KR_FUZZ_CHECK(std::fabs(values[c].scalar - k.v[0]) <= 1e-9 * (1.0 + std::fabs(k.v[0])));
        }
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    const show::show_load_result r = show::load_show_text(text, "fuzz.json");
    if (!r.show) {
        check_problems(r.problems, text);
        return 0;
    }
    KR_FUZZ_CHECK(r.problems.empty());
    // Times: every key, the midpoints between keys, and beyond both ends.
    std::vector<core::micros> times{-1'000'000, 0};
    for (const auto& ch : r.show->channels) {
        for (std::size_t i = 0; i < ch.keys.size() && times.size() < 512; ++i) {
            times.push_back(core::micros_from_seconds(ch.keys[i].t));
            if (i + 1 < ch.keys.size()) {
                times.push_back(core::micros_from_seconds((ch.keys[i].t + ch.keys[i + 1].t) / 2));
            }
        }
    }
    times.push_back(core::micros_from_seconds(show::max_time_seconds) + 1'000'000);
    const auto clip = sample_everywhere<double>(*r.show, times);
    (void)sample_everywhere<float>(*r.show, times);
    (void)sample_everywhere<core::q16_16>(*r.show, times);
    keys_are_hit(*r.show, clip);
    return 0;
}
