// The Modbus backend's pure parts: register formats (with word orders) and request batching.
// Expected words are from the formats' definitions (IEEE 754 bit patterns, two's complement),
// worked by hand, not from this code.
#include <gtest/gtest.h>

#include <limits>

#include "kr/hal/modbus/request_batching.hpp"
#include "kr/hal/register_format.hpp"

namespace {
using namespace kr::hal::modbus;

TEST(RegisterFormat, SixteenBitRoundsAndSaturates) {
    EXPECT_EQ(encode(1500.4, register_format::u16, word_order::high_first).word[0], 1500);
    EXPECT_EQ(encode(1500.5, register_format::u16, word_order::high_first).word[0], 1501); // ties away
    const auto neg = encode(-3, register_format::u16, word_order::high_first);
    EXPECT_EQ(neg.word[0], 0);
    EXPECT_TRUE(neg.saturated);
    EXPECT_EQ(encode(70000, register_format::u16, word_order::high_first).word[0], 65535);
    EXPECT_EQ(encode(-1, register_format::s16, word_order::high_first).word[0], 0xFFFF);
    EXPECT_EQ(encode(-32768.4, register_format::s16, word_order::high_first).word[0], 0x8000);
    EXPECT_EQ(encode(-2.5, register_format::s16, word_order::high_first).word[0], 0xFFFD); // −3
    EXPECT_EQ(encode(std::numeric_limits<double>::quiet_NaN(), register_format::u16, word_order::high_first).word[0],
              0);
    EXPECT_EQ(encode(1, register_format::u16, word_order::high_first).count, 1);
}

TEST(RegisterFormat, ThirtyTwoBitWordOrders) {
    const auto hi = encode(0x12345678, register_format::u32, word_order::high_first);
    EXPECT_EQ(hi.count, 2);
    EXPECT_EQ(hi.word[0], 0x1234);
    EXPECT_EQ(hi.word[1], 0x5678);
    const auto lo = encode(0x12345678, register_format::u32, word_order::low_first);
    EXPECT_EQ(lo.word[0], 0x5678);
    EXPECT_EQ(lo.word[1], 0x1234);
    const auto minus_two = encode(-2, register_format::s32, word_order::high_first); // 0xFFFFFFFE
    EXPECT_EQ(minus_two.word[0], 0xFFFF);
    EXPECT_EQ(minus_two.word[1], 0xFFFE);
}

TEST(RegisterFormat, FloatIsIeee754Single) {
    const auto one = encode(1.0, register_format::f32, word_order::high_first); // 0x3F800000
    EXPECT_EQ(one.word[0], 0x3F80);
    EXPECT_EQ(one.word[1], 0x0000);
    const auto m = encode(-2.5, register_format::f32, word_order::low_first); // 0xC0200000
    EXPECT_EQ(m.word[0], 0x0000);
    EXPECT_EQ(m.word[1], 0xC020);
    EXPECT_TRUE(encode(1e300, register_format::f32, word_order::high_first).saturated);
}

TEST(RequestBatching, ContiguousRunsMergePerUnit) {
    std::vector<register_value> values = {{1, 12, 3}, {1, 10, 1}, {2, 10, 9}, {1, 11, 2}, {1, 20, 4}};
    std::vector<request> plan;
    plan_register_requests(values, plan);
    ASSERT_EQ(plan.size(), 3u);
    EXPECT_EQ(plan[0].unit, 1);
    EXPECT_EQ(plan[0].address, 10);
    EXPECT_EQ(plan[0].count, 3u);
    EXPECT_EQ(values[plan[0].first].value, 1);
    EXPECT_EQ(values[plan[0].first + 2].value, 3);
    EXPECT_EQ(plan[1].address, 20);
    EXPECT_EQ(plan[1].count, 1u);
    EXPECT_EQ(plan[2].unit, 2);
}

TEST(RequestBatching, LongRunsSplitAt123Registers) {
    std::vector<register_value> values;
    for (std::uint16_t a = 0; a < 300; ++a) {
        values.push_back({1, static_cast<std::uint16_t>(100 + a), a});
    }
    std::vector<request> plan;
    plan_register_requests(values, plan);
    ASSERT_EQ(plan.size(), 3u); // 123 + 123 + 54
    EXPECT_EQ(plan[0].count, 123u);
    EXPECT_EQ(plan[1].address, 223);
    EXPECT_EQ(plan[1].count, 123u);
    EXPECT_EQ(plan[2].count, 54u);
}

TEST(RequestBatching, CoilsSplitAt1968) {
    std::vector<coil_value> values;
    for (std::uint32_t a = 0; a < 2000; ++a) {
        values.push_back({3, static_cast<std::uint16_t>(a), a % 2 == 0});
    }
    std::vector<request> plan;
    plan_coil_requests(values, plan);
    ASSERT_EQ(plan.size(), 2u);
    EXPECT_EQ(plan[0].count, 1968u);
    EXPECT_EQ(plan[1].count, 32u);
}

TEST(RequestBatching, AddressSpaceEndDoesNotWrap) {
    std::vector<register_value> values = {{1, 65535, 1}, {1, 0, 2}};
    std::vector<request> plan;
    plan_register_requests(values, plan);
    EXPECT_EQ(plan.size(), 2u);
}

} // namespace
