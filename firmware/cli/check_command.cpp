#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "rig_loader.hpp"
#include "show_loader.hpp"

namespace kr::cli {

void add_check_command(CLI::App& app, std::function<int()>& run) {
    auto file = std::make_shared<std::string>();
    auto rig_file = std::make_shared<std::string>();
    CLI::App* cmd = app.add_subcommand("check", "Validate a show file (and a rig with it) and report every problem");
    cmd->add_option("SHOW", *file, "Show file (JSON)")->required();
    cmd->add_option("--rig", *rig_file, "Rig file (JSON): checked alone and against the show");
    cmd->callback([&run, file, rig_file] {
        run = [file, rig_file] {
            const show::load_result r = show::load_show_file(*file);
            std::vector<show::diagnostic> problems = r.problems;
            std::size_t outputs = 0;
            if (!rig_file->empty()) {
                const rig::load_result rr = rig::load_rig_file(*rig_file);
                problems.insert(problems.end(), rr.problems.begin(), rr.problems.end());
                if (rr.rig && r.show) {
                    const auto cross = rig::check_rig_against_show(*rr.rig, *r.show, rr.text, *rig_file);
                    problems.insert(problems.end(), cross.begin(), cross.end());
                }
                outputs = rr.rig ? rr.rig->outputs.size() : 0;
            }
            for (const auto& p : problems) {
                std::cerr << p.to_string() << "\n";
            }
            if (!problems.empty()) {
                std::cerr << problems.size() << " problem" << (problems.size() == 1 ? "" : "s") << "\n";
                return exit_bad_input;
            }
            std::size_t keys = 0;
            double end = 0;
            for (const auto& ch : r.show->channels) {
                keys += ch.keys.size();
                end = std::max(end, ch.keys.back().t);
            }
            std::cout << *file << ": ok: " << r.show->channels.size() << " channels, " << keys
                      << " keys, last key at " << end << " s\n";
            if (!rig_file->empty()) {
                std::cout << *rig_file << ": ok: " << outputs << " outputs\n";
            }
            return exit_ok;
        };
    });
}

} // namespace kr::cli
