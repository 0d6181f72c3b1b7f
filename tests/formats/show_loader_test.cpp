// Show files: the examples load, and every kind of bad input is rejected with a positioned,
// specific message (one test per case). Nothing is returned for an invalid show.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "kr/formats/show/clip_builder.hpp"
#include "kr/formats/show/show_loader.hpp"

namespace {
using kr::show::load_show_file;
using kr::show::load_show_text;
using kr::show::show_load_result;

const std::string examples = KR_EXAMPLES_DIR;

show_load_result load(const std::string& text) { return load_show_text(text, "t.json"); }

// A valid show with one channel whose keys are `keys` (JSON), of `type`.
std::string show_with(const std::string& channel_fields, const std::string& keys) {
    return R"({"keyrig": 1, "channels": [{"name": "c", )" + channel_fields + R"(, "keys": )" + keys + "}]}";
}

// Asserts the show is rejected with a problem at `pointer` whose message contains `words`.
void expect_problem(const show_load_result& r, const std::string& pointer, const std::string& words) {
    ASSERT_FALSE(r.show.has_value()) << "the show was accepted";
    bool found = false;
    std::string all;
    for (const auto& p : r.problems) {
        all += p.to_string() + "\n";
        found = found || (p.pointer == pointer && p.message.find(words) != std::string::npos);
    }
    EXPECT_TRUE(found) << "no problem at " << pointer << " saying \"" << words << "\"; got:\n" << all;
}

TEST(ShowFiles, ExamplesLoadAndBuildForEveryNumberType) {
    for (const char* name : {"demo.json", "animatronic-head.json"}) {
        const show_load_result r = load_show_file(examples + "/" + name);
        ASSERT_TRUE(r.show.has_value()) << name << ": " << (r.problems.empty() ? "" : r.problems[0].to_string());
        EXPECT_EQ(kr::show::build_clip<double>(*r.show).tracks.size(), r.show->channels.size());
        EXPECT_EQ(kr::show::build_clip<float>(*r.show).tracks.size(), r.show->channels.size());
        EXPECT_EQ(kr::show::build_clip<kr::core::q16_16>(*r.show).tracks.size(), r.show->channels.size());
    }
}

TEST(ShowFiles, MalformedJsonGivesLineAndColumn) {
    const show_load_result r = load("{\n  \"keyrig\": 1,\n  \"channels\": [ }\n");
    ASSERT_EQ(r.problems.size(), 1u);
    EXPECT_EQ(r.problems[0].where.line, 3);
    EXPECT_EQ(r.problems[0].where.column, 17);
    EXPECT_NE(r.problems[0].message.find("invalid JSON"), std::string::npos);
    EXPECT_EQ(r.problems[0].to_string().rfind("t.json:3:17: /: invalid JSON", 0), 0u) << r.problems[0].to_string();
}

TEST(ShowFiles, PositionsPointAtTheValue) {
    const show_load_result r = load("{\"keyrig\": 1, \"channels\": [{\"name\": \"c\", \"type\": \"scalar\",\n"
                                    "  \"keys\": [{\"t\": 0, \"v\": 1},\n"
                                    "           {\"t\": \"soon\", \"v\": 2}]}]}");
    expect_problem(r, "/channels/0/keys/1/t", "must be a number, found a string");
    EXPECT_EQ(r.problems[0].where.line, 3);
    EXPECT_EQ(r.problems[0].where.column, 18);
}

TEST(ShowFiles, WrongTypes) {
    expect_problem(load(R"({"keyrig": 1, "channels": {}})"), "/channels", "must be an array");
    expect_problem(load(show_with(R"("type": "scalar")", R"([{"t": 0, "v": "high"}])")), "/channels/0/keys/0/v",
                   "must be a number, found a string");
    expect_problem(load(show_with(R"("type": "vec3")", R"([{"t": 0, "v": [1, 2]}])")), "/channels/0/keys/0/v",
                   "array of 3 numbers");
    expect_problem(load(R"([1, 2])"), "", "must be a JSON object");
}

TEST(ShowFiles, UnknownFieldSuggestsTheNearestName) {
    const show_load_result r = load(
        R"({"keyrig": 1, "channels": [{"name": "c", "type": "scalar", "intrep": "step", "keys": [{"t": 0, "v": 1}]}]})");
    expect_problem(r, "/channels/0/intrep", "unknown field \"intrep\" (did you mean \"interp\"?)");
    expect_problem(load(show_with(R"("type": "scalar")", R"([{"t": 0, "value": 1, "v": 1}])")),
                   "/channels/0/keys/0/value", "unknown field \"value\"");
}

TEST(ShowFiles, MissingTimeOrValue) {
    expect_problem(load(show_with(R"("type": "scalar")", R"([{"v": 1}])")), "/channels/0/keys/0", "missing \"t\"");
    expect_problem(load(show_with(R"("type": "scalar")", R"([{"t": 0}])")), "/channels/0/keys/0", "missing \"v\"");
    expect_problem(load(show_with(R"("type": "quat")", R"([{"t": 0}])")), "/channels/0/keys/0", "missing rotation");
}

TEST(ShowFiles, NonIncreasingTimes) {
    expect_problem(load(show_with(R"("type": "scalar")", R"([{"t": 1, "v": 1}, {"t": 0.5, "v": 2}])")),
                   "/channels/0/keys/1/t", "must increase strictly");
}

TEST(ShowFiles, DuplicateTimes) {
    expect_problem(load(show_with(R"("type": "scalar")", R"([{"t": 1, "v": 1}, {"t": 1, "v": 2}])")),
                   "/channels/0/keys/1/t", "repeats the previous key's 1");
    expect_problem(load(show_with(R"("type": "scalar")", R"([{"t": 1, "v": 1}, {"t": 1.0000001, "v": 2}])")),
                   "/channels/0/keys/1/t", "at least 1 µs apart");
}

TEST(ShowFiles, NanInfinityAndHugeNumbers) {
    // JSON has no NaN or Infinity: the parser rejects them with a position.
    const show_load_result nan = load(show_with(R"("type": "scalar")", R"([{"t": 0, "v": NaN}])"));
    ASSERT_FALSE(nan.show);
    EXPECT_NE(nan.problems[0].message.find("invalid JSON"), std::string::npos);
    EXPECT_FALSE(load(show_with(R"("type": "scalar")", R"([{"t": 0, "v": Infinity}])")).show);
    const show_load_result huge = load(show_with(R"("type": "scalar")", R"([{"t": 0, "v": 1e400}])"));
    expect_problem(huge, "/channels/0/keys/0/v", "too large");
    expect_problem(load(show_with(R"("type": "scalar")", R"([{"t": 0, "v": 1e9}])")), "/channels/0/keys/0/v",
                   "out of range [-30000, 30000]");
    expect_problem(load(show_with(R"("type": "scalar")", R"([{"t": 1e12, "v": 0}])")), "/channels/0/keys/0/t",
                   "out of range");
}

TEST(ShowFiles, EmptyChannelsAndKeys) {
    expect_problem(load(R"({"keyrig": 1, "channels": []})"), "/channels", "at least one channel");
    expect_problem(load(show_with(R"("type": "scalar")", "[]")), "/channels/0/keys", "at least one key");
}

TEST(ShowFiles, DuplicateChannelNames) {
    expect_problem(load(R"({"keyrig": 1, "channels": [{"name": "jaw", "type": "scalar", "keys": [{"t": 0, "v": 0}]},
                                                    {"name": "jaw", "type": "scalar", "keys": [{"t": 0, "v": 0}]}]})"),
                   "/channels/1/name", "duplicate channel name \"jaw\"");
}

