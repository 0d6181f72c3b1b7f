// keyrig serve's commands (serve_command.hpp): what each one means, and for every rule a bad
// command breaks, the pointer and a message that names the rule — a bad command changes nothing.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "kr/firmware/boards/linux/serve_command.hpp"

namespace {

using kr::player::command_error;
using kr::player::parse_serve_command;
using kr::player::serve_command;
using kr::player::serve_verb;

serve_command ok(const std::string& text) {
    auto r = parse_serve_command(text);
    if (auto* e = std::get_if<command_error>(&r)) {
        ADD_FAILURE() << text << ": " << e->pointer << ": " << e->message;
        return {};
    }
    return std::get<serve_command>(r);
}

command_error bad(const std::string& text) {
    auto r = parse_serve_command(text);
    if (std::holds_alternative<serve_command>(r)) {
        ADD_FAILURE() << text << " was taken";
        return {};
    }
    return std::get<command_error>(r);
}

TEST(ServeCommand, PlayWithEverything) {
    const serve_command c = ok(R"({"cmd": "play", "show": "greeting", "at": 1765900000.250, "from": 2.5, "loop": 3})");
    EXPECT_EQ(c.verb, serve_verb::play);
    EXPECT_EQ(c.show, "greeting");
    ASSERT_TRUE(c.at.has_value());
    EXPECT_DOUBLE_EQ(*c.at, 1765900000.250);
    EXPECT_DOUBLE_EQ(c.from_s, 2.5);
    EXPECT_EQ(c.loops, 3);
}

TEST(ServeCommand, PlayDefaultsToNowFromTheStartOnce) {
    const serve_command c = ok(R"({"cmd": "play", "show": "greeting"})");
    EXPECT_FALSE(c.at.has_value());
    EXPECT_EQ(c.from_s, 0);
    EXPECT_EQ(c.loops, 1);
    EXPECT_EQ(ok(R"({"cmd": "play", "show": "x", "loop": 0})").loops, 0) << "0: forever";
    EXPECT_EQ(ok(R"({"cmd": "play"})").show, "") << "the selected show (Home Assistant's select)";
}

TEST(ServeCommand, TheOtherVerbs) {
    EXPECT_EQ(ok(R"({"cmd": "stop"})").verb, serve_verb::stop);
    EXPECT_EQ(ok(R"({"cmd": "estop"})").verb, serve_verb::estop);
    EXPECT_EQ(ok(R"({"cmd": "reset"})").verb, serve_verb::reset);
    EXPECT_EQ(ok(R"({"cmd": "reload"})").verb, serve_verb::reload);
}

TEST(ServeCommand, BadCommandsNameThePlaceAndTheRule) {
    struct case_ {
        const char* text;
        const char* pointer;
        const char* says;
    };
    for (const case_& k : {
             case_{"play greeting", "", "not JSON"},
             case_{R"(["play"])", "", "JSON object"},
             case_{R"({"show": "greeting"})", "/cmd", "\"cmd\" is needed"},
             case_{R"({"cmd": 3})", "/cmd", "\"cmd\" is needed"},
             case_{R"({"cmd": "jump"})", "/cmd", "unknown command \"jump\""},
             case_{R"({"cmd": "play", "show": ""})", "/show", "non-empty"},
             case_{R"({"cmd": "play", "show": 7})", "/show", "non-empty string"},
             case_{R"({"cmd": "play", "show": "a", "at": "soon"})", "/at", "CLOCK_REALTIME"},
             case_{R"({"cmd": "play", "show": "a", "at": -1})", "/at", "> 0"},
             case_{R"({"cmd": "play", "show": "a", "from": -2})", "/from", "≥ 0"},
             case_{R"({"cmd": "play", "show": "a", "loop": 1.5})", "/loop", "integer"},
             case_{R"({"cmd": "play", "show": "a", "loop": -1})", "/loop", "integer"},
             case_{R"({"cmd": "play", "show": "a", "lop": 3})", "/lop", "unknown member \"lop\""},
             case_{R"({"cmd": "stop", "show": "a"})", "/show", "\"stop\" takes no \"show\""},
             case_{R"({"cmd": "play", "show": "a", "x/y": 1})", "/x~1y", "unknown member"},
         }) {
        const command_error e = bad(k.text);
        EXPECT_EQ(e.pointer, k.pointer) << k.text;
        EXPECT_NE(e.message.find(k.says), std::string::npos) << k.text << " → " << e.message;
    }
}

TEST(ServeCommand, TheErrorAnswerIsJsonWithTheCommandAsReceived) {
    const std::string payload = R"({"cmd": "play", "show": "a", "lop": 3})";
    const auto answer = nlohmann::json::parse(
        kr::player::error_answer(std::get<command_error>(parse_serve_command(payload)), "keyrig/head/cmd", payload));
    EXPECT_EQ(answer["pointer"], "/lop");
    EXPECT_EQ(answer["topic"], "keyrig/head/cmd");
    EXPECT_EQ(answer["command"], payload);
    const std::string long_one(500, 'x');
    const auto cut = nlohmann::json::parse(kr::player::error_answer({"", "not JSON"}, "t", long_one));
    EXPECT_EQ(cut["command"].get<std::string>().size(), 200u);
}

} // namespace
