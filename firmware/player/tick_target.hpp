// What the real-time loop (tick_loop.hpp) runs: one tick at each deadline, until it has
// finished. A player is one; keyrig serve's stage (a player per play, handed over between
// ticks) is another.
#pragma once

#include <cstdint>

#include "kr/core/time.hpp"

namespace kr::player {

class tick_target {
public:
    virtual ~tick_target() = default;
    /// Tick number `k` at time `now` on the loop's clock (see tick_loop.hpp). Never blocks.
    virtual void tick(std::int64_t k, core::micros now) noexcept = 0;
    /// Nothing more to run: the loop ends.
    [[nodiscard]] virtual bool finished() const noexcept = 0;
    /// Asked once, from the loop, when it must end (a signal, --duration): finish soon.
    virtual void request_stop() noexcept = 0;
    /// An instant (the loop's clock, µs) that one of the coming ticks must fall on exactly — a
    /// play that starts at a given moment —, or 0. Asked after every tick.
    [[nodiscard]] virtual core::micros align_to() noexcept { return 0; }
};

} // namespace kr::player