TEST(ShowFiles, DuplicateMemberNames) {
    expect_problem(load(show_with(R"("type": "scalar")", R"([{"t": 0, "v": 1, "v": 2}])")), "/channels/0/keys/0/v",
                   "duplicate member name");
}

TEST(ShowFiles, ZeroNormQuaternion) {
    expect_problem(load(show_with(R"("type": "quat")", R"([{"t": 0, "q": [0, 0, 0, 0]}])")), "/channels/0/keys/0/q",
                   "zero norm");
    expect_problem(load(show_with(R"("type": "quat")", R"([{"t": 0, "axis_angle": {"axis": [0, 0, 0], "deg": 10}}])")),
                   "/channels/0/keys/0/axis_angle/axis", "must not be zero");
}

TEST(ShowFiles, UnknownInterpAndEaseNames) {
    expect_problem(load(show_with(R"("type": "scalar", "interp": "lienar")", R"([{"t": 0, "v": 1}])")),
                   "/channels/0/interp", "unknown interp for a scalar channel \"lienar\" (did you mean \"linear\"?)");
    expect_problem(
        load(show_with(R"("type": "scalar", "interp": "ease")", R"([{"t": 0, "v": 1, "ease": {"type": "bounse"}}])")),
        "/channels/0/keys/0/ease/type", "unknown ease type \"bounse\" (did you mean \"bounce\"?)");
    expect_problem(load(show_with(R"("type": "scalar", "interp": "ease")",
                                  R"([{"t": 0, "v": 1, "ease": {"type": "back", "mode": "inout"}}])")),
                   "/channels/0/keys/0/ease/mode", "unknown ease mode \"inout\"");
    expect_problem(load(show_with(R"("type": "quat", "interp": "linear")", R"([{"t": 0, "q": [1, 0, 0, 0]}])")),
                   "/channels/0/interp", "unknown interp for a quat channel");
    expect_problem(load(show_with(R"("type": "scalar", "interp": "ease")", R"([{"t": 0, "v": 1}, {"t": 1, "v": 2}])")),
                   "/channels/0/keys/0", "needs an \"ease\" object");
}

