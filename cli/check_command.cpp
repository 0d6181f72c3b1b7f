#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "kr/cli/commands.hpp"
#if defined(KR_HAVE_AUDIO)
#include "kr/formats/audio/audio_file.hpp"
#endif
#include "kr/formats/json/json_checker.hpp"
#include "kr/formats/json/json_positions.hpp"
#include "kr/formats/rig/rig_loader.hpp"
#include "kr/formats/show/curve_checks.hpp"
#include "kr/formats/show/show_loader.hpp"

namespace kr::cli {

void add_check_command(CLI::App& app, std::function<int()>& run) {
    auto file = std::make_shared<std::string>();
    auto rig_file = std::make_shared<std::string>();
    CLI::App* cmd = app.add_subcommand("check", "Validate a show file (and a rig with it) and report every problem");
    cmd->add_option("SHOW", *file, "Show file (JSON)")->required();
    cmd->add_option("--rig", *rig_file, "Rig file (JSON): checked alone and against the show");
    cmd->callback([&run, file, rig_file] {
        run = [file, rig_file] {
            const rig::show_and_rig loaded = rig::load_show_and_rig(*file, *rig_file);
            if (report_problems(loaded.problems)) {
                return exit_bad_input;
            }
            const show::show_load_result& r = loaded.show;
            const std::size_t outputs = loaded.rig.rig ? loaded.rig.rig->outputs.size() : 0;
            std::size_t keys = 0;
            double end = 0;
            for (const auto& ch : r.show->channels) {
                keys += ch.keys.size();
                end = std::max(end, ch.keys.back().t);
            }
            std::string audio_line;
            if (r.show->audio) {
#if defined(KR_HAVE_AUDIO)
                const auto checked = formats::check_show_audio(*r.show->audio, *file);
                if (const auto* d = std::get_if<formats::diagnostic>(&checked)) {
                    report_problems({*d});
                    return exit_bad_input;
                }
                const formats::audio_info& a = std::get<formats::audio_info>(checked);
                std::ostringstream line;
                line << r.show->audio->file << ": ok: " << a.seconds() << " s, " << a.sample_rate << " Hz, "
                     << a.channels << (a.channels == 1 ? " channel" : " channels") << " (" << a.format
                     << "), starting at " << r.show->audio->offset << " s of show time\n";
                audio_line = line.str();
#else
                audio_line =
                    r.show->audio->file + ": not opened (this keyrig was built without audio: -DKEYRIG_AUDIO=OFF)\n";
#endif
            }
            std::cout << *file << ": ok: " << r.show->channels.size() << " channels, " << keys << " keys, last key at "
                      << end << " s\n"
                      << audio_line;
            if (!rig_file->empty()) {
                std::cout << *rig_file << ": ok: " << outputs << " outputs\n";
            }
            // Advice (exit 0): Catmull-Rom segments that swing far past their keys.
            const auto swings = show::catmull_rom_overshoots(*r.show);
            if (!swings.empty()) {
                std::ifstream in(*file, std::ios::binary);
                std::ostringstream read;
                read << in.rdbuf();
                const std::string text = read.str(); // json_positions keeps a view of it
                const formats::json_positions positions(text);
                std::vector<formats::diagnostic> warnings;
                for (const show::curve_overshoot& o : swings) {
                    formats::diagnostic d;
                    d.file = *file;
                    d.pointer = "/channels/" + std::to_string(o.channel) + "/keys/" + std::to_string(o.key);
                    d.message = "warning: Catmull-Rom goes " + formats::number_text(o.beyond) +
                                " past its keys here (" +
                                std::to_string(static_cast<int>(100 * o.beyond / o.range + 0.5)) +
                                " % of the channel's range): unevenly spaced keys make it swing; \"interp\": "
                                "\"monotone\" or \"bezier\" stays within them";
                    warnings.push_back(std::move(d));
                }
                formats::resolve_positions(positions, warnings); // one walk of the text for all
                for (const formats::diagnostic& d : warnings) {
                    std::cerr << d.to_string() << "\n";
                }
            }
            return exit_ok;
        };
    });
}

} // namespace kr::cli
