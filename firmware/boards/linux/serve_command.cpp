#include "kr/firmware/boards/linux/serve_command.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace kr::player {

const char* to_string(serve_verb v) noexcept {
    switch (v) {
    case serve_verb::play: return "play";
    case serve_verb::stop: return "stop";
    case serve_verb::estop: return "estop";
    case serve_verb::reset: return "reset";
    case serve_verb::reload: return "reload";
    }
    return "?";
}

namespace {

std::optional<serve_verb> verb_named(const std::string& name) {
    for (const serve_verb v :
         {serve_verb::play, serve_verb::stop, serve_verb::estop, serve_verb::reset, serve_verb::reload}) {
        if (name == to_string(v)) {
            return v;
        }
    }
    return std::nullopt;
}

} // namespace

std::variant<serve_command, command_error> parse_serve_command(std::string_view payload) {
    const nlohmann::json j = nlohmann::json::parse(payload, nullptr, false);
    if (j.is_discarded()) {
        return command_error{"", "not JSON"};
    }
    if (!j.is_object()) {
        return command_error{"", "a command is a JSON object, e.g. {\"cmd\": \"stop\"}"};
    }
    const auto cmd = j.find("cmd");
    if (cmd == j.end() || !cmd->is_string()) {
        return command_error{"/cmd", "\"cmd\" is needed: play, stop, estop, reset or reload"};
    }
    const auto verb = verb_named(cmd->get<std::string>());
    if (!verb) {
        return command_error{"/cmd", "unknown command \"" + cmd->get<std::string>() +
                                         "\" (play, stop, estop, reset or reload)"};
    }
    serve_command c;
    c.verb = *verb;
    for (const auto& [key, value] : j.items()) {
        const std::string pointer = (nlohmann::json::json_pointer() / key).to_string();
        if (key == "cmd") {
            continue;
        }
        if (c.verb != serve_verb::play) {
            return command_error{pointer, std::string("\"") + to_string(c.verb) + "\" takes no \"" + key + "\""};
        }
        if (key == "show") {
            if (!value.is_string() || value.get<std::string>().empty()) {
                return command_error{pointer, "the show's name, a non-empty string"};
            }
            c.show = value.get<std::string>();
        } else if (key == "at") {
            if (!value.is_number() || !std::isfinite(value.get<double>()) || value.get<double>() <= 0) {
                return command_error{pointer, "a CLOCK_REALTIME instant in seconds since 1970 (a number > 0)"};
            }
            c.at = value.get<double>();
        } else if (key == "from") {
            if (!value.is_number() || !std::isfinite(value.get<double>()) || value.get<double>() < 0) {
                return command_error{pointer, "the show time to start at, seconds ≥ 0"};
            }
            c.from_s = value.get<double>();
        } else if (key == "loop") {
            if (!value.is_number_integer() || value.get<long long>() < 0 || value.get<long long>() > 1'000'000) {
                return command_error{pointer, "the number of plays, an integer 0 … 1000000 (0: forever)"};
            }
            c.loops = static_cast<int>(value.get<long long>());
        } else {
            return command_error{pointer, "unknown member \"" + key + "\" (play takes show, at, from and loop)"};
        }
    }
    return c; // a play without "show" plays the show selected (Home Assistant's select)
}

std::string error_answer(const command_error& e, std::string_view topic, std::string_view payload) {
    nlohmann::ordered_json j;
    j["error"] = e.message;
    j["pointer"] = e.pointer;
    j["topic"] = topic;
    // Cut on a byte boundary could split a UTF-8 sequence: dump() replaces what is invalid.
    j["command"] = std::string(payload.substr(0, 200));
    return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

} // namespace kr::player