// Blender allows any overshoot and period and amplitudes many times the change; keyrig takes
// them (fixed point scales them, easing.hpp) within ±1e6, and a period no shorter than 2e-4.
TEST(ShowFiles, EaseParametersAsWideAsBlenders) {
    const auto wide = load(show_with(R"("type": "scalar", "interp": "ease")",
                                     R"([{"t": 0, "v": 0, "ease": {"type": "back", "back": 3.5}},
                                         {"t": 1, "v": 10, "ease": {"type": "back", "mode": "in", "back": -2}},
                                         {"t": 2, "v": 0, "ease": {"type": "elastic", "amplitude": 40, "period": -0.4,
                                                                   "style": "blender"}},
                                         {"t": 3, "v": 1, "ease": {"type": "elastic", "amplitude": 5, "period": 60}},
                                         {"t": 4, "v": 2, "interp": "step"}])"));
    EXPECT_TRUE(wide.show.has_value()) << (wide.problems.empty() ? "" : wide.problems[0].to_string());
    expect_problem(
        load(show_with(
            R"("type": "scalar", "interp": "ease")",
            R"([{"t": 0, "v": 0, "ease": {"type": "elastic", "period": -0.0001}}, {"t": 1, "v": 1, "interp": "step"}])")),
        "/channels/0/keys/0/ease/period", "\"period\" -1e-04 is too short: at least 0.0002 of the segment");
    expect_problem(
        load(show_with(
            R"("type": "scalar", "interp": "ease")",
            R"([{"t": 0, "v": 0, "ease": {"type": "back", "back": 2e6}}, {"t": 1, "v": 1, "interp": "step"}])")),
        "/channels/0/keys/0/ease/back", "\"back\" 2e+06 is out of range [-1000000, 1000000]");
    expect_problem(
        load(show_with(
            R"("type": "scalar", "interp": "ease")",
            R"([{"t": 0, "v": 0, "ease": {"type": "elastic", "amplitude": -1}}, {"t": 1, "v": 1, "interp": "step"}])")),
        "/channels/0/keys/0/ease/amplitude", "out of range");
    // A swing (Blender's amplitude in value units): Blender's elastic only, not with an amplitude.
    const auto swings =
        load(show_with(R"("type": "scalar", "interp": "ease")",
                       R"([{"t": 0, "v": 2, "ease": {"type": "elastic", "style": "blender", "swing": 3}},
                                           {"t": 1, "v": 2, "ease": {"type": "elastic", "style": "blender", "swing": 3}},
                                           {"t": 2, "v": 8, "interp": "step"}])"));
    ASSERT_TRUE(swings.show.has_value()) << (swings.problems.empty() ? "" : swings.problems[0].to_string());
    EXPECT_EQ(swings.show->channels[0].keys[0].ease.style, kr::core::elastic_style::blender_swing);
    EXPECT_EQ(swings.show->channels[0].keys[0].ease.amplitude, 3);
    EXPECT_EQ(swings.show->channels[0].keys[1].ease.style, kr::core::elastic_style::blender);
    EXPECT_EQ(swings.show->channels[0].keys[1].ease.amplitude, 0.5); // 3 over the change of 6
    // A change under a millionth of the swing (keys a float's rounding apart) counts as none.
    const auto nearly =
        load(show_with(R"("type": "scalar", "interp": "ease")",
                       R"([{"t": 0, "v": 2, "ease": {"type": "elastic", "style": "blender", "swing": 3}},
                                           {"t": 1, "v": 2.000001, "interp": "step"}])"));
    ASSERT_TRUE(nearly.show.has_value()) << (nearly.problems.empty() ? "" : nearly.problems[0].to_string());
    EXPECT_EQ(nearly.show->channels[0].keys[0].ease.style, kr::core::elastic_style::blender_swing);
    expect_problem(
        load(show_with(
            R"("type": "scalar", "interp": "ease")",
            R"([{"t": 0, "v": 0, "ease": {"type": "elastic", "swing": 3}}, {"t": 1, "v": 1, "interp": "step"}])")),
        "/channels/0/keys/0/ease/swing", "is for Blender's elastic");
    expect_problem(
        load(
            show_with(R"("type": "scalar", "interp": "ease")",
                      R"([{"t": 0, "v": 0, "ease": {"type": "elastic", "style": "blender", "swing": 3, "amplitude": 1}},
                           {"t": 1, "v": 1, "interp": "step"}])")),
        "/channels/0/keys/0/ease/swing", "not both");
}

