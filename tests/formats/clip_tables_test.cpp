// `keyrig compile` output (built from examples/animatronic-head.json and
// tests/formats/shows/wide_eases.json by CMake) samples bit for bit like the clip the loader
// builds for the fixed-point core.
#include <gtest/gtest.h>

#include <vector>

#include "animatronic_head_clip.hpp"
#include "animatronic_head_exact_clip.hpp"
#include "kr/formats/show/clip_builder.hpp"
#include "kr/formats/show/show_loader.hpp"
#include "wide_eases_clip.hpp"

namespace {
using kr::core::q16_16;

// Samples both clips every 5 ms from before the start to `end` and compares them raw; returns
// how many samples it compared.
int compare_compiled(const kr::core::clip_view<q16_16>& compiled, const kr::show::show_model& show,
                     kr::core::micros end, const kr::show::clip_options& options = {}) {
    const auto loaded = kr::show::build_clip<q16_16>(show, options);
    EXPECT_EQ(compiled.tracks.size(), loaded.tracks.size());
    std::vector<kr::core::track_cursor> c1(loaded.tracks.size()), c2(loaded.tracks.size());
    std::vector<kr::core::channel_sample<q16_16>> s1(loaded.tracks.size()), s2(loaded.tracks.size());
    int compared = 0;
    for (kr::core::micros t = -100000; t <= end; t += 5000) {
        kr::core::sample_clip(loaded.view(), t, std::span(c1), std::span(s1));
        kr::core::sample_clip(compiled, t, std::span(c2), std::span(s2));
        for (std::size_t c = 0; c < s1.size(); ++c) {
            EXPECT_EQ(s1[c].scalar.raw(), s2[c].scalar.raw()) << "channel " << c << " at " << t;
            EXPECT_EQ(s1[c].vec, s2[c].vec) << "channel " << c << " at " << t;
            EXPECT_EQ(s1[c].rot, s2[c].rot) << "channel " << c << " at " << t;
            if (s1[c].scalar != s2[c].scalar || !(s1[c].vec == s2[c].vec) || !(s1[c].rot == s2[c].rot)) {
                return compared; // the first difference is enough to read
            }
            ++compared;
        }
    }
    return compared;
}

TEST(CompiledClip, SamplesExactlyLikeTheLoadedShow) {
    const auto show = kr::show::load_show_file(std::string(KR_EXAMPLES_DIR) + "/animatronic-head.json");
    ASSERT_TRUE(show.show);
    EXPECT_GT(compare_compiled(animatronic_head::view(), *show.show, 6500000), 6000);
    EXPECT_STREQ(animatronic_head::channel_names[3], "neck");
}

// Scaled eases (back and amplitude ÷ 2^k, periods ÷ 2^m) and Blender's swing survive the tables.
TEST(CompiledClip, WideEasesSampleExactlyLikeTheLoadedShow) {
    const auto show = kr::show::load_show_file(std::string(KR_TEST_SHOWS_DIR) + "/wide_eases.json");
    ASSERT_TRUE(show.show);
    EXPECT_GT(compare_compiled(wide_eases::view(), *show.show, 3600000), 2000);
}

// How many segments of a clip sample through a fit: scalar keys marked fitted, vec3 and
// rotation keys with one.
std::size_t fitted_segments(const kr::core::clip_view<q16_16>& clip) {
    std::size_t n = 0;
    for (const auto& k : clip.scalar_keys) {
        n += k.slope_shift == kr::core::fixed_fitted ? 1 : 0;
    }
    for (const auto& k : clip.vec3_keys) {
        n += k.fit.fit != nullptr ? 1 : 0;
    }
    for (const auto& k : clip.quat_keys) {
        n += k.fit != nullptr ? 1 : 0;
    }
    return n;
}

// `keyrig compile --no-fits`: the same show with no fit in its tables, sampling exactly what
// the loader's clip without fits (`keyrig sample --no-fits`) does.
TEST(CompiledClip, WithoutFitsSamplesExactlyLikeTheLoadedShowWithoutFits) {
    const auto show = kr::show::load_show_file(std::string(KR_EXAMPLES_DIR) + "/animatronic-head.json");
    ASSERT_TRUE(show.show);
    EXPECT_GT(compare_compiled(animatronic_head_exact::view(), *show.show, 6500000, {false}), 6000);
    EXPECT_EQ(fitted_segments(animatronic_head_exact::view()), 0u);
    EXPECT_GT(fitted_segments(animatronic_head::view()), 10u) << "the example show's tables have fits to leave out";
}

} // namespace
