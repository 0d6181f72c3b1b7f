// keyrig sim allocates nothing per tick once it has started (issue 10's soak): the example show
// on the example rig (Modbus devices on the simulated slave, servos, lines), its trace decimated
// and streamed, run for 2 plays and for 12. Every heap allocation of the program is counted
// (operator new and malloc); the longer run, 6000 ticks more, must make exactly as many.
#include <gtest/gtest.h>

#include <ostream>
#include <streambuf>

#include "kr/formats/rig/rig_loader.hpp"
#include "kr/formats/show/show_loader.hpp"
#include "kr/sim/sim_run.hpp"
#include "support/allocation_counter.hpp"

namespace {

// A stream that takes everything and keeps nothing, into a fixed buffer (no allocation).
class discard_buffer final : public std::streambuf {
    char m_buffer[4096];

protected:
    int_type overflow(int_type c) override {
        setp(m_buffer, m_buffer + sizeof m_buffer);
        return traits_type::not_eof(c);
    }
};

long allocations_of_a_run(const kr::show::show_model& show, const kr::rig::rig_model& rig, int plays,
                          std::int64_t& ticks) {
    discard_buffer sink;
    std::ostream trace(&sink);
    kr::sim::sim_options options;
    options.play.loops = plays;
    options.trace_csv = &trace;
    options.trace = kr::sim::trace_detail::decimated;
    const long before = kr::test::allocations();
    const kr::sim::sim_result r = kr::sim::run_sim(show, rig, options);
    const long made = kr::test::allocations() - before;
    ticks = r.ticks;
    EXPECT_EQ(r.final_state, kr::player::player_state::done);
    return made;
}

TEST(SimAllocations, NoneGrowWithTheRun) {
    const auto s = kr::show::load_show_file(std::string(KR_EXAMPLES_DIR) + "/animatronic-head.json");
    const auto r = kr::rig::load_rig_file(std::string(KR_EXAMPLES_DIR) + "/animatronic-head.rig.json");
    ASSERT_TRUE(s.show && r.rig);
    std::int64_t short_ticks = 0, long_ticks = 0;
    const long short_run = allocations_of_a_run(*s.show, *r.rig, 2, short_ticks);
    const long long_run = allocations_of_a_run(*s.show, *r.rig, 12, long_ticks);
    ASSERT_GT(long_ticks, short_ticks + 5000);
    EXPECT_EQ(long_run, short_run) << long_run - short_run << " more allocations in " << long_ticks - short_ticks
                                   << " more ticks (" << short_run << " for the " << short_ticks
                                   << "-tick run: the set-up)";
}

} // namespace