TEST(ShowFiles, BezierHandlesOnAQuatChannel) {
    expect_problem(load(show_with(R"("type": "quat")", R"([{"t": 0, "q": [1, 0, 0, 0], "out": [0.2, 0]}])")),
                   "/channels/0/keys/0/out", "belong to scalar channels");
    expect_problem(load(show_with(R"("type": "quat", "interp": "bezier")", R"([{"t": 0, "q": [1, 0, 0, 0]}])")),
                   "/channels/0/interp", "unknown interp for a quat channel \"bezier\"");
}

TEST(ShowFiles, HandlesPointingTheWrongWay) {
    expect_problem(
        load(show_with(R"("type": "scalar", "interp": "bezier")", R"([{"t": 0, "v": 1, "out": [-0.2, 0]}])")),
        "/channels/0/keys/0/out/0", "dt must be ≥ 0");
    expect_problem(load(show_with(R"("type": "scalar", "interp": "bezier")", R"([{"t": 0, "v": 1, "in": [0.2, 0]}])")),
                   "/channels/0/keys/0/in/0", "dt must be ≤ 0");
}

TEST(ShowFiles, BezierNBeyondItsLimit) {
    std::string keys = "[";
    for (int i = 0; i < 65; ++i) {
        keys += (i ? ", " : "") + std::string("{\"t\": ") + std::to_string(i) + ", \"v\": 0}";
    }
    keys += "]";
    expect_problem(load(show_with(R"("type": "scalar", "interp": "bezier_n")", keys)), "/channels/0/keys",
                   "2 to 64 keys (its control points), found 65");
    expect_problem(load(show_with(R"("type": "scalar", "interp": "bezier_n")",
                                  R"([{"t": 0, "v": 1}, {"t": 1, "v": 1, "interp": "step"}])")),
                   "/channels/0/keys/1/interp", "take no interp");
}

TEST(ShowFiles, RotationForms) {
    expect_problem(load(show_with(R"("type": "quat")",
                                  R"([{"t": 0, "q": [1, 0, 0, 0], "euler": {"order": "XYZ", "deg": [0, 0, 0]}}])")),
                   "/channels/0/keys/0", "only one of");
    expect_problem(load(show_with(R"("type": "quat")", R"([{"t": 0, "euler": {"order": "XYW", "deg": [0, 0, 0]}}])")),
                   "/channels/0/keys/0/euler/order", "unknown Euler order");
    expect_problem(load(show_with(R"("type": "quat")",
                                  R"([{"t": 0, "euler": {"order": "XYZ", "deg": [0, 0, 0], "rad": [0, 0, 0]}}])")),
                   "/channels/0/keys/0/euler", "exactly one of \"deg\" and \"rad\"");
}

TEST(ShowFiles, VersionAndTopLevel) {
    expect_problem(load(R"({"keyrig": 2, "channels": []})"), "/keyrig", "must be 1");
    expect_problem(load(R"({"channels": [{"name": "c", "type": "scalar", "keys": [{"t": 0, "v": 0}]}]})"), "",
                   "missing \"keyrig\"");
}

TEST(ShowFiles, EveryProblemIsReportedNotJustTheFirst) {
    const show_load_result r =
        load(show_with(R"("type": "scalar")", R"([{"t": 0, "v": "a"}, {"t": -1, "v": 1}, {"t": 2, "vv": 1}])"));
    EXPECT_GE(r.problems.size(), 3u);
}

TEST(ShowFiles, CountsBeyondTheLimitsAreRefusedWhole) {
    std::string channels;
    for (std::size_t c = 0; c <= kr::show::max_channels; ++c) {
        channels += (c ? ", " : "") + std::string(R"({"name": "c)") + std::to_string(c) +
                    R"(", "type": "scalar", "keys": [{"t": 0, "v": 0}]})";
    }
    expect_problem(load(R"({"keyrig": 1, "channels": [)" + channels + "]}"), "/channels",
                   "at most 1024 channels, found 1025");
    std::string keys = "[";
    for (std::size_t k = 0; k <= kr::show::max_keys_per_channel; ++k) {
        keys += k ? ",0" : "0";
    }
    expect_problem(load(show_with(R"("type": "scalar")", keys + "]")), "/channels/0/keys",
                   "at most 1000000 keys, found 1000001");
}

