#include "kr/formats/show/show_loader.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "kr/formats/json/json_checker.hpp"
#include "kr/formats/json/name_rules.hpp"
#include "kr/formats/show/value_range.hpp"

#include "kr/core/curves/bezier.hpp"
#include "kr/core/geometry/axis_angle.hpp"
#include "kr/core/geometry/euler.hpp"
#include "kr/core/time.hpp"

namespace kr::show {
namespace {

using formats::diagnostic;
using formats::did_you_mean;
using formats::json_checker;
using formats::list_of;
using formats::number_text;
using formats::type_name;
using nlohmann::json;

constexpr double deg = 3.14159265358979323846 / 180.0;
// An ease's back, amplitude and |period| at most (fixed point scales them by up to 2^24), and
// |period| at least: 2π/period must fit Q16.16.
constexpr double ease_parameter_limit = 1e6;
constexpr double min_ease_period = 2e-4;
// A swing (Blender's elastic amplitude in value units) at most: Q16.16's range.
constexpr double max_swing = 32767;

const std::map<std::string_view, core::interp> interp_names = {
    {"step", core::interp::step},         {"nearest", core::interp::nearest},
    {"linear", core::interp::linear},     {"bezier", core::interp::bezier},
    {"bezier_n", core::interp::bezier_n}, {"catmull_rom", core::interp::catmull_rom},
    {"ease", core::interp::ease},         {"slerp", core::interp::slerp},
    {"nlerp", core::interp::nlerp},       {"monotone", core::interp::monotone},
};
const std::map<std::string_view, core::ease_type> ease_type_names = {
    {"sine", core::ease_type::sine},       {"quad", core::ease_type::quad},   {"cubic", core::ease_type::cubic},
    {"quart", core::ease_type::quart},     {"quint", core::ease_type::quint}, {"expo", core::ease_type::expo},
    {"circ", core::ease_type::circ},       {"back", core::ease_type::back},   {"bounce", core::ease_type::bounce},
    {"elastic", core::ease_type::elastic},
};
const std::map<std::string_view, core::ease_mode> ease_mode_names = {
    {"in", core::ease_mode::in}, {"out", core::ease_mode::out}, {"in_out", core::ease_mode::in_out}};

template <typename Map>
std::vector<std::string_view> keys_of(const Map& m) {
    std::vector<std::string_view> out;
    for (const auto& [name, value] : m) {
        out.push_back(name);
    }
    return out;
}

std::vector<std::string_view> interps_for(core::channel_type type) {
    switch (type) {
    case core::channel_type::scalar:
        return {"step", "nearest", "linear", "bezier", "bezier_n", "catmull_rom", "monotone", "ease"};
    case core::channel_type::vec3: return {"step", "nearest", "linear", "bezier_n", "catmull_rom", "monotone", "ease"};
    case core::channel_type::quat: return {"slerp", "nlerp", "catmull_rom", "step", "nearest"};
    }
    return {};
}

const char* type_word(core::channel_type type) {
    switch (type) {
    case core::channel_type::scalar: return "scalar";
    case core::channel_type::vec3: return "vec3";
    case core::channel_type::quat: return "quat";
    }
    return "?";
}

class show_parser : public json_checker {
public:
    using json_checker::json_checker;

