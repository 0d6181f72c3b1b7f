// The commands `keyrig serve` takes on its MQTT topics (keyrig/NAME/cmd, keyrig/group/G/cmd), as
// JSON objects (docs/mqtt.md):
//   {"cmd": "play", "show": "greeting", "at": 1765900000.250, "from": 0, "loop": 1}
//   {"cmd": "stop"}  {"cmd": "estop"}  {"cmd": "reset"}  {"cmd": "reload"}
// `show` may be left out: the show selected in Home Assistant plays. `at` (optional) is a CLOCK_REALTIME instant in
// seconds, `from` the show time to start at, `loop` the number of plays (0: forever). Parsing is strict — an unknown
// member is an error, not ignored — so that a typo ("lop": 3) is answered rather than played the wrong way. A bad
// command changes nothing: its error (a JSON pointer into the command and the rule broken) is
// answered on keyrig/NAME/error.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <variant>

namespace kr::player {

enum class serve_verb { play, stop, estop, reset, reload };
[[nodiscard]] const char* to_string(serve_verb v) noexcept;

struct serve_command {
    serve_verb verb = serve_verb::stop;
    std::string show;         ///< play: the show's name (its file name without .json); "": the selected one
    std::optional<double> at; ///< play: start at this CLOCK_REALTIME instant (s); none: now
    double from_s = 0;        ///< play: the show time to start at
    int loops = 1;            ///< play: plays of the show, 0 = forever
};

struct command_error {
    std::string pointer; ///< JSON pointer into the command ("" for the whole of it)
    std::string message; ///< the rule broken
};

/// The command in `payload`, or what is wrong with it.
[[nodiscard]] std::variant<serve_command, command_error> parse_serve_command(std::string_view payload);

/// The answer published on keyrig/NAME/error: {"error": …, "pointer": …, "topic": …, "command": …}
/// (the command as received, cut to 200 bytes).
[[nodiscard]] std::string error_answer(const command_error& e, std::string_view topic, std::string_view payload);

} // namespace kr::player
