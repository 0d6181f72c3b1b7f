// keyrig compile: a show — and with --rig, the rig — as constant C++ arrays for a
// microcontroller's flash (firmware/tables): the fixed-point clip exactly as the loader prepares
// it, and the player's rig tables exactly as `keyrig sim --numeric fixed` builds them.
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include "kr/cli/commands.hpp"
#include "kr/firmware/tables/cpp_text.hpp"
#include "kr/firmware/tables/firmware_header.hpp"
#include "kr/formats/rig/rig_loader.hpp"

namespace kr::cli {

std::vector<formats::diagnostic> fixed_point_diagnostics(const std::vector<player::table_problem>& problems,
                                                         const std::string& rig_text, const std::string& rig_file) {
    std::vector<formats::diagnostic> out;
    if (problems.empty()) {
        return out;
    }
    const formats::json_positions positions(rig_text);
    for (const player::table_problem& p : problems) {
        formats::diagnostic d;
        d.file = rig_file;
        d.pointer = p.pointer;
        d.message = p.message;
        out.push_back(d);
    }
    formats::resolve_positions(positions, out);
    return out;
}

void add_compile_command(CLI::App& app, std::function<int()>& run) {
    struct options {
        std::string show;
        std::string rig;
        std::string output;
        std::string name = "keyrig_clip";
        bool no_fits = false;
    };
    auto o = std::make_shared<options>();
    CLI::App* cmd = app.add_subcommand(
        "compile", "Write a show (and with --rig its rig) as constant C++ arrays (fixed point) for a firmware image");
    cmd->add_option("SHOW", o->show, "Show file (JSON)")->required();
    cmd->add_option("--rig", o->rig, "Rig file (JSON): also write the player's rig tables");
    cmd->add_option("-o,--output", o->output, "Header to write, e.g. clip.hpp")->required();
    cmd->add_option("--namespace", o->name, "C++ namespace of the arrays (default keyrig_clip)");
    cmd->add_flag("--no-fits", o->no_fits,
                  "Leave out the certified fits: smaller tables for a flash-tight part, every segment sampled "
                  "exactly (slower); match it with `keyrig sim --no-fits`");
    cmd->callback([&run, o] {
        run = [o] {
            if (!tables::valid_identifier(o->name)) {
                std::cerr << "keyrig compile: --namespace must be a C++ identifier, got \"" << o->name << "\"\n";
                return exit_bad_input;
            }
            const rig::show_and_rig loaded = rig::load_show_and_rig(o->show, o->rig);
            if (report_problems(loaded.problems, "nothing was written")) {
                return exit_bad_input;
            }
            const rig::rig_model* rig = loaded.rig.rig ? &*loaded.rig.rig : nullptr;
            const std::string sources = o->show + (rig != nullptr ? " and " + o->rig : std::string());
            const tables::firmware_header header =
                tables::write_firmware_header(*loaded.show.show, rig, o->name, sources, {!o->no_fits});
            if (report_problems(fixed_point_diagnostics(header.problems, loaded.rig.text, o->rig),
                                "nothing was written")) {
                return exit_bad_input;
            }
            std::ofstream out(o->output, std::ios::binary);
            out << header.text;
            if (!out) {
                std::cerr << "keyrig compile: cannot write " << o->output << "\n";
                return exit_bad_input;
            }
            return exit_ok;
        };
    });
}

} // namespace kr::cli
