#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "show_loader.hpp"

namespace kr::cli {

void add_check_command(CLI::App& app, std::function<int()>& run) {
    auto file = std::make_shared<std::string>();
    CLI::App* cmd = app.add_subcommand("check", "Validate a show file and report every problem");
    cmd->add_option("SHOW", *file, "Show file (JSON)")->required();
    cmd->callback([&run, file] {
        run = [file] {
            const show::load_result r = show::load_show_file(*file);
            for (const auto& p : r.problems) {
                std::cerr << p.to_string() << "\n";
            }
            if (!r.show) {
                std::cerr << *file << ": " << r.problems.size() << " problem" << (r.problems.size() == 1 ? "" : "s")
                          << "\n";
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
            return exit_ok;
        };
    });
}

} // namespace kr::cli
