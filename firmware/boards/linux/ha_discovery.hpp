// Home Assistant's MQTT discovery for a keyrig serve player: retained config messages, one per
// entity, on `PREFIX/COMPONENT/keyrig_NAME/OBJECT/config`, each with a unique_id and the same
// device block (one device per player), so that Home Assistant shows the player without any
// YAML: a select for the show, buttons for play, stop and reset, binary sensors for the e-stop
// and a fault, sensors for the state and the show time. The states come from the player's own
// retained status topic (value templates); the buttons publish commands to keyrig/NAME/cmd.
// Removing a player publishes the same topics empty (Home Assistant then deletes the entities).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace kr::player {

struct ha_player {
    std::string prefix = "homeassistant"; ///< Home Assistant's discovery prefix
    std::string name;                     ///< the player's name (its topics keyrig/NAME/…)
    std::string version;                  ///< keyrig's version, for the device block
};

/// The topic Home Assistant's select sets the show on (payload: a show's name).
[[nodiscard]] std::string ha_select_topic(const ha_player& p);
/// Where the selected show is kept (retained), the select's state.
[[nodiscard]] std::string ha_selected_topic(const ha_player& p);
/// Home Assistant's own status topic: "online" when it (re)starts — the configs go out again.
[[nodiscard]] std::string ha_status_topic(const ha_player& p);

/// (topic, payload) of every config message, for a library with these shows.
[[nodiscard]] std::vector<std::pair<std::string, std::string>> ha_configs(const ha_player& p,
                                                                          const std::vector<std::string>& shows);

} // namespace kr::player