    /// Reads the show out of `document`, releasing each channel's part of it once read (the
    /// parsed tree and the model never both hold the whole show).
    show_model parse(json& document) {
        const json& root = document;
        show_model show;
        if (!root.is_object()) {
            error("", "a show must be a JSON object, found " + type_name(root));
            return show;
        }
        check_fields(root, "", {"keyrig", "name", "description", "audio", "channels"});
        if (!root.contains("keyrig")) {
            error("", "missing \"keyrig\": the format version, 1");
        } else if (!root["keyrig"].is_number() || root["keyrig"].get<double>() != 1.0) { // 1 or 1.0: one number
            error("/keyrig", "\"keyrig\" must be 1 (the only show format version), found " + root["keyrig"].dump());
        }
        if (root.contains("name")) {
            if (root["name"].is_string()) {
                show.name = root["name"].get<std::string>();
            } else {
                error("/name", "\"name\" must be a string, found " + type_name(root["name"]));
            }
        }
        if (root.contains("description") && !root["description"].is_string()) {
            error("/description", "\"description\" must be a string");
        }
        if (root.contains("audio")) {
            show.audio = parse_audio(root["audio"]);
        }
        if (!root.contains("channels")) {
            error("", "missing \"channels\": an array of channels");
            return show;
        }
        const json& channels = root["channels"];
        if (!channels.is_array()) {
            error("/channels", "\"channels\" must be an array, found " + type_name(channels));
            return show;
        }
        if (channels.empty()) {
            error("/channels", "a show needs at least one channel");
        }
        if (channels.size() > max_channels) {
            error("/channels", "a show has at most " + std::to_string(max_channels) + " channels, found " +
                                   std::to_string(channels.size()));
            return show;
        }
        show.channels.reserve(channels.size());
        std::map<std::string, std::string> names;
        for (std::size_t c = 0; c < channels.size(); ++c) {
            const std::string ptr = "/channels/" + std::to_string(c);
            channel_model ch = channels[c].is_object() && channels[c].contains("components")
                                   ? parse_components_channel(channels[c], ptr, show.channels)
                                   : parse_channel(channels[c], ptr);
            if (!ch.name.empty()) {
                const auto [it, inserted] = names.emplace(ch.name, ptr);
                if (!inserted) {
                    error(ptr + "/name",
                          "duplicate channel name \"" + ch.name + "\" (first used at " + it->second + ")");
                }
            }
            show.channels.push_back(std::move(ch));
            document["channels"][c] = nullptr;
        }
        return show;
    }

    /// What needs the whole model and none of the text's tree (load_document has freed it).
    void finish(const show_model& show) {
        if (ok()) { // bounding the curves needs a show that is otherwise whole
            check_value_range(show);
        }
    }

private:
    // "audio": {"file": "voice.wav", "offset": 0}. The file itself is opened by whoever plays or
    // checks it (formats/audio): the loader only knows where it is.
    std::optional<audio_model> parse_audio(const json& j) {
        if (!j.is_object()) {
            error("/audio",
                  "\"audio\" must be an object like {\"file\": \"voice.wav\", \"offset\": 0}, found " + type_name(j));
            return std::nullopt;
        }
        check_fields(j, "/audio", {"file", "offset"});
        audio_model a;
        bool good = true;
        if (!j.contains("file")) {
            error("/audio", "missing \"file\": the audio file (WAV, FLAC, Ogg/Opus or MP3), relative to the show");
            good = false;
        } else if (!j["file"].is_string() || j["file"].get<std::string>().empty()) {
            error("/audio/file", "\"file\" must be a non-empty string");
            good = false;
        } else {
            a.file = j["file"].get<std::string>();
            if (a.file.find('\0') != std::string::npos) {
                error("/audio/file", "\"file\" must not contain a NUL character");
                good = false;
            }
            a.where = positions().value("/audio/file");
            const std::filesystem::path p(a.file);
            a.path = p.is_absolute() ? a.file : (std::filesystem::path(m_file).parent_path() / p).string();
        }
        if (j.contains("offset")) {
            if (auto v = number(j["offset"], "/audio/offset", "\"offset\"", -86400, 86400)) {
                a.offset = *v;
            } else {
                good = false;
            }
        }
        return good ? std::optional(a) : std::nullopt;
    }

    // Every value a show computes stays within ±max_curve_value (value_range.hpp), so the
    // fixed-point core samples it as double does.
    void check_value_range(const show_model& show) {
        for (const range_excess& x : values_beyond_range(show)) {
            const channel_model& ch = show.channels[x.channel];
            const std::string what =
                ch.type == core::channel_type::vec3 ? std::string("its ") + "xyz"[x.component] + " " : std::string();
            error("/channels/" + std::to_string(x.channel) + "/keys/" + std::to_string(x.key),
                  (x.extrapolation ? "the channel " + what + "reaches "
                                   : "between this key and the next the curve " + what + "reaches ") +
                      number_text(x.value) + ", beyond ±" + number_text(max_curve_value) +
                      ", the range every value of a show stays within (what keyrig's fixed-point core holds): " +
                      x.cause);
        }
    }

