// Every show the loader accepts samples in fixed point (Q16.16 values) as in double, to the
// stated tolerance; the ones it refuses are refused at the key that takes a curve out of range.
//
// The sweep: for every interpolation and every ease (with its extreme parameters), on scalar
// and vec3 channels, random shows whose keys lie near the ±30000 bound, with handles and key
// spacing from 1 ms to 5 s. Each accepted show is sampled densely over its whole length in
// double and in fixed point and the two compared; a wrap or a saturation in fixed point is tens
// of thousands off, rounding is thousandths.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "kr/core/number/fixed.hpp"
#include "kr/core/tracks/clip.hpp"
#include "kr/formats/show/clip_builder.hpp"
#include "kr/formats/show/show_loader.hpp"
#include "kr/formats/show/value_range.hpp"
#include "support/test_rng.hpp"

namespace {

using kr::core::micros;
using kr::core::q16_16;
using nlohmann::json;

// Fixed point against double, per sample: 0.001 plus 3e-5 of the largest change between two
// neighbouring keys of the channel (0.004 for a servo's 0…90°, 1.8 for a change of 60000), or
// 1e-4 of it on a channel with an elastic ease. Q16.16's step is 1.5e-5 of a unit; curve
// parameters are Q3.29 (2^-29 of a segment, times the change); Bézier's u is solved to Q3.29's
// tolerance; the eases' own functions are good to a few 1e-6 of the change, except elastic,
// whose sine turns through up to 2π/period and swings up to 3 changes wide: with amplitude 3
// and period 0.01 it is good to 5e-5 of the change. A wrap or a saturation is thousands off.
constexpr double absolute_tolerance = 1e-3;
constexpr double relative_tolerance = 3e-5;
constexpr double elastic_relative_tolerance = 1e-4;

kr::show::show_load_result load(const json& show) { return kr::show::load_show_text(show.dump(), "show.json"); }

std::string problems_of(const kr::show::show_load_result& r) {
    std::string s;
    for (const auto& p : r.problems) {
        s += p.pointer + ": " + p.message + "\n";
    }
    return s;
}

struct comparison {
    double worst = 0;       ///< |fixed − double| / allowed, the largest over the samples (≤ 1 passes)
    double worst_error = 0; ///< |fixed − double| there
    double worst_at = 0;    ///< where (seconds)
    double largest = 0;     ///< the largest |double| sampled (how near the bound the show went)
    std::string channel;
};

// Samples the show at `per_segment` points per key interval of every channel, and at 0 and the end.
comparison compare_fixed_with_double(const kr::show::show_model& show, int per_segment = 97) {
    const auto d = kr::show::build_clip<double>(show);
    const auto f = kr::show::build_clip<q16_16>(show);
    const auto dv = d.view();
    const auto fv = f.view();
    std::vector<micros> times{0, kr::show::show_end(show)};
    for (const auto& ch : show.channels) {
        for (std::size_t k = 0; k + 1 < ch.keys.size(); ++k) {
            const micros a = kr::core::micros_from_seconds(ch.keys[k].t);
            const micros b = kr::core::micros_from_seconds(ch.keys[k + 1].t);
            for (int s = 0; s <= per_segment; ++s) {
                times.push_back(a + (b - a) * s / per_segment);
            }
        }
    }
    std::sort(times.begin(), times.end());
    std::vector<kr::core::track_cursor> cd(d.tracks.size()), cf(f.tracks.size());
    std::vector<kr::core::channel_sample<double>> sd(d.tracks.size());
    std::vector<kr::core::channel_sample<q16_16>> sf(f.tracks.size());
    // What each channel may differ by.
    std::vector<double> allowed;
    for (const auto& ch : show.channels) {
        double change = 0;
        bool elastic = false;
        for (std::size_t k = 0; k + 1 < ch.keys.size(); ++k) {
            elastic = elastic || (ch.keys[k].mode == kr::core::interp::ease &&
                                  ch.keys[k].ease.type == kr::core::ease_type::elastic);
            // An overshooting ease reaches its change times its largest progress: back's dip is
            // 1.525·4/27 of its overshoot at most, elastic's swing its amplitude.
            double reach = 1;
            if (ch.keys[k].mode == kr::core::interp::ease) {
                const auto& e = ch.keys[k].ease;
                reach = std::max({1.0, e.type == kr::core::ease_type::back ? std::abs(e.back) * 1.525 * 4 / 27 : 0.0,
                                  e.type == kr::core::ease_type::elastic ? e.amplitude : 0.0});
            }
            for (std::size_t j = 0; j < 3; ++j) {
                change = std::max(change, reach * std::abs(ch.keys[k + 1].v[j] - ch.keys[k].v[j]));
            }
            if (ch.keys[k].mode == kr::core::interp::ease &&
                ch.keys[k].ease.style == kr::core::elastic_style::blender_swing) {
                change = std::max(change, ch.keys[k].ease.amplitude); // a swing about a held key, in value units
            }
        }
        allowed.push_back(absolute_tolerance + (elastic ? elastic_relative_tolerance : relative_tolerance) * change);
    }
    comparison c;
    for (const micros t : times) {
        kr::core::sample_clip<double>(dv, t, cd, sd);
        kr::core::sample_clip<q16_16>(fv, t, cf, sf);
        for (std::size_t i = 0; i < show.channels.size(); ++i) {
            const auto type = show.channels[i].type;
            if (type == kr::core::channel_type::quat) {
                continue;
            }
            const std::array<double, 3> want = type == kr::core::channel_type::scalar
                                                   ? std::array<double, 3>{sd[i].scalar, 0, 0}
                                                   : std::array<double, 3>{sd[i].vec.x, sd[i].vec.y, sd[i].vec.z};
            const std::array<double, 3> got =
                type == kr::core::channel_type::scalar
                    ? std::array<double, 3>{sf[i].scalar.to_double(), 0, 0}
                    : std::array<double, 3>{sf[i].vec.x.to_double(), sf[i].vec.y.to_double(), sf[i].vec.z.to_double()};
            for (int k = 0; k < 3; ++k) {
                const double err = std::abs(got[k] - want[k]);
                c.largest = std::max(c.largest, std::abs(want[k]));
                if (!(err / allowed[i] <= c.worst)) {
                    c.worst = err / allowed[i];
                    c.worst_error = err;
                    c.worst_at = static_cast<double>(t) / 1e6;
                    c.channel = show.channels[i].name;
                }
            }
        }
    }
    return c;
}

double near_bound(kr::test::test_rng& r) {
    // Half the keys at the bound's edge (where differences reach 60000), half anywhere.
    const double v = r.below(2) == 0 ? r.uniform(27000, 30000) : r.uniform(0, 30000);
    return r.below(2) == 0 ? -v : v;
}

// The next key's value: at the edges, or a walk from the previous one (shows with room for
// curves that leave their keys, so that the sweep has accepted ones of every kind).
double next_value(kr::test::test_rng& r, double walk, double previous) {
    return walk > 0 ? std::clamp(previous + r.uniform(-walk, walk), -30000.0, 30000.0) : near_bound(r);
}

json random_ease(kr::test::test_rng& r, bool vec3) {
    static const char* types[] = {"sine", "quad", "cubic", "quart",  "quint",
                                  "expo", "circ", "back",  "bounce", "elastic"};
    static const char* modes[] = {"in", "out", "in_out"};
    json e = {{"type", types[r.below(10)]}, {"mode", modes[r.below(3)]}};
    // One in four beyond ±3, where fixed point scales the ease (easing.hpp): overshoots of either
    // sign, amplitudes many times the change, periods long, short or negative.
    const bool wide = r.below(4) == 0;
    if (e["type"] == "back") {
        e["back"] = wide ? r.uniform(-40, 40) : r.below(2) == 0 ? 3.0 : r.uniform(0, 3);
    }
    if (e["type"] == "elastic") {
        e["amplitude"] = wide ? r.uniform(3, 40) : r.below(2) == 0 ? 3.0 : r.uniform(0, 3);
        const double period = wide ? (r.below(2) == 0 ? r.uniform(3, 60) : r.uniform(2e-4, 0.01))
                                   : (r.below(3) == 0 ? 0.01 : r.uniform(0.01, 3));
        e["period"] = r.below(wide ? 2 : 4) == 0 ? -period : period;
        e["style"] = vec3 || r.below(2) == 0 ? "penner" : "blender"; // Blender's is scalar only
        if (e["style"] == "blender" && r.below(3) == 0) {            // Blender's amplitude in value units
            e.erase("amplitude");
            e["swing"] = r.uniform(0, 4000);
        }
    }
    return e;
}

struct random_show {
    json show;
    bool extrapolates = false;
};

random_show random_channel(kr::test::test_rng& r, const std::string& interp, bool vec3, int keys) {
    json ch = {{"name", "c"}, {"type", vec3 ? "vec3" : "scalar"}, {"interp", interp}, {"keys", json::array()}};
    const bool extrapolates = !vec3 && interp != "bezier_n" && r.below(4) == 0;
    if (extrapolates) {
        ch["extrapolate"] = "linear";
    }
    const double walk = r.below(2) == 0 ? r.uniform(1000, 20000) : 0; // the walk's largest step, or 0
    const bool uneven = r.below(4) == 0; // spacing from 1 ms to 5 s (Catmull-Rom's hard case)
    double t = r.below(3) == 0 ? r.uniform(0, 2) : 0;
    std::array<double, 3> v{near_bound(r), near_bound(r), near_bound(r)};
    for (int k = 0; k < keys; ++k) {
        json key = {{"t", t}};
        if (vec3) {
            key["v"] = v;
        } else {
            key["v"] = v[0];
        }
        if (interp == "ease") {
            key["ease"] = random_ease(r, vec3);
        }
        if (interp == "bezier" && r.below(3) != 0) {
            key["out"] = {r.uniform(0, 2), r.uniform(-8000, 8000)};
            key["in"] = {-r.uniform(0, 2), r.uniform(-8000, 8000)};
        }
        ch["keys"].push_back(key);
        const bool hold = interp == "ease" && r.below(6) == 0; // equal keys: a swing's segment
        for (double& x : v) {
            x = hold ? x : next_value(r, walk, x);
        }
        t += uneven ? (r.below(2) == 0 ? r.uniform(0.001, 0.02) : r.uniform(0.02, 5)) : r.uniform(0.3, 3);
    }
    return {{{"keyrig", 1}, {"channels", json::array({ch})}}, extrapolates};
}

struct sweep_result {
    int accepted = 0, refused = 0, refused_without_extrapolation = 0;
    double worst = 0, largest = 0;
};

sweep_result sweep(const std::string& interp, bool vec3, int cases, std::uint64_t seed) {
    kr::test::test_rng r(seed);
    sweep_result out;
    for (int n = 0; n < cases; ++n) {
        const int keys = interp == "bezier_n" ? 2 + r.below(8) : 2 + r.below(6);
        const random_show made = random_channel(r, interp, vec3, keys);
        const auto loaded = load(made.show);
        if (!loaded.show) {
            ++out.refused;
            out.refused_without_extrapolation += made.extrapolates ? 0 : 1;
            // A refusal names a key and says why.
            EXPECT_NE(loaded.problems.front().pointer.find("/keys/"), std::string::npos) << problems_of(loaded);
            EXPECT_NE(loaded.problems.front().message.find("beyond ±32767"), std::string::npos)
                << problems_of(loaded) << made.show.dump();
            continue;
        }
        ++out.accepted;
        const comparison c = compare_fixed_with_double(*loaded.show);
        out.worst = std::max(out.worst, c.worst);
        out.largest = std::max(out.largest, c.largest);
        EXPECT_LE(c.worst, 1.0) << interp << (vec3 ? " vec3" : " scalar") << " case " << n << ": fixed is "
                                << c.worst_error << " from double at " << c.worst_at << " s\n"
                                << made.show.dump();
        if (c.worst > 1.0) {
            break; // one show is enough to read
        }
    }
    return out;
}

class FixedPointSweep : public testing::TestWithParam<std::string> {};

TEST_P(FixedPointSweep, AcceptedShowsSampleInFixedPointAsInDouble) {
    const std::string interp = GetParam();
    for (const bool vec3 : {false, true}) {
        if (vec3 && interp == "bezier") {
            continue; // handles are scalar only
        }
        // Catmull-Rom near the bound is refused more often than not (its phantom end keys and
        // its extrapolating stages leave the range): twice the shows for as many accepted.
        const sweep_result s = sweep(interp, vec3, interp == "catmull_rom" ? 600 : 300,
                                     0x5eed + std::hash<std::string>{}(interp) + (vec3 ? 1 : 0));
        std::printf("%-11s %-6s accepted %3d, refused %3d; largest |value| %.0f; worst |fixed - double| %.2f of "
                    "the tolerance\n",
                    interp.c_str(), vec3 ? "vec3" : "scalar", s.accepted, s.refused, s.largest, s.worst);
        // Not a vacuous sweep: most shows are accepted, and they go near the bound.
        EXPECT_GE(s.accepted, 60) << interp;
        EXPECT_GE(s.largest, 29000) << interp;
        if (interp == "step" || interp == "nearest" || interp == "linear" || interp == "monotone" ||
            interp == "bezier_n") {
            EXPECT_EQ(s.refused_without_extrapolation, 0) << interp
                                                          << " stays within its keys: only a linear "
                                                             "extrapolation can be refused";
        }
    }
}

INSTANTIATE_TEST_SUITE_P(EveryInterpolation, FixedPointSweep,
                         testing::Values("step", "nearest", "linear", "bezier", "ease", "catmull_rom", "monotone",
                                         "bezier_n"),
                         [](const testing::TestParamInfo<std::string>& p) { return p.param; });

// The cases that wrapped or saturated before the loader bounded curves (issue 16).

TEST(FixedPointRange, ABackEaseFromEdgeToEdgeIsRefusedAtItsKey) {
    const json show = json::parse(R"({"keyrig": 1, "channels": [{"name": "a", "type": "scalar", "keys": [
        {"t": 0, "v": -30000, "interp": "ease", "ease": {"type": "back", "mode": "in_out"}}, {"t": 1, "v": 30000}]}]})");
    const auto r = load(show);
    ASSERT_FALSE(r.show);
    ASSERT_EQ(r.problems.size(), 1u);
    EXPECT_EQ(r.problems[0].pointer, "/channels/0/keys/0");
    EXPECT_NE(r.problems[0].message.find("ease overshoots"), std::string::npos) << r.problems[0].message;
    EXPECT_EQ(r.problems[0].where.line, 1); // where the key begins (the text is re-dumped on one line)
}

