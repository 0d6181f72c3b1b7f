// keyrig jaw AUDIO -o SHOW: a jaw track from a voice recording (formats/audio/jaw_from_voice.hpp),
// written as a show with one scalar channel and the recording as its audio.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

#include "kr/cli/commands.hpp"
#include "kr/formats/audio/audio_file.hpp"
#include "kr/formats/audio/jaw_from_voice.hpp"
#include "kr/formats/json/json_checker.hpp"
#include "kr/formats/show/show_loader.hpp"

namespace kr::cli {
namespace {

struct jaw_cli_options {
    std::string audio;
    std::string out;
    std::string channel = "jaw";
    double min = 0, max = 1;
    double attack_ms = 15, release_ms = 80;
};

int run_jaw(const jaw_cli_options& o) {
    auto fail = [](const std::string& message) {
        std::cerr << "keyrig jaw: " << message << "\n";
        return exit_bad_input;
    };
    if (!(o.min < o.max) || std::abs(o.min) > 30000 || std::abs(o.max) > 30000) {
        return fail("--min must be below --max, both within ±30000");
    }
    if (!(o.attack_ms >= 1 && o.attack_ms <= 1000 && o.release_ms >= 1 && o.release_ms <= 5000)) {
        return fail("--attack-ms must be 1…1000 and --release-ms 1…5000");
    }
    if (o.channel.empty() || o.channel.find_first_of(",\"\n\r") != std::string::npos) {
        return fail("--channel must be a name without commas, quotes or line breaks");
    }
    auto opened = formats::audio_file::open(o.audio);
    if (auto* why = std::get_if<std::string>(&opened)) {
        return fail("cannot open the audio \"" + o.audio + "\": " + *why);
    }
    formats::audio_file& file = std::get<formats::audio_file>(opened);
    const formats::audio_info info = file.info();
    // Mono: the channels' mean.
    std::vector<float> mono;
    std::vector<float> block(static_cast<std::size_t>(4096 * info.channels));
    while (true) {
        const std::int64_t n = file.read(block.data(), 4096);
        if (n <= 0) {
            break;
        }
        for (std::int64_t i = 0; i < n; ++i) {
            float sum = 0;
            for (int c = 0; c < info.channels; ++c) {
                sum += block[static_cast<std::size_t>(i * info.channels + c)];
            }
            mono.push_back(sum / static_cast<float>(info.channels));
        }
    }
    if (const std::string e = file.error(); !e.empty() || mono.empty()) {
        return fail("the audio \"" + o.audio + "\" cannot be decoded" + (e.empty() ? ": no samples" : ": " + e));
    }
    formats::jaw_options jo;
    jo.attack_ms = o.attack_ms;
    jo.release_ms = o.release_ms;
    const std::vector<formats::jaw_key> keys = formats::jaw_from_voice(mono, info.sample_rate, jo);

    namespace fs = std::filesystem;
    const fs::path out_dir = fs::absolute(o.out).parent_path();
    const std::string audio_ref = fs::relative(fs::absolute(o.audio), out_dir).generic_string();
    nlohmann::ordered_json show;
    show["keyrig"] = 1;
    show["name"] = "jaw from " + fs::path(o.audio).filename().string();
    show["description"] = "Made by keyrig jaw from the voice in " + fs::path(o.audio).filename().string() +
                          " (attack " + formats::number_text(o.attack_ms) + " ms, release " +
                          formats::number_text(o.release_ms) + " ms)";
    show["audio"] = {{"file", audio_ref}, {"offset", 0}};
    nlohmann::ordered_json ch;
    ch["name"] = o.channel;
    ch["type"] = "scalar";
    ch["interp"] = "bezier";
    ch["keys"] = nlohmann::ordered_json::array();
    for (const formats::jaw_key& k : keys) {
        const double v = o.min + k.open * (o.max - o.min);
        ch["keys"].push_back({{"t", std::round(k.t * 1e6) / 1e6}, {"v", std::round(v * 1e4) / 1e4}});
    }
    show["channels"] = nlohmann::ordered_json::array({ch});
    const std::string text = show.dump(2) + "\n";
    // What is written must load: the same checks as any show (nothing half-written).
    if (const auto r = show::load_show_text(text, o.out); !r.show) {
        report_problems(r.problems);
        return exit_internal_error;
    }
    const std::string tmp = o.out + ".tmp";
    {
        std::ofstream f(tmp, std::ios::binary);
        f << text;
        if (!f) {
            return fail("cannot write \"" + o.out + "\"");
        }
    }
    std::error_code ec;
    fs::rename(tmp, o.out, ec);
    if (ec) {
        fs::remove(tmp, ec);
        return fail("cannot write \"" + o.out + "\"");
    }
    const double seconds = info.seconds();
    std::cout << o.out << ": " << keys.size() << " keys for " << formats::number_text(seconds) << " s of " << o.audio
              << " (" << formats::number_text(seconds > 0 ? static_cast<double>(keys.size()) / seconds : 0)
              << " per second), channel \"" << o.channel << "\" from " << formats::number_text(o.min) << " (closed) to "
              << formats::number_text(o.max) << " (open)\n";
    return exit_ok;
}

} // namespace

void add_jaw_command(CLI::App& app, std::function<int()>& run) {
    auto o = std::make_shared<jaw_cli_options>();
    CLI::App* cmd = app.add_subcommand("jaw", "Make a jaw track (a show with the recording as its audio) from a voice");
    cmd->add_option("AUDIO", o->audio, "The voice: WAV, FLAC, Ogg or MP3")->required();
    cmd->add_option("-o,--out", o->out, "The show file to write")->required();
    cmd->add_option("--channel", o->channel, "The channel's name (default jaw)");
    cmd->add_option("--min", o->min, "The value of the closed jaw (default 0)");
    cmd->add_option("--max", o->max, "The value of the open jaw (default 1)");
    cmd->add_option("--attack-ms", o->attack_ms, "How fast the jaw follows the voice's rise (default 15)");
    cmd->add_option("--release-ms", o->release_ms, "How fast it falls back (default 80)");
    cmd->callback([&run, o] { run = [o] { return run_jaw(*o); }; });
}

} // namespace kr::cli
