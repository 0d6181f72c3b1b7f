// Google Benchmark's console table, then each benchmark's time as a ratio of its baseline from
// the same run (absolute nanoseconds depend on the machine; ratios mostly do not).
#pragma once

#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace kr::bench {

struct comparison {
    std::string subject;
    std::string baseline;
    std::string goal{}; ///< e.g. "<= 0.75x", or empty
};

class ratio_reporter : public benchmark::ConsoleReporter {
public:
    explicit ratio_reporter(std::vector<comparison> comparisons) : m_comparisons(std::move(comparisons)) {}

    void ReportRuns(const std::vector<Run>& runs) override {
        ConsoleReporter::ReportRuns(runs);
        for (const Run& r : runs) {
            if (r.run_type != Run::RT_Iteration || r.iterations <= 0) {
                continue;
            }
            double ns = r.GetAdjustedRealTime();
            const auto items = r.counters.find("items_per_second");
            if (items != r.counters.end() && items->second.value > 0) {
                ns = 1e9 / items->second.value; // per item (e.g. per channel-sample)
            }
            m_ns[r.run_name.function_name] = ns;
        }
    }

    void Finalize() override {
        ConsoleReporter::Finalize();
        std::printf("\n%-32s %9s   %-32s %9s   %7s  %s\n", "operation", "ns/item", "baseline", "ns/item", "ratio", "goal");
        for (const comparison& c : m_comparisons) {
            const auto s = m_ns.find(c.subject);
            const auto b = m_ns.find(c.baseline);
            if (s == m_ns.end() || b == m_ns.end() || b->second <= 0) {
                continue;
            }
            std::printf("%-32s %9.3f   %-32s %9.3f   %6.2fx  %s\n", c.subject.c_str(), s->second, c.baseline.c_str(),
                        b->second, s->second / b->second, c.goal.c_str());
        }
    }

    /// ns per item of a finished benchmark, or a negative value.
    [[nodiscard]] double ns_of(const std::string& name) const {
        const auto it = m_ns.find(name);
        return it == m_ns.end() ? -1 : it->second;
    }

private:
    std::vector<comparison> m_comparisons;
    std::map<std::string, double> m_ns;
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