TEST(FixedPointRange, ABackEaseWithRoomIsAcceptedAndExact) {
    const json show = json::parse(R"({"keyrig": 1, "channels": [{"name": "a", "type": "scalar", "keys": [
        {"t": 0, "v": -25000, "interp": "ease", "ease": {"type": "back", "mode": "in_out"}}, {"t": 1, "v": 25000}]}]})");
    const auto r = load(show);
    ASSERT_TRUE(r.show) << problems_of(r);
    const comparison c = compare_fixed_with_double(*r.show, 1000);
    EXPECT_GT(c.largest, 29000); // it overshoots past 25000 toward the bound
    EXPECT_LE(c.worst, 1.0) << c.worst_error;
}

TEST(FixedPointRange, LinearExtrapolationIsBoundedAtTheShowsEnd) {
    // 0 → 30000 over 1 s, and another channel that makes the show 3 s long: 90000 at the end.
    const json show = json::parse(R"({"keyrig": 1, "channels": [
        {"name": "a", "type": "scalar", "extrapolate": "linear", "keys": [{"t": 0, "v": 0}, {"t": 1, "v": 30000}]},
        {"name": "b", "type": "scalar", "keys": [{"t": 0, "v": 0}, {"t": 3, "v": 1}]}]})");
    const auto r = load(show);
    ASSERT_FALSE(r.show);
    EXPECT_EQ(r.problems[0].pointer, "/channels/0/keys/1");
    EXPECT_NE(r.problems[0].message.find("reaches 90000"), std::string::npos) << r.problems[0].message;
    // Ending at 1 s, the same channel extrapolates nowhere and is accepted.
    json short_show = show;
    short_show["channels"][1]["keys"][1]["t"] = 1;
    ASSERT_TRUE(load(short_show).show);
}

