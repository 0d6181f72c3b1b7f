#include "kr/firmware/player/triggers.hpp"

namespace kr::player {

void triggers::bind(trigger_role role, const trigger_binding& binding) noexcept {
    role_state& r = m_roles[index(role)];
    r = {};
    r.binding = binding;
    r.line = hal::debounced_line(!binding.active_high); // inactive until an edge or a read says otherwise
}

void triggers::command(trigger_role role) noexcept {
    if (role == trigger_role::estop) {
        m_estop_commanded.store(true);
    } else if (role == trigger_role::reset) {
        m_estop_commanded.store(false);
    }
    m_commanded[index(role)].store(true);
}

bool triggers::accept(role_state& r, const hal::edge_event& e) noexcept {
    return r.line.accept(e.rising, e.at, r.binding.debounce) && r.line.level() == r.binding.active_high;
}

trigger_events triggers::poll() noexcept {
    trigger_events out;
    bool* fired[trigger_role_count] = {&out.start, &out.stop, &out.estop, &out.reset};
    // Each bank once (roles may share one), its edges dispatched to the roles on those lines.
    for (std::size_t b = 0; b < trigger_role_count; ++b) {
        hal::input_bank* bank = m_roles[b].binding.bank;
        if (bank == nullptr) {
            continue;
        }
        bool seen_before = false;
        for (std::size_t a = 0; a < b; ++a) {
            seen_before = seen_before || m_roles[a].binding.bank == bank;
        }
        if (seen_before) {
            continue;
        }
        for (;;) {
            std::size_t count = 0;
            if (bank->take_edges(m_edges, count) != hal::status::ok || count == 0) {
                break;
            }
            for (std::size_t i = 0; i < count; ++i) {
                for (std::size_t r = 0; r < trigger_role_count; ++r) {
                    role_state& role = m_roles[r];
                    if (role.binding.bank == bank && role.binding.line == m_edges[i].line && accept(role, m_edges[i])) {
                        *fired[r] = true;
                    }
                }
            }
            if (count < m_edges.size()) {
                break;
            }
        }
    }
    role_state& estop = m_roles[index(trigger_role::estop)];
    if (estop.binding.bank != nullptr) {
        const std::size_t lines = estop.binding.bank->line_count();
        if (lines <= m_levels.size() && estop.binding.line < lines &&
            estop.binding.bank->read({m_levels.data(), lines}) == hal::status::ok) {
            out.estop_active = m_levels[estop.binding.line] == estop.binding.active_high;
        } else {
            out.estop_active = estop.line.level() == estop.binding.active_high;
        }
        out.estop = out.estop || out.estop_active;
    }
    for (std::size_t r = 0; r < trigger_role_count; ++r) {
        if (m_commanded[r].load()) {
            m_commanded[r].store(false);
            *fired[r] = true;
        }
    }
    if (m_estop_commanded.load()) {
        out.estop_active = true;
        out.estop = true;
    }
    return out;
}

} // namespace kr::player