    // A quat channel made of four scalar channels (w, x, y, z) listed just before it in that
    // order: each component keeps its own curve and the four are normalised per sample — how
    // Blender evaluates quaternion rotations.
    channel_model parse_components_channel(const json& j, const std::string& ptr,
                                           const std::vector<channel_model>& before) {
        channel_model ch;
        check_fields(j, ptr, {"name", "type", "components", "description"});
        if (!j.contains("name") || !j["name"].is_string() || j["name"].get<std::string>().empty()) {
            error(j.contains("name") ? ptr + "/name" : ptr, "\"name\" must be a non-empty string");
        } else {
            ch.name = j["name"].get<std::string>();
        }
        if (!j.contains("type") || j["type"] != "quat") {
            error(j.contains("type") ? ptr + "/type" : ptr,
                  "a channel with \"components\" must have \"type\": \"quat\"");
            return ch;
        }
        ch.type = core::channel_type::quat;
        ch.mode = core::interp::components;
        const json& names = j["components"];
        const std::string cp = ptr + "/components";
        if (!names.is_array() || names.size() != 4) {
            error(cp, "\"components\" must name four scalar channels: [w, x, y, z]");
            return ch;
        }
        std::size_t first = before.size();
        for (std::size_t i = 0; i < 4; ++i) {
            const std::string ip = cp + "/" + std::to_string(i);
            if (!names[i].is_string()) {
                error(ip, "a component must be a channel name");
                return ch;
            }
            const std::string name = names[i].get<std::string>();
            const auto it =
                std::find_if(before.begin(), before.end(), [&](const channel_model& c) { return c.name == name; });
            if (it == before.end()) {
                error(ip, "no channel \"" + name + "\" before this one (the components come first)");
                return ch;
            }
            const auto index = static_cast<std::size_t>(it - before.begin());
            if (it->type != core::channel_type::scalar) {
                error(ip, "component \"" + name + "\" must be a scalar channel");
                return ch;
            }
            if (i == 0) {
                first = index;
            } else if (index != first + i) {
                error(ip, "the components must be four channels in a row, w, x, y, z: \"" + name +
                              "\" is not the channel after \"" + names[i - 1].get<std::string>() + "\"");
                return ch;
            }
        }
        if (first + 4 != before.size()) {
            error(cp, "the four component channels must come just before this channel");
            return ch;
        }
        ch.components_first = first;
        // Keys for the show's length and its key markers: the w component's times (not sampled).
        for (const key_model& k : before[first].keys) {
            key_model key;
            key.t = k.t;
            key.mode = core::interp::components;
            ch.keys.push_back(key);
        }
        return ch;
    }

    std::optional<ease_model> parse_ease(const json& j, const std::string& ptr) {
        if (!j.is_object()) {
            error(ptr,
                  "\"ease\" must be an object like {\"type\": \"back\", \"mode\": \"in_out\"}, found " + type_name(j));
            return std::nullopt;
        }
        check_fields(j, ptr, {"type", "mode", "back", "amplitude", "period", "style", "swing"});
        ease_model e;
        bool good = true;
        if (!j.contains("type")) {
            error(ptr, "missing \"type\": one of " + list_of(keys_of(ease_type_names)));
            good = false;
        } else if (auto t = name_in(j["type"], ptr + "/type", "ease type", ease_type_names, keys_of(ease_type_names))) {
            e.type = *t;
        } else {
            good = false;
        }
        if (j.contains("mode")) {
            if (auto m = name_in(j["mode"], ptr + "/mode", "ease mode", ease_mode_names, {"in", "out", "in_out"})) {
                e.mode = *m;
            } else {
                good = false;
            }
        }
        auto param = [&](const char* name, double& out, double lo, double hi) {
            if (j.contains(name)) {
                if (auto v = number(j[name], ptr + "/" + name, std::string("\"") + name + "\"", lo, hi)) {
                    out = *v;
                } else {
                    good = false;
                }
            }
        };
        // Blender allows any overshoot, amplitude and period; these bounds only keep keyrig's
        // fixed-point scaling (easing.hpp) finite. The curve itself must still stay within the
        // value range, which the range check says.
        param("back", e.back, -ease_parameter_limit, ease_parameter_limit);
        param("amplitude", e.amplitude, 0, ease_parameter_limit);
        param("period", e.period, -ease_parameter_limit, ease_parameter_limit);
        if (j.contains("period") && good && std::abs(e.period) < min_ease_period) {
            error(ptr + "/period", "\"period\" " + formats::exact_number_text(e.period) + " is too short: at least " +
                                       number_text(min_ease_period) +
                                       " of the segment either way (keyrig's fixed point forms 2π/period)");
            good = false;
        }
        if (j.contains("style")) {
            static const std::map<std::string_view, core::elastic_style> styles = {
                {"penner", core::elastic_style::penner}, {"blender", core::elastic_style::blender}};
            if (auto st = name_in(j["style"], ptr + "/style", "elastic style", styles, {"penner", "blender"})) {
                if (e.type != core::ease_type::elastic) {
                    error(ptr + "/style", "\"style\" is for elastic easing only");
                    good = false;
                }
                e.style = *st;
            } else {
                good = false;
            }
        }
        if (j.contains("swing")) {
            // Blender's own amplitude, in value units: the one form a segment without change
            // can take (an amplitude relative to the change means nothing there).
            if (e.style != core::elastic_style::blender) {
                error(ptr + "/swing", "\"swing\" is for Blender's elastic (\"style\": \"blender\")");
                good = false;
            } else if (j.contains("amplitude")) {
                error(ptr + "/swing", "give \"swing\" (in value units) or \"amplitude\" (× the change), not both");
                good = false;
            } else {
                param("swing", e.swing, 0, max_swing);
            }
        }
        return good ? std::optional(e) : std::nullopt;
    }