TEST(FixedPointRange, ChangesOfTwiceTheRangeDoNotSaturate) {
    // Linear, monotone and sine from edge to edge: the difference of the keys is 60000, more
    // than Q16.16 holds; the core keeps it in 33 bits.
    const json show = json::parse(R"({"keyrig": 1, "channels": [{"name": "a", "type": "scalar", "keys": [
        {"t": 0, "v": -30000}, {"t": 1, "v": 30000, "interp": "monotone"}, {"t": 2, "v": -30000,
         "interp": "ease", "ease": {"type": "sine"}}, {"t": 3, "v": 30000, "interp": "monotone"}, {"t": 3.5, "v": 29000}]},
        {"name": "rgb", "type": "vec3", "interp": "monotone", "keys": [{"t": 0, "v": [-30000, 30000, 0]},
         {"t": 2, "v": [30000, -30000, 30000]}, {"t": 3.5, "v": [-30000, 0, -30000]}]}]})");
    const auto r = load(show);
    ASSERT_TRUE(r.show) << problems_of(r);
    const comparison c = compare_fixed_with_double(*r.show, 1000);
    EXPECT_LE(c.worst, 1.0) << c.channel << " at " << c.worst_at << ": " << c.worst_error;
}

TEST(FixedPointRange, CatmullRomWhoseConstructionExtrapolatesFarIsRefused) {
    // 10 ms then 10 s: the pyramid's first stage extrapolates the short segment's slope a
    // thousandfold (100 → 100000), which fixed point cannot hold.
    const json show = json::parse(R"({"keyrig": 1, "channels": [{"name": "a", "type": "scalar",
        "interp": "catmull_rom", "keys": [{"t": 0, "v": 0}, {"t": 0.01, "v": 100}, {"t": 10, "v": 0}]}]})");
    const auto r = load(show);
    ASSERT_FALSE(r.show);
    EXPECT_EQ(r.problems[0].pointer, "/channels/0/keys/1");
    EXPECT_NE(r.problems[0].message.find("monotone"), std::string::npos);
    // Evenly spaced, the same keys are fine.
    json even = show;
    even["channels"][0]["keys"][2]["t"] = 0.02;
    ASSERT_TRUE(load(even).show);
}

TEST(FixedPointRange, ABezierHandleBeyondTheRangeIsRefusedAtItsKey) {
    const json show = json::parse(R"({"keyrig": 1, "channels": [{"name": "a", "type": "scalar", "interp": "bezier",
        "keys": [{"t": 0, "v": 0}, {"t": 1, "v": 28000, "out": [0.3, 6000], "in": [-0.3, 0]}, {"t": 2, "v": 0}]}]})");
    const auto r = load(show);
    ASSERT_FALSE(r.show);
    EXPECT_EQ(r.problems[0].pointer, "/channels/0/keys/1");
    EXPECT_NE(r.problems[0].message.find("handle"), std::string::npos);
}

TEST(FixedPointRange, TheBoundItselfIsNotOurOwnOutput) {
    // The refusal limit is Q16.16's: a value of 32767 fits, 32768 does not (it saturates).
    EXPECT_EQ(q16_16::from_double(kr::show::max_curve_value).to_double(), kr::show::max_curve_value);
    EXPECT_LT(q16_16::max().to_double(), 32768.0);
    EXPECT_GT(q16_16::max().to_double(), kr::show::max_curve_value + 0.999);
}

} // namespace
