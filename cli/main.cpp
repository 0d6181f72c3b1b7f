// keyrig: the command line. See docs/cli.md.
#include <cstdio>
#include <functional>
#include <iostream>

#include "kr/cli/commands.hpp"

int main(int argc, char** argv) {
    CLI::App app{"keyrig: real-time keyframe animation for servos, LEDs and valves"};
    app.require_subcommand(1);
    app.set_version_flag("--version", std::string("keyrig ") + kr::cli::keyrig_version);
    std::function<int()> run;
    kr::cli::add_check_command(app, run);
    kr::cli::add_sample_command(app, run);
    kr::cli::add_compile_command(app, run);
    kr::cli::add_play_command(app, run);
    kr::cli::add_sim_command(app, run);
#if defined(KR_HAVE_AUDIO)
    kr::cli::add_jaw_command(app, run);
#endif
#if defined(KR_HAVE_MQTT)
    kr::cli::add_serve_command(app, run);
#endif
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        // CLI11 says "A subcommand is required" for a misspelt one too: name it, and what exists.
        if (argc > 1 && argv[1][0] != '-' && app.get_subcommands().empty()) {
            std::string known;
            for (const CLI::App* sub : app.get_subcommands({})) {
                known += (known.empty() ? "" : ", ") + sub->get_name();
            }
            std::cerr << "keyrig: unknown command \"" << argv[1] << "\"; the commands are " << known
                      << "\n(run 'keyrig --help' for usage)\n";
            return kr::cli::exit_bad_input;
        }
        std::cerr << "keyrig: " << e.what() << "\n(run 'keyrig --help' for usage)\n";
        return kr::cli::exit_bad_input;
    }
    try {
        return run ? run() : kr::cli::exit_bad_input;
    } catch (const std::exception& e) {
        // Loaders report problems as diagnostics; this is only a last line of defence.
        std::cerr << "keyrig: internal error: " << e.what() << "\n";
        return kr::cli::exit_internal_error;
    }
}
