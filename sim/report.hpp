// What keyrig sim writes for people besides trace.csv (streamed while it runs: trace_recorder.hpp):
// report.html (one self-contained file, no scripts, no network: inline SVG plots and a summary
// table) and the same plots as SVG files for a terminal or a pull request.
#pragma once

#include <string>
#include <vector>

#include "kr/formats/show/show_model.hpp"
#include "kr/sim/sim_run.hpp"

namespace kr::sim {

/// A span of points [first, last] where something was flagged.
struct tick_span {
    std::size_t first = 0, last = 0;
};

/// Points (sim_result::stride ticks each) where the modelled actuator was further than its
/// threshold from the envelope's output in one of their ticks.
[[nodiscard]] std::vector<tick_span> tracking_spans(const axis_trace& axis);
/// Points where a limit changed the output in one of their ticks.
[[nodiscard]] std::vector<tick_span> limit_spans(const axis_trace& axis);

/// The loudness of the show's audio over its own time: the peak |sample| (0…1) of each step.
struct audio_envelope {
    double offset_s = 0; ///< show time of the audio's first sample
    double step_s = 0.01;
    std::vector<float> peak;
    std::string file;    ///< as the show names it
};

/// report.html and plots/<output>.svg in `dir`; returns the paths written. With `audio`, the
/// first plot is the audio's envelope as the play heard it (by each tick's show time).
std::vector<std::string> write_report(const sim_result& r, const show::show_model& show, const std::string& show_name,
                                      const std::string& dir, const audio_envelope* audio = nullptr);

} // namespace kr::sim
