// Digital inputs with edge events (start/stop triggers, e-stop): levels on demand, and the edges
// seen since the last call, each with the time it happened.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "kr/core/time.hpp"
#include "kr/hal/status.hpp"

namespace kr::hal {

struct edge_event {
    std::uint32_t line = 0; ///< index within the bank
    bool rising = true;
    core::micros at = 0; ///< when the edge happened (the bank's clock)
};

class input_bank {
public:
    virtual ~input_bank() = default;

    [[nodiscard]] std::size_t line_count() const noexcept { return do_line_count(); }

    /// The current level of every line; levels.size() must equal line_count().
    [[nodiscard]] status read(std::span<bool> levels) noexcept {
        if (levels.size() != line_count()) {
            return status::invalid;
        }
        return do_read(levels);
    }

    /// Moves up to out.size() pending edges, oldest first, into out; `count` gets how many.
    /// Edges beyond out.size() stay pending for the next call. Does not block.
    [[nodiscard]] status take_edges(std::span<edge_event> out, std::size_t& count) noexcept {
        count = 0;
        return do_take_edges(out, count);
    }

private:
    virtual std::size_t do_line_count() const noexcept = 0;
    virtual status do_read(std::span<bool> levels) noexcept = 0;
    virtual status do_take_edges(std::span<edge_event> out, std::size_t& count) noexcept = 0;
};

} // namespace kr::hal