    channel_model parse_channel(const json& j, const std::string& ptr) {
        channel_model ch;
        if (!j.is_object()) {
            error(ptr, "a channel must be an object, found " + type_name(j));
            return ch;
        }
        check_fields(j, ptr, {"name", "type", "interp", "ease", "extrapolate", "handles", "keys", "description"});
        if (!j.contains("name")) {
            error(ptr, "missing \"name\"");
        } else if (!j["name"].is_string() || j["name"].get<std::string>().empty()) {
            error(ptr + "/name", "\"name\" must be a non-empty string");
        } else {
            ch.name = j["name"].get<std::string>();
            if (const auto why = formats::name_problem(ch.name)) {
                error(ptr + "/name", *why);
            }
        }
        bool type_known = false;
        if (!j.contains("type")) {
            error(ptr, "missing \"type\": scalar, vec3 or quat");
        } else {
            static const std::map<std::string_view, core::channel_type> types = {{"scalar", core::channel_type::scalar},
                                                                                 {"vec3", core::channel_type::vec3},
                                                                                 {"quat", core::channel_type::quat}};
            if (auto t = name_in(j["type"], ptr + "/type", "channel type", types, {"scalar", "vec3", "quat"})) {
                ch.type = *t;
                type_known = true;
            }
        }
        if (!type_known) {
            return ch;
        }
        const std::vector<std::string_view> allowed_interps = interps_for(ch.type);
        ch.mode = ch.type == core::channel_type::quat ? core::interp::slerp : core::interp::linear;
        if (j.contains("interp")) {
            if (auto m = name_in(j["interp"], ptr + "/interp",
                                 std::string("interp for a ") + type_word(ch.type) + " channel", interp_names,
                                 allowed_interps)) {
                ch.mode = *m;
            }
        }
        if (j.contains("handles")) {
            static const std::map<std::string_view, bool> styles = {{"auto_clamped", true}, {"auto", false}};
            if (auto clamped = name_in(j["handles"], ptr + "/handles", "automatic handle style", styles,
                                       {"auto_clamped", "auto"})) {
                if (ch.type != core::channel_type::scalar) {
                    error(ptr + "/handles", "\"handles\" is for scalar channels (Bézier handles)");
                } else {
                    ch.auto_clamped = *clamped;
                }
            }
        }
        if (j.contains("extrapolate")) {
            static const std::map<std::string_view, core::extrapolation> extends = {
                {"constant", core::extrapolation::constant}, {"linear", core::extrapolation::linear}};
            if (auto e =
                    name_in(j["extrapolate"], ptr + "/extrapolate", "extrapolation", extends, {"constant", "linear"})) {
                if (*e == core::extrapolation::linear && ch.type != core::channel_type::scalar) {
                    error(ptr + "/extrapolate",
                          "\"extrapolate\": \"linear\" is for scalar channels; vec3 and quat hold their end keys");
                } else if (*e == core::extrapolation::linear && ch.mode == core::interp::bezier_n) {
                    error(ptr + "/extrapolate", "\"extrapolate\": \"linear\" does not apply to a bezier_n channel");
                } else {
                    ch.extend = *e;
                }
            }
        }
        std::optional<ease_model> channel_ease;
        if (j.contains("ease")) {
            channel_ease = parse_ease(j["ease"], ptr + "/ease");
        }
        if (!j.contains("keys")) {
            error(ptr, "missing \"keys\": an array of keys");
            return ch;
        }
        const json& keys = j["keys"];
        if (!keys.is_array()) {
            error(ptr + "/keys", "\"keys\" must be an array, found " + type_name(keys));
            return ch;
        }
        if (keys.empty()) {
            error(ptr + "/keys", "a channel needs at least one key");
            return ch;
        }
        if (keys.size() > max_keys_per_channel) {
            error(ptr + "/keys", "a channel has at most " + std::to_string(max_keys_per_channel) + " keys, found " +
                                     std::to_string(keys.size()));
            return ch;
        }
        ch.keys.reserve(keys.size());
        if (ch.mode == core::interp::bezier_n &&
            (keys.size() < 2 || keys.size() > static_cast<std::size_t>(core::max_bezier_n))) {
            error(ptr + "/keys", "a bezier_n channel needs 2 to " + std::to_string(core::max_bezier_n) +
                                     " keys (its control points), found " + std::to_string(keys.size()));
        }
        std::optional<double> previous_t;
        for (std::size_t k = 0; k < keys.size(); ++k) {
            const std::string kp = ptr + "/keys/" + std::to_string(k);
            key_model key = parse_key(keys[k], kp, ch, allowed_interps, channel_ease);
            if (keys[k].is_object() && keys[k].contains("t") && keys[k]["t"].is_number()) {
                if (previous_t && !(key.t > *previous_t)) {
                    error(kp + "/t", "key times must increase strictly: " + number_text(key.t) +
                                         (key.t == *previous_t ? " repeats" : " comes after") + " the previous key's " +
                                         number_text(*previous_t));
                } else if (previous_t && core::micros_from_seconds(key.t) == core::micros_from_seconds(*previous_t)) {
                    error(kp + "/t", "key times must be at least 1 µs apart (keyrig's time resolution)");
                }
                previous_t = key.t;
            }
            ch.keys.push_back(key);
        }
        if (ch.type != core::channel_type::scalar) {
            for (std::size_t k = 0; k < ch.keys.size(); ++k) {
                if (ch.keys[k].mode == core::interp::ease && ch.keys[k].ease.style == core::elastic_style::blender) {
                    error(ptr + "/keys/" + std::to_string(k) + "/ease/style",
                          "Blender's elastic (\"style\": \"blender\") is for scalar channels");
                    break;
                }
            }
        }
        if (ch.type == core::channel_type::scalar) {
            resolve_swings(ch);
        }
        compute_auto_handles(ch);
        return ch;
    }