// Positions are found after the checks, in one walk of the text for all of them: each of many
// problems still points at its own line and column (here one bad key per line).
TEST(ShowFiles, ManyProblemsEachAtItsOwnPlace) {
    std::string keys = "[";
    const int n = 20000;
    for (int k = 0; k < n; ++k) {
        keys += std::string(k ? ",\n" : "\n") + "  {\"t\": " + std::to_string(k) + R"(, "v": "x"})";
    }
    const show_load_result r = load(show_with(R"("type": "scalar")", keys + "]"));
    ASSERT_EQ(r.problems.size(), static_cast<std::size_t>(n));
    for (int k = 0; k < n; k += 997) {
        const auto& p = r.problems[static_cast<std::size_t>(k)];
        EXPECT_EQ(p.pointer, "/channels/0/keys/" + std::to_string(k) + "/v");
        EXPECT_EQ(p.where.line, k + 2) << p.to_string();
        EXPECT_EQ(p.where.column, 16 + static_cast<int>(std::to_string(k).size())) << p.to_string();
    }
    // An unknown field points at its name.
    const show_load_result u = load(show_with(R"("type": "scalar")", "[{\"t\": 0, \"v\": 1},\n {\"t\": 1, \"w\": 2}]"));
    expect_problem(u, "/channels/0/keys/1/w", "unknown field");
    for (const auto& p : u.problems) {
        if (p.pointer == "/channels/0/keys/1/w") {
            EXPECT_EQ(p.where.line, 2);
            EXPECT_EQ(p.where.column, 11) << p.to_string();
        }
    }
}

// ---- automatic (auto-clamped) Bézier handles -----------------------------------------------

kr::show::show_model load_ok(const std::string& text) {
    const show_load_result r = load(text);
    EXPECT_TRUE(r.show.has_value()) << (r.problems.empty() ? "" : r.problems[0].to_string());
    return r.show.value_or(kr::show::show_model{});
}

double sample(const kr::show::show_model& show, double seconds) {
    const auto clip = kr::show::build_clip<double>(show);
    kr::core::track_cursor c;
    return kr::core::sample_scalar_track<double>(clip.scalar_keys, clip.scalar_shapes, clip.tracks[0].channel_mode,
                                                 kr::core::micros_from_seconds(seconds), c);
}

// Past max_bezier_tables, Bézier segments have no inverse table and are solved the careful way:
// the same values as a segment with its table, to far below what a servo can resolve.
TEST(ShowFiles, BezierSegmentsPastTheTableBudgetSampleTheSame) {
    std::string keys = "[";
    const std::size_t n = kr::show::max_bezier_tables + 8;
    for (std::size_t k = 0; k <= n; ++k) {
        keys += std::string(k ? ", " : "") + R"({"t": )" + std::to_string(k) + R"(, "v": )" +
                std::to_string(k % 2 ? 10 : -10) + R"(, "in": [-0.3, 2], "out": [0.6, 4]})";
    }
    const kr::show::show_model show = load_ok(show_with(R"("type": "scalar", "interp": "bezier")", keys + "]"));
    const auto clip = kr::show::build_clip<double>(show);
    ASSERT_EQ(clip.bezier_tables.size(), kr::show::max_bezier_tables);
    EXPECT_NE(clip.scalar_shapes[0].bez.fast.inverse, nullptr);
    EXPECT_EQ(clip.scalar_shapes[n - 1].bez.fast.inverse, nullptr);
    // Segments k and k + 2 have the same shape: one with a table, one without (and the last one
    // with a table against the first without, across the budget's edge).
    for (const std::size_t k : {std::size_t{1}, kr::show::max_bezier_tables - 2, kr::show::max_bezier_tables - 1}) {
        const std::size_t j = k < 2 ? n - 1 : k + 2;
        ASSERT_EQ(k % 2, j % 2);
        ASSERT_NE(clip.scalar_shapes[k].bez.fast.inverse, nullptr);
        ASSERT_EQ(clip.scalar_shapes[j].bez.fast.inverse, nullptr);
        for (int i = 1; i < 100; ++i) {
            const double s = i / 100.0;
            EXPECT_NEAR(kr::core::sample_bezier(clip.scalar_shapes[k].bez, s),
                        kr::core::sample_bezier(clip.scalar_shapes[j].bez, s), 1e-9)
                << "segments " << k << " and " << j << " at " << s;
        }
    }
}

TEST(AutoHandles, MonotoneKeysNeverOvershoot) {
    const auto show = load_ok(show_with(
        R"("type": "scalar", "interp": "bezier")",
        R"([{"t": 0, "v": 0}, {"t": 1, "v": 10}, {"t": 1.5, "v": 30}, {"t": 3, "v": 31}, {"t": 3.2, "v": 80}])"));
    const auto& keys = show.channels[0].keys;
    for (std::size_t i = 0; i + 1 < keys.size(); ++i) {
        double previous = keys[i].v[0];
        for (int step = 0; step <= 100; ++step) {
            const double t = keys[i].t + (keys[i + 1].t - keys[i].t) * step / 100;
            const double v = sample(show, t);
            EXPECT_GE(v, keys[i].v[0] - 1e-9) << "at " << t;
            EXPECT_LE(v, keys[i + 1].v[0] + 1e-9) << "at " << t;
            EXPECT_GE(v, previous - 1e-9) << "monotone data, monotone curve, at " << t;
            previous = v;
        }
    }
}

