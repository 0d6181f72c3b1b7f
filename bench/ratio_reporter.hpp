// Google Benchmark's console table, then each benchmark's time as a ratio of its baseline from
// the same run (absolute nanoseconds depend on the machine; ratios mostly do not).
#pragma once

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace kr::bench {

struct comparison {
    std::string subject;
    std::string baseline;
    double max_ratio = 0; ///< the goal subject/baseline ≤ max_ratio (0: none)
    double max_ns = 0;    ///< the goal ns per item ≤ max_ns, an absolute goal (0: none)
};

class ratio_reporter : public benchmark::ConsoleReporter {
public:
    explicit ratio_reporter(std::vector<comparison> comparisons) : m_comparisons(std::move(comparisons)) {}

    void ReportRuns(const std::vector<Run>& runs) override {
        ConsoleReporter::ReportRuns(runs);
        for (const Run& r : runs) {
            // Each repetition, or (with --benchmark_report_aggregates_only) their median.
            const bool median = r.run_type == Run::RT_Aggregate && r.aggregate_name == "median";
            if (!(r.run_type == Run::RT_Iteration && r.iterations > 0) && !median) {
                continue;
            }
            double ns = r.GetAdjustedRealTime();
            const auto items = r.counters.find("items_per_second");
            if (items != r.counters.end() && items->second.value > 0) {
                ns = 1e9 / items->second.value; // per item (e.g. per channel-sample)
            }
            (median ? m_median : m_ns)[r.run_name.function_name].push_back(ns);
        }
    }

    void Finalize() override {
        ConsoleReporter::Finalize();
        std::printf("\n%-32s %9s   %-32s %9s   %7s  %s\n", "operation", "ns/item", "baseline", "ns/item", "ratio",
                    "goal");
        for (const comparison& c : m_comparisons) {
            const double s = ns_of(c.subject), b = ns_of(c.baseline);
            if (s <= 0 || b <= 0) {
                continue;
            }
            const double ratio = s / b;
            std::string goal;
            if (c.max_ratio > 0) {
                goal = "ratio <= " + std::to_string(c.max_ratio).substr(0, 4) +
                       (ratio <= c.max_ratio ? ": met" : ": NOT met");
            }
            if (c.max_ns > 0) {
                goal = "ns/item <= " + std::to_string(c.max_ns).substr(0, 4) + (s <= c.max_ns ? ": met" : ": NOT met");
            }
            std::printf("%-32s %9.3f   %-32s %9.3f   %6.2fx  %s\n", c.subject.c_str(), s, c.baseline.c_str(), b, ratio,
                        goal.c_str());
        }
        std::printf("(the median of the repetitions where --benchmark_repetitions is given)\n");
    }

    /// ns per item of a finished benchmark (the median of its repetitions), or a negative value.
    [[nodiscard]] double ns_of(const std::string& name) const {
        if (const auto m = m_median.find(name); m != m_median.end() && !m->second.empty()) {
            return m->second.back();
        }
        const auto it = m_ns.find(name);
        if (it == m_ns.end() || it->second.empty()) {
            return -1;
        }
        std::vector<double> v = it->second;
        std::sort(v.begin(), v.end());
        return v.size() % 2 ? v[v.size() / 2] : (v[v.size() / 2 - 1] + v[v.size() / 2]) / 2;
    }

private:
    std::vector<comparison> m_comparisons;
    std::map<std::string, std::vector<double>> m_ns;     ///< per repetition
    std::map<std::string, std::vector<double>> m_median; ///< Google Benchmark's own median
};

/// Runs the registered benchmarks and prints the ratio table.
inline int run_with_ratios(int argc, char** argv, std::vector<comparison> comparisons) {
    benchmark::Initialize(&argc, argv);
    ratio_reporter reporter(std::move(comparisons));
    benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::Shutdown();
    return 0;
}

} // namespace kr::bench
