// The rig loader on arbitrary bytes, then against a fixed valid show (the example head). A
// refused rig comes with problems that name the file, a position and a message; an accepted rig
// checked against the show either has problems of the same form or builds the player's tables
// in double and in Q16.16 (what `keyrig play` and `keyrig compile --rig` do next).
#include <string>
#include <vector>

#include "fuzz/fuzz_support.hpp"
#include "kr/core/number/fixed.hpp"
#include "kr/firmware/player/rig_tables_builder.hpp"
#include "kr/formats/rig/rig_loader.hpp"

#ifndef KR_FUZZ_SHOW
#error "KR_FUZZ_SHOW: the path of the show the rigs are checked against"
#endif

namespace {

using namespace kr;

const show::show_model& the_show() {
    static const show::show_load_result r = show::load_show_file(KR_FUZZ_SHOW);
    if (!r.show) {
        std::fprintf(stderr, "fuzz_rig_loader: cannot load %s\n", KR_FUZZ_SHOW);
        std::abort();
    }
    return *r.show;
}

void check_problems(const std::vector<formats::diagnostic>& problems) {
    KR_FUZZ_CHECK(!problems.empty());
    for (const auto& p : problems) {
        KR_FUZZ_CHECK(!p.message.empty());
        KR_FUZZ_CHECK(p.to_string().starts_with("fuzz.rig.json"));
        KR_FUZZ_CHECK(!p.has_position || (p.where.line >= 1 && p.where.column >= 1));
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const show::show_model& show = the_show();
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    const rig::rig_load_result r = rig::load_rig_text(text, "fuzz.rig.json");
    if (!r.rig) {
        check_problems(r.problems);
        return 0;
    }
    KR_FUZZ_CHECK(r.problems.empty());
    const auto against = rig::check_rig_against_show(*r.rig, show, r.text, "fuzz.rig.json");
    if (!against.empty()) {
        check_problems(against);
        return 0;
    }
    std::vector<std::string> channels;
    for (const auto& c : show.channels) {
        channels.push_back(c.name);
    }
    const auto d = player::build_rig_tables<double>(*r.rig, channels);
    KR_FUZZ_CHECK(d.problems.empty());
    KR_FUZZ_CHECK(d.outputs.size() == r.rig->outputs.size());
    const auto q = player::build_rig_tables<core::q16_16>(*r.rig, channels);
    for (const auto& p : q.problems) {
        KR_FUZZ_CHECK(!p.message.empty());
    }
    return 0;
}