    // A "swing" is Blender's amplitude in value units: relative to its segment's change it is
    // keyrig's amplitude; on a segment without change it makes the curve swing about the key
    // (style blender_swing, easing.hpp).
    static void resolve_swings(channel_model& ch) {
        for (std::size_t k = 0; k + 1 < ch.keys.size(); ++k) { // the last key starts no segment
            ease_model& e = ch.keys[k].ease;
            if (e.swing < 0 || ch.keys[k].mode != core::interp::ease) {
                continue;
            }
            resolve_swing(e, std::abs(ch.keys[k + 1].v[0] - ch.keys[k].v[0]));
        }
    }
    static void resolve_swing(ease_model& e, double change) {
        if (change == 0 || e.swing / change > ease_parameter_limit) {
            // No change, or one under a millionth of the swing (two keys Blender keyed a float's
            // rounding apart): the swing about the key, off Blender's curve by at most twice the
            // change — a millionth of the swing's size — where an amplitude relative to the change
            // would leave keyrig's range.
            e.style = core::elastic_style::blender_swing;
            e.amplitude = e.swing;
        } else {
            e.amplitude = e.swing / change;
        }
    }

    key_model parse_key(const json& j, const std::string& ptr, const channel_model& ch,
                        const std::vector<std::string_view>& allowed_interps,
                        const std::optional<ease_model>& channel_ease) {
        key_model key;
        key.mode = ch.mode;
        if (!j.is_object()) {
            error(ptr, "a key must be an object like {\"t\": 0, \"v\": 1}, found " + type_name(j));
            return key;
        }
        const bool is_quat = ch.type == core::channel_type::quat;
        if (ch.type != core::channel_type::scalar) {
            for (const char* handle : {"in", "out"}) {
                if (j.contains(handle)) {
                    error_at_name(ptr + "/" + handle, std::string("Bézier handles (\"") + handle +
                                                          "\") belong to scalar channels; a " + type_word(ch.type) +
                                                          " channel has none");
                }
            }
        }
        if (is_quat) {
            check_fields(j, ptr, {"t", "q", "euler", "axis_angle", "interp", "in", "out"});
        } else if (ch.type == core::channel_type::vec3) {
            check_fields(j, ptr, {"t", "v", "interp", "ease", "in", "out"});
        } else {
            check_fields(j, ptr, {"t", "v", "interp", "ease", "in", "out"});
        }
        if (!j.contains("t")) {
            error(ptr, "missing \"t\": the key's time in seconds");
        } else if (auto t = number(j["t"], ptr + "/t", "\"t\"", 0, max_time_seconds)) {
            key.t = *t;
        }
        if (j.contains("interp")) {
            if (ch.mode == core::interp::bezier_n) {
                error(ptr + "/interp", "keys of a bezier_n channel are control points of one curve and take no interp");
            } else if (auto m = name_in(j["interp"], ptr + "/interp",
                                        std::string("interp for a ") + type_word(ch.type) + " channel", interp_names,
                                        allowed_interps)) {
                if (*m == core::interp::bezier_n) {
                    error(ptr + "/interp", "bezier_n applies to a whole channel; set it as the channel's interp");
                } else {
                    key.mode = *m;
                }
            }
        }
        if (!is_quat) {
            if (j.contains("ease")) {
                if (auto e = parse_ease(j["ease"], ptr + "/ease")) {
                    key.ease = *e;
                }
            } else if (channel_ease) {
                key.ease = *channel_ease;
            } else if (key.mode == core::interp::ease) {
                error(ptr, "interp \"ease\" needs an \"ease\" object here or on the channel, e.g. "
                           "{\"type\": \"cubic\", \"mode\": \"in_out\"}");
            }
        }
        switch (ch.type) {
        case core::channel_type::scalar:
            if (!j.contains("v")) {
                error(ptr, "missing \"v\": the key's value");
            } else if (auto v = number(j["v"], ptr + "/v", "\"v\"", -max_abs_value, max_abs_value)) {
                key.v[0] = *v;
            }
            if (j.contains("out")) {
                if (auto h =
                        numbers<2>(j["out"], ptr + "/out", "\"out\" handle [dt, dv]", -max_abs_value, max_abs_value)) {
                    if ((*h)[0] < 0) {
                        error(ptr + "/out/0",
                              "an out handle points forward in time: dt must be ≥ 0, found " + number_text((*h)[0]));
                    } else if ((*h)[0] > max_time_seconds) {
                        error(ptr + "/out/0", "handle dt is longer than a show can be");
                    }
                    key.out = *h;
                    key.auto_out = false;
                }
            }
            if (j.contains("in")) {
                if (auto h =
                        numbers<2>(j["in"], ptr + "/in", "\"in\" handle [dt, dv]", -max_abs_value, max_abs_value)) {
                    if ((*h)[0] > 0) {
                        error(ptr + "/in/0",
                              "an in handle points back in time: dt must be ≤ 0, found " + number_text((*h)[0]));
                    }
                    key.in = *h;
                    key.auto_in = false;
                }
            }
            break;
        case core::channel_type::vec3:
            if (!j.contains("v")) {
                error(ptr, "missing \"v\": the key's value [x, y, z]");
            } else if (auto v = numbers<3>(j["v"], ptr + "/v", "\"v\"", -max_abs_value, max_abs_value)) {
                key.v = *v;
            }
            break;
        case core::channel_type::quat: parse_rotation(j, ptr, key); break;
        }
        return key;
    }