TEST(AutoHandles, FlatAtExtremesAndAtTheEnds) {
    const auto show =
        load_ok(show_with(R"("type": "scalar", "interp": "bezier")",
                          R"([{"t": 0, "v": 5}, {"t": 1, "v": 20}, {"t": 2, "v": 0}, {"t": 4, "v": 0}])"));
    const auto& keys = show.channels[0].keys;
    for (const auto& k : keys) {
        if (&k == &keys[0] || &k == &keys[1] || &k == &keys.back()) {
            EXPECT_EQ(k.in[1], 0.0);
            EXPECT_EQ(k.out[1], 0.0);
        }
    }
    // The maximum at t = 1 is the key itself: no bump above 20 around it.
    for (double t = 0.9; t <= 1.1; t += 0.01) {
        EXPECT_LE(sample(show, t), 20.0 + 1e-9) << t;
    }
}

TEST(AutoHandles, SmoothThroughAKeyWithBlenderLengths) {
    const auto show = load_ok(show_with(R"("type": "scalar", "interp": "bezier")",
                                        R"([{"t": 0, "v": 0}, {"t": 1, "v": 10}, {"t": 3, "v": 30}])"));
    const auto& k = show.channels[0].keys[1];
    // Slope = mean of the neighbouring slopes (10/1 and 20/2) = 10; lengths = interval / 2.5614.
    EXPECT_NEAR(k.in[0], -1 / 2.5614, 1e-12);
    EXPECT_NEAR(k.out[0], 2 / 2.5614, 1e-12);
    EXPECT_NEAR(k.in[1], -10 / 2.5614, 1e-9);
    EXPECT_NEAR(k.out[1], 20 / 2.5614, 1e-9);
    // A handle that would pass its neighbour is clamped to it, and the other kept in line.
    const auto clamped = load_ok(show_with(R"("type": "scalar", "interp": "bezier")",
                                           R"([{"t": 0, "v": 0}, {"t": 1, "v": 10}, {"t": 1.1, "v": 10.5}])"));
    const auto& c = clamped.channels[0].keys[1];
    EXPECT_LE(10 + c.out[1], 10.5 + 1e-12);
    EXPECT_NEAR(c.in[1] / c.in[0], c.out[1] / c.out[0], 1e-9);
}

TEST(AutoHandles, GivenHandlesAreKept) {
    const auto show = load_ok(show_with(R"("type": "scalar", "interp": "bezier")",
                                        R"([{"t": 0, "v": 0, "out": [0.25, 7]}, {"t": 1, "v": 10}])"));
    EXPECT_EQ(show.channels[0].keys[0].out[0], 0.25);
    EXPECT_EQ(show.channels[0].keys[0].out[1], 7.0);
}

class ShowFilesOnDisk : public ::testing::Test {
protected:
    std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("keyrig-loader-test-" + std::to_string(::getpid()));
    void SetUp() override { std::filesystem::create_directories(dir); }
    void TearDown() override { std::filesystem::remove_all(dir); }
};

TEST_F(ShowFilesOnDisk, MissingFile) {
    const show_load_result r = load_show_file((dir / "nope.json").string());
    ASSERT_EQ(r.problems.size(), 1u);
    EXPECT_FALSE(r.problems[0].has_position);
    EXPECT_NE(r.problems[0].to_string().find("nope.json: cannot read the show: no such file"), std::string::npos);
}

TEST_F(ShowFilesOnDisk, DirectoryInsteadOfFile) {
    const show_load_result r = load_show_file(dir.string());
    ASSERT_EQ(r.problems.size(), 1u);
    EXPECT_NE(r.problems[0].message.find("is a directory"), std::string::npos);
}

TEST_F(ShowFilesOnDisk, FileOverTheSizeLimit) {
    const auto path = dir / "big.json";
    {
        std::ofstream out(path);
        out << "{\"keyrig\": 1, \"description\": \"";
        out << std::string(kr::show::max_show_file_bytes, 'x') << "\"}";
    }
    const show_load_result r = load_show_file(path.string());
    ASSERT_EQ(r.problems.size(), 1u);
    EXPECT_NE(r.problems[0].message.find("the limit is 16777216 bytes"), std::string::npos);
}

} // namespace

