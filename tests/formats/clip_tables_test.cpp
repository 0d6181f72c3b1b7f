// `keyrig compile` output (built from examples/animatronic-head.json by CMake) samples bit for
// bit like the clip the loader builds for the fixed-point core.
#include <gtest/gtest.h>

#include <vector>

#include "animatronic_head_clip.hpp"
#include "kr/formats/show/clip_builder.hpp"
#include "kr/formats/show/show_loader.hpp"

namespace {
using kr::core::q16_16;

TEST(CompiledClip, SamplesExactlyLikeTheLoadedShow) {
    const auto show = kr::show::load_show_file(std::string(KR_EXAMPLES_DIR) + "/animatronic-head.json");
    ASSERT_TRUE(show.show);
    const auto loaded = kr::show::build_clip<q16_16>(*show.show);
    const auto compiled = animatronic_head::view();
    ASSERT_EQ(compiled.tracks.size(), loaded.tracks.size());
    std::vector<kr::core::track_cursor> c1(loaded.tracks.size()), c2(loaded.tracks.size());
    std::vector<kr::core::channel_sample<q16_16>> s1(loaded.tracks.size()), s2(loaded.tracks.size());
    int compared = 0;
    for (kr::core::micros t = -100000; t <= 6500000; t += 5000) {
        kr::core::sample_clip(loaded.view(), t, std::span(c1), std::span(s1));
        kr::core::sample_clip(compiled, t, std::span(c2), std::span(s2));
        for (std::size_t c = 0; c < s1.size(); ++c) {
            ASSERT_EQ(s1[c].scalar.raw(), s2[c].scalar.raw()) << "channel " << c << " at " << t;
            ASSERT_EQ(s1[c].vec, s2[c].vec) << "channel " << c << " at " << t;
            ASSERT_EQ(s1[c].rot, s2[c].rot) << "channel " << c << " at " << t;
            ++compared;
        }
    }
    EXPECT_GT(compared, 6000);
    EXPECT_STREQ(animatronic_head::channel_names[3], "neck");
}

} // namespace