    void parse_rotation(const json& j, const std::string& ptr, key_model& key) {
        const int forms = static_cast<int>(j.contains("q")) + static_cast<int>(j.contains("euler")) +
                          static_cast<int>(j.contains("axis_angle"));
        if (forms != 1) {
            error(ptr, forms == 0 ? "missing rotation: give one of \"q\", \"euler\" or \"axis_angle\""
                                  : "give only one of \"q\", \"euler\" and \"axis_angle\"");
            return;
        }
        if (j.contains("q")) {
            if (auto q = numbers<4>(j["q"], ptr + "/q", "\"q\" [w, x, y, z]", -1e6, 1e6)) {
                const double n =
                    std::sqrt((*q)[0] * (*q)[0] + (*q)[1] * (*q)[1] + (*q)[2] * (*q)[2] + (*q)[3] * (*q)[3]);
                if (!(n > 1e-9)) {
                    error(ptr + "/q", "a quaternion of zero norm is no rotation");
                    return;
                }
                key.q = {(*q)[0] / n, (*q)[1] / n, (*q)[2] / n, (*q)[3] / n};
            }
            return;
        }
        const bool euler = j.contains("euler");
        const std::string rp = ptr + (euler ? "/euler" : "/axis_angle");
        const json& r = euler ? j["euler"] : j["axis_angle"];
        if (!r.is_object()) {
            error(rp, euler ? "\"euler\" must be an object like {\"order\": \"ZYX\", \"deg\": [30, 10, 0]}"
                            : "\"axis_angle\" must be an object like {\"axis\": [0, 0, 1], \"deg\": 45}");
            return;
        }
        check_fields(r, rp,
                     euler ? std::vector<std::string_view>{"order", "deg", "rad"}
                           : std::vector<std::string_view>{"axis", "deg", "rad"});
        if (r.contains("deg") == r.contains("rad")) {
            error(rp, "give the angle" + std::string(euler ? "s" : "") + " as exactly one of \"deg\" and \"rad\"");
            return;
        }
        const bool degrees = r.contains("deg");
        const double unit = degrees ? deg : 1.0;
        const double limit = degrees ? 36000.0 : 36000.0 * deg;
        core::quat<double> q;
        if (euler) {
            core::euler_order order{};
            if (!r.contains("order")) {
                error(rp, "missing \"order\", e.g. \"ZYX\" (yaw, pitch, roll)");
                return;
            }
            if (!r["order"].is_string() || !core::parse_euler_order(r["order"].get<std::string>().c_str(), order)) {
                error(rp + "/order", "unknown Euler order " + r["order"].dump() +
                                         "; expected one of XYZ XZY YXZ YZX ZXY ZYX XYX XZX YXY YZY ZXZ ZYZ");
                return;
            }
            const auto a = numbers<3>(degrees ? r["deg"] : r["rad"], rp + (degrees ? "/deg" : "/rad"), "Euler angles",
                                      -limit, limit);
            if (!a) {
                return;
            }
            q = core::from_euler(order, core::vec3<double>{(*a)[0] * unit, (*a)[1] * unit, (*a)[2] * unit});
        } else {
            if (!r.contains("axis")) {
                error(rp, "missing \"axis\": [x, y, z]");
                return;
            }
            const auto axis = numbers<3>(r["axis"], rp + "/axis", "\"axis\"", -1e6, 1e6);
            const auto angle =
                number(degrees ? r["deg"] : r["rad"], rp + (degrees ? "/deg" : "/rad"), "the angle", -limit, limit);
            if (!axis || !angle) {
                return;
            }
            const core::vec3<double> a{(*axis)[0], (*axis)[1], (*axis)[2]};
            if (!(core::length(a) > 1e-9)) {
                error(rp + "/axis", "the rotation axis must not be zero");
                return;
            }
            q = core::from_axis_angle(a, *angle * unit);
        }
        key.q = {q.w, q.x, q.y, q.z};
    }
};

} // namespace

show_load_result load_show_text(std::string_view text, const std::string& file_name) {
    show_load_result result;
    load_document<show_model, show_parser>(text, file_name, result.show, result.problems);
    return result;
}

show_load_result load_show_file(const std::string& path) {
    show_load_result result;
    const std::optional<std::string> text = read_document_file(path, max_show_file_bytes, "show", result.problems);
    return text ? load_show_text(*text, path) : result;
}

} // namespace kr::show