namespace {

// Linear extrapolation, by Blender's rule per end key, worked out by hand.
const char* extrapolated_show = R"({"keyrig": 1, "channels": [
  {"name": "lin", "type": "scalar", "interp": "linear", "extrapolate": "linear",
   "keys": [{"t": 1, "v": 0}, {"t": 2, "v": 10}, {"t": 3, "v": 4}]},
  {"name": "bez", "type": "scalar", "interp": "bezier", "extrapolate": "linear",
   "keys": [{"t": 1, "v": 5, "in": [-0.5, -2], "out": [0.3, 1]}, {"t": 2, "v": 8, "in": [-0.25, 0.5], "out": [0.4, 3]}]},
  {"name": "stp", "type": "scalar", "interp": "step", "extrapolate": "linear",
   "keys": [{"t": 1, "v": 7}, {"t": 2, "v": 9}]},
  {"name": "held", "type": "scalar", "interp": "linear",
   "keys": [{"t": 1, "v": 0}, {"t": 2, "v": 10}]}]})";

template <typename V>
std::vector<double> sample_all(const kr::show::show_model& show, double seconds) {
    const auto clip = kr::show::build_clip<V>(show);
    std::vector<kr::core::track_cursor> cursors(clip.tracks.size());
    std::vector<kr::core::channel_sample<V>> out(clip.tracks.size());
    kr::core::sample_clip(clip.view(), kr::core::micros_from_seconds(seconds), std::span(cursors), std::span(out));
    std::vector<double> values;
    for (const auto& s : out) {
        values.push_back(kr::core::to_double(s.scalar));
    }
    return values;
}

TEST(ShowExtrapolation, LinearFollowsEachEndKeysInterpolation) {
    const auto r = load(extrapolated_show);
    ASSERT_TRUE(r.show) << (r.problems.empty() ? "" : r.problems[0].to_string());
    // lin: slope 10/s before the first key, −6/s after the last. bez: along the first key's in
    // handle (−2 over −0.5 s: 4/s) and the last key's out handle (3 over 0.4 s: 7.5/s). stp:
    // holds. held (no "extrapolate"): holds.
    const std::vector<std::pair<double, std::vector<double>>> expected = {{0.0, {-10, 5 - 4, 7, 0}},
                                                                          {-2.5, {-35, 5 - 14, 7, 0}},
                                                                          {4.5, {4 - 9, 8 + 18.75, 9, 10}},
                                                                          {2.5, {7, 8 + 3.75, 9, 10}}};
    for (const auto& [t, values] : expected) {
        const auto d = sample_all<double>(*r.show, t);
        const auto f = sample_all<float>(*r.show, t);
        const auto q = sample_all<kr::core::q16_16>(*r.show, t);
        for (std::size_t c = 0; c < values.size(); ++c) {
            EXPECT_NEAR(d[c], values[c], 1e-9) << "double, channel " << c << " at " << t;
            EXPECT_NEAR(f[c], values[c], 1e-4) << "float, channel " << c << " at " << t;
            EXPECT_NEAR(q[c], values[c], 1e-3) << "Q16.16, channel " << c << " at " << t;
        }
    }
}

TEST(ShowExtrapolation, OnlyForScalarChannelsAndNamedValues) {
    expect_problem(load(R"({"keyrig": 1, "channels": [{"name": "c", "type": "vec3", "extrapolate": "linear",
                    "keys": [{"t": 0, "v": [0, 0, 0]}, {"t": 1, "v": [1, 1, 1]}]}]})"),
                   "/channels/0/extrapolate", "for scalar channels");
    expect_problem(load(R"({"keyrig": 1, "channels": [{"name": "c", "type": "scalar", "extrapolate": "cyclic",
                    "keys": [{"t": 0, "v": 0}, {"t": 1, "v": 1}]}]})"),
                   "/channels/0/extrapolate", "unknown extrapolation \"cyclic\"");
}

} // namespace

namespace {

// A quaternion from four component curves, normalised per sample (Blender's evaluation).
TEST(ShowComponents, AQuatChannelFromFourScalarCurvesIsTheirNormalisedValue) {
    const auto r = load(R"({"keyrig": 1, "channels": [
      {"name": "q.w", "type": "scalar", "keys": [{"t": 0, "v": 1}, {"t": 2, "v": 0}]},
      {"name": "q.x", "type": "scalar", "keys": [{"t": 0, "v": 0}, {"t": 2, "v": 1}]},
      {"name": "q.y", "type": "scalar", "keys": [{"t": 0, "v": 0}, {"t": 2, "v": 0}]},
      {"name": "q.z", "type": "scalar", "keys": [{"t": 0, "v": 0}, {"t": 2, "v": 0.5}]},
      {"name": "head", "type": "quat", "components": ["q.w", "q.x", "q.y", "q.z"]}]})");
    ASSERT_TRUE(r.show) << (r.problems.empty() ? "" : r.problems[0].to_string());
    // At 0.5 s the components are (0.75, 0.25, 0, 0.125): |q| = √0.640625.
    const double n = std::sqrt(0.75 * 0.75 + 0.25 * 0.25 + 0.125 * 0.125);
    const double expected[4] = {0.75 / n, 0.25 / n, 0, 0.125 / n};
    auto check = [&](auto tag, double tolerance) {
        using V = decltype(tag);
        const auto clip = kr::show::build_clip<V>(*r.show);
        std::vector<kr::core::track_cursor> cursors(clip.tracks.size());
        std::vector<kr::core::channel_sample<V>> out(clip.tracks.size());
        kr::core::sample_clip(clip.view(), 500000, std::span(cursors), std::span(out));
        const auto q = out[4].rot;
        EXPECT_NEAR(kr::core::to_double(q.w), expected[0], tolerance);
        EXPECT_NEAR(kr::core::to_double(q.x), expected[1], tolerance);
        EXPECT_NEAR(kr::core::to_double(q.y), expected[2], tolerance);
        EXPECT_NEAR(kr::core::to_double(q.z), expected[3], tolerance);
    };
    check(double{}, 1e-12);
    check(float{}, 1e-6);
    check(kr::core::q16_16{}, 1e-4);
}

