#include "kr/firmware/boards/linux/ha_discovery.hpp"

#include <nlohmann/json.hpp>

namespace kr::player {

std::string ha_select_topic(const ha_player& p) { return "keyrig/" + p.name + "/ha/show/set"; }
std::string ha_selected_topic(const ha_player& p) { return "keyrig/" + p.name + "/ha/show"; }
std::string ha_status_topic(const ha_player& p) { return p.prefix + "/status"; }

std::vector<std::pair<std::string, std::string>> ha_configs(const ha_player& p, const std::vector<std::string>& shows) {
    const std::string base = "keyrig/" + p.name;
    const std::string node = "keyrig_" + p.name;
    nlohmann::ordered_json device = {{"identifiers", {node}},
                                     {"name", "keyrig " + p.name},
                                     {"manufacturer", "keyrig"},
                                     {"model", "keyrig serve"},
                                     {"sw_version", p.version}};
    std::vector<std::pair<std::string, std::string>> out;
    auto entity = [&](const char* component, const char* object, const char* label, nlohmann::ordered_json extra) {
        nlohmann::ordered_json j;
        j["name"] = label;
        j["unique_id"] = node + "_" + object;
        j["object_id"] = node + "_" + object;
        j["availability_topic"] = base + "/availability";
        j["device"] = device;
        for (auto& [k, v] : extra.items()) {
            j[k] = v;
        }
        out.emplace_back(p.prefix + "/" + component + "/" + node + "/" + object + "/config", j.dump());
    };
    entity("select", "show", "Show",
           {{"command_topic", ha_select_topic(p)}, {"state_topic", ha_selected_topic(p)}, {"options", shows}});
    for (const auto& [object, label, cmd] : {std::tuple{"play", "Play", "play"}, std::tuple{"stop", "Stop", "stop"},
                                             std::tuple{"reset", "Reset", "reset"}}) {
        entity("button", object, label,
               {{"command_topic", base + "/cmd"}, {"payload_press", nlohmann::json{{"cmd", cmd}}.dump()}});
    }
    const std::string status = base + "/status";
    entity("binary_sensor", "estop", "E-stop",
           {{"state_topic", status},
            {"device_class", "safety"},
            {"value_template", "{{ 'ON' if value_json.state == 'estop' or value_json.estopped else 'OFF' }}"}});
    entity("binary_sensor", "fault", "Fault",
           {{"state_topic", status},
            {"device_class", "problem"},
            {"value_template", "{{ 'ON' if value_json.state == 'fault' else 'OFF' }}"}});
    entity("sensor", "state", "State", {{"state_topic", status}, {"value_template", "{{ value_json.state }}"}});
    entity("sensor", "show_time", "Show time",
           {{"state_topic", status},
            {"value_template", "{{ value_json.show_time }}"},
            {"unit_of_measurement", "s"},
            {"device_class", "duration"},
            {"state_class", "measurement"}});
    return out;
}

} // namespace kr::player
