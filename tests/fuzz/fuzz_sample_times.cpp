// keyrig sample's time options on arbitrary text: --at, or --from/--to/--step. The bytes are
// split at NUL into the four option strings. Properties: parsing never crashes; a refusal says
// why; an accepted schedule has 1 … max_rows rows; --at rows are the tokens as given, each the
// time it reads as; range rows start at --from, go up by --step, never pass --to, and print as
// decimal seconds that read back as exactly their time.
#include <array>
#include <string>

#include "fuzz/fuzz_support.hpp"
#include "kr/cli/sample_schedule.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace kr;
    std::array<std::string, 4> options; // at, from, to, step
    std::size_t which = 0;
    for (std::size_t i = 0; i < size; ++i) {
        if (data[i] == 0) {
            which = (which + 1) % options.size();
        } else {
            options[which] += static_cast<char>(data[i]);
        }
    }
    const auto& [at, from, to, step] = options;
    const cli::sample_schedule::parsed p = cli::sample_schedule::parse(at, from, to, step);
    if (!p.schedule) {
        KR_FUZZ_CHECK(!p.error.empty());
        return 0;
    }
    const cli::sample_schedule& s = *p.schedule;
    KR_FUZZ_CHECK(s.size() >= 1 && s.size() <= cli::sample_schedule::max_rows);
    // Rows are computed one at a time: look at the first few and the last few.
    const std::size_t n = s.size();
    for (std::size_t i = 0; i < n; i = (i < 16 || n - i <= 16) ? i + 1 : n - 16) {
        const cli::sample_time row = s.row(i);
        const auto seconds = cli::parse_seconds(row.text);
        KR_FUZZ_CHECK(seconds.has_value());
        KR_FUZZ_CHECK(core::micros_from_seconds(*seconds) == row.t);
        if (at.empty()) {
            const core::micros first = core::micros_from_seconds(*cli::parse_seconds(from));
            const core::micros last = core::micros_from_seconds(*cli::parse_seconds(to));
            const core::micros every = core::micros_from_seconds(*cli::parse_seconds(step));
            KR_FUZZ_CHECK(row.t == first + static_cast<core::micros>(i) * every);
            KR_FUZZ_CHECK(row.t <= last);
            KR_FUZZ_CHECK(i + 1 < n || row.t + every > last); // the last row is the last that fits
        }
    }
    return 0;
}