TEST(ShowComponents, TheComponentsAreFourScalarChannelsInARowJustBefore) {
    const std::string w = R"({"name": "w", "type": "scalar", "keys": [{"t": 0, "v": 1}]},)";
    const std::string x = R"({"name": "x", "type": "scalar", "keys": [{"t": 0, "v": 0}]},)";
    const std::string y = R"({"name": "y", "type": "scalar", "keys": [{"t": 0, "v": 0}]},)";
    const std::string z = R"({"name": "z", "type": "scalar", "keys": [{"t": 0, "v": 0}]},)";
    auto show = [](const std::string& channels) { return R"({"keyrig": 1, "channels": [)" + channels + "]}"; };
    expect_problem(load(show(w + x + y + z + R"({"name": "q", "type": "quat", "components": ["w", "x", "z", "y"]})")),
                   "/channels/4/components/2", "not the channel after \"x\"");
    expect_problem(
        load(show(w + x + y + z + R"({"name": "q", "type": "quat", "components": ["w", "x", "y", "nope"]})")),
        "/channels/4/components/3", "no channel \"nope\" before this one");
    expect_problem(load(show(w + x + y + z + R"({"name": "q", "type": "vec3", "components": ["w", "x", "y", "z"]})")),
                   "/channels/4/type", "must have \"type\": \"quat\"");
    expect_problem(load(show(w + x + y + z + R"({"name": "q", "type": "quat", "components": ["w", "x", "y"]})")),
                   "/channels/4/components", "four scalar channels");
    expect_problem(
        load(show(w + x + y + z + R"({"name": "q", "type": "quat", "components": ["w", "x", "y", "z"], "keys": []})")),
        "/channels/4/keys", "unknown field");
}

} // namespace

namespace {

// Blender's elastic (checked against Blender itself in tests/sim/blender_roundtrip.py) gives
// the same curve in float and fixed point as in double.
TEST(ShowEasing, BlenderElasticAgreesAcrossNumberTypes) {
    const auto r = load(R"({"keyrig": 1, "channels": [{"name": "e", "type": "scalar", "interp": "ease", "keys": [
      {"t": 0, "v": 0, "ease": {"type": "elastic", "mode": "in", "amplitude": 0.08, "period": 0.3, "style": "blender"}},
      {"t": 0.5, "v": 10, "ease": {"type": "elastic", "mode": "out", "amplitude": 1.43, "period": 0.4, "style": "blender"}},
      {"t": 0.8, "v": -4, "ease": {"type": "elastic", "mode": "in_out", "amplitude": 1.5, "period": 0.15, "style": "blender"}},
      {"t": 1.4, "v": 6, "interp": "linear"}]}]})");
    ASSERT_TRUE(r.show) << (r.problems.empty() ? "" : r.problems[0].to_string());
    double swing = 0;
    for (int i = 0; i <= 1400; ++i) {
        const double t = i / 1000.0;
        const double d = sample_all<double>(*r.show, t)[0];
        swing = std::max(swing, std::abs(d));
        EXPECT_NEAR(sample_all<float>(*r.show, t)[0], d, 1e-4) << "float at " << t;
        EXPECT_NEAR(sample_all<kr::core::q16_16>(*r.show, t)[0], d, 2e-3) << "Q16.16 at " << t;
    }
    EXPECT_GT(swing, 10.0) << "it overshoots, as elastic does";
    expect_problem(load(R"({"keyrig": 1, "channels": [{"name": "e", "type": "scalar", "interp": "ease",
                       "keys": [{"t": 0, "v": 0, "ease": {"type": "sine", "style": "blender"}}, {"t": 1, "v": 1}]}]})"),
                   "/channels/0/keys/0/ease/style", "for elastic easing only");
}

} // namespace
