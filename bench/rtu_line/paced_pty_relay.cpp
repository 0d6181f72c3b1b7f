// A serial line at its baud rate between two pseudo-terminals. A socat pty pair moves bytes as
// fast as the kernel can, so Modbus RTU over it says nothing about speed; this relay delivers
// each byte one character time (10 bits at 8N1) after the previous one in its direction — as a
// UART would put it on the wire, the receiver getting it when its stop bit ends — so a request
// and its reply take the time they take on a real RS-485 line.
//
//   paced_pty_relay --baud 115200 --link-a PATH --link-b PATH [--bits-per-char 10]
//                   [--seconds N] [--ready FILE]
//
// Each end is a pty whose slave side is symlinked at PATH (open it like /dev/ttyUSB0). Side A is
// the master (keyrig), side B the slave (the Modbus device). A frame is a burst of bytes from one
// side with less than 3.5 character times between arrivals (the RTU frame gap). On SIGTERM or
// SIGINT (or after --seconds) it prints one JSON line: frames each way, their sizes, writes per
// second (requests from A), the byte-time bound of one exchange, and the two turnarounds apart —
// B's (a request's last byte delivered → its reply's first byte) and A's (a reply's last byte
// delivered → the next request's first byte) — with the shortest gap it ever left between two
// delivered bytes of one direction (never below a character time: the pacing holds).
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <signal.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <string>
#include <vector>

namespace {

using clock_type = std::chrono::steady_clock;
using ns = std::chrono::nanoseconds;

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

std::int64_t now_ns() { return std::chrono::duration_cast<ns>(clock_type::now().time_since_epoch()).count(); }

struct frame {
    std::int64_t first_arrival = 0;
    std::int64_t last_delivery = 0;
    std::int64_t first_delivery = 0;
    int bytes = 0;
};

// One direction of the line: bytes waiting with the time each is due at the far end.
struct direction {
    int from = -1, to = -1;
    std::int64_t char_ns = 0;
    struct pending {
        std::uint8_t byte;
        std::int64_t due;
        std::size_t frame;
    };
    std::deque<pending> queue;
    std::int64_t last_due = 0;     // when the previous byte's stop bit ended
    std::int64_t last_arrival = 0; // for the frame gap
    std::int64_t last_written = -1;
    std::int64_t min_gap = INT64_MAX; // between two consecutive deliveries of one frame
    std::vector<frame> frames;

    void read_side() {
        std::uint8_t buffer[512];
        const ssize_t n = read(from, buffer, sizeof buffer);
        if (n <= 0) {
            return;
        }
        const std::int64_t t = now_ns();
        if (frames.empty() || t - last_arrival > char_ns * 35 / 10) {
            frames.push_back({t, 0, 0, 0});
        }
        last_arrival = t;
        for (ssize_t i = 0; i < n; ++i) {
            last_due = std::max(last_due, t) + char_ns;
            queue.push_back({buffer[i], last_due, frames.size() - 1});
            ++frames.back().bytes;
        }
    }

    // Writes every byte now due; returns when the next one is (or INT64_MAX).
    std::int64_t deliver() {
        const std::int64_t t = now_ns();
        std::uint8_t out[512];
        int n = 0;
        while (!queue.empty() && queue.front().due <= t && n < static_cast<int>(sizeof out)) {
            const pending p = queue.front();
            queue.pop_front();
            out[n++] = p.byte;
            if (last_written >= 0 && p.due - last_written < char_ns * 2) {
                min_gap = std::min(min_gap, p.due - last_written);
            }
            last_written = p.due;
            frame& f = frames[p.frame];
            f.first_delivery = f.first_delivery == 0 ? p.due : f.first_delivery;
            f.last_delivery = p.due;
        }
        if (n > 0) {
            const ssize_t w = write(to, out, static_cast<size_t>(n));
            (void)w; // a pty with no reader drops nothing we could resend
        }
        return queue.empty() ? INT64_MAX : queue.front().due;
    }
};

int open_pty(const std::string& link) {
    int master = -1, slave = -1;
    if (openpty(&master, &slave, nullptr, nullptr, nullptr) != 0) {
        std::perror("openpty");
        std::exit(2);
    }
    termios tio{};
    tcgetattr(slave, &tio);
    cfmakeraw(&tio);
    tcsetattr(slave, TCSANOW, &tio);
    unlink(link.c_str());
    if (symlink(ttyname(slave), link.c_str()) != 0) {
        std::perror(link.c_str());
        std::exit(2);
    }
    // Keep the slave side open ourselves: a client closing it must not hang up the master.
    fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK);
    return master;
}

double percentile(std::vector<double> v, double p) {
    if (v.empty()) {
        return 0;
    }
    std::sort(v.begin(), v.end());
    const auto i = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
    return v[std::min(i, v.size() - 1)];
}

std::string stats(const std::vector<double>& v) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "{\"n\": %zu, \"min_us\": %.1f, \"p50_us\": %.1f, \"p99_us\": %.1f, \"max_us\": %.1f}", v.size(),
                  v.empty() ? 0.0 : *std::min_element(v.begin(), v.end()), percentile(v, 0.5), percentile(v, 0.99),
                  v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()));
    return text;
}

} // namespace

int main(int argc, char** argv) {
    long baud = 115200, bits = 10;
    double seconds = 0;
    std::string link_a, link_b, ready;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string k = argv[i], v = argv[i + 1];
        if (k == "--baud") {
            baud = std::atol(v.c_str());
        } else if (k == "--bits-per-char") {
            bits = std::atol(v.c_str());
        } else if (k == "--link-a") {
            link_a = v;
        } else if (k == "--link-b") {
            link_b = v;
        } else if (k == "--seconds") {
            seconds = std::atof(v.c_str());
        } else if (k == "--ready") {
            ready = v;
        } else {
            std::fprintf(stderr, "paced_pty_relay: unknown option %s\n", k.c_str());
            return 2;
        }
    }
    if (link_a.empty() || link_b.empty() || baud <= 0 || bits <= 0) {
        std::fprintf(stderr, "usage: paced_pty_relay --baud B --link-a PATH --link-b PATH [--bits-per-char 10] "
                             "[--seconds N] [--ready FILE]\n");
        return 2;
    }
    signal(SIGTERM, on_signal);
    signal(SIGINT, on_signal);
    const std::int64_t char_ns = 1'000'000'000LL * bits / baud;
    direction ab, ba;
    ab.char_ns = ba.char_ns = char_ns;
    ab.from = ba.to = open_pty(link_a);
    ba.from = ab.to = open_pty(link_b);
    if (!ready.empty()) {
        if (FILE* f = std::fopen(ready.c_str(), "w")) {
            std::fclose(f);
        }
    }
    const std::int64_t end = seconds > 0 ? now_ns() + static_cast<std::int64_t>(seconds * 1e9) : INT64_MAX;
    while (!g_stop && now_ns() < end) {
        const std::int64_t next = std::min(ab.deliver(), ba.deliver());
        const std::int64_t wait = next == INT64_MAX ? 50'000'000 : std::max<std::int64_t>(0, next - now_ns());
        pollfd fds[2] = {{ab.from, POLLIN, 0}, {ba.from, POLLIN, 0}};
        const timespec timeout{static_cast<time_t>(wait / 1'000'000'000), static_cast<long>(wait % 1'000'000'000)};
        if (ppoll(fds, 2, &timeout, nullptr) > 0) {
            if (fds[0].revents & POLLIN) {
                ab.read_side();
            }
            if (fds[1].revents & POLLIN) {
                ba.read_side();
            }
        }
    }
    unlink(link_a.c_str());
    unlink(link_b.c_str());

    // Pair each request (A → B) with the reply that follows it, and the reply with the next request.
    std::vector<double> b_turn, a_turn;
    std::size_t r = 0;
    for (std::size_t q = 0; q < ab.frames.size(); ++q) {
        const frame& req = ab.frames[q];
        while (r < ba.frames.size() && ba.frames[r].first_arrival < req.last_delivery) {
            ++r;
        }
        if (r < ba.frames.size() && req.last_delivery > 0) {
            const frame& rep = ba.frames[r];
            if (q + 1 < ab.frames.size() && ab.frames[q + 1].first_arrival < rep.first_arrival) {
                continue; // no reply to this request before the next one (a timeout)
            }
            b_turn.push_back(static_cast<double>(rep.first_arrival - req.last_delivery) / 1e3);
            if (q + 1 < ab.frames.size() && rep.last_delivery > 0) {
                a_turn.push_back(static_cast<double>(ab.frames[q + 1].first_arrival - rep.last_delivery) / 1e3);
            }
        }
    }
    const std::size_t n = ab.frames.size();
    const double span_s =
        n > 1 ? static_cast<double>(ab.frames[n - 1].first_arrival - ab.frames[0].first_arrival) / 1e9 : 0;
    int req_bytes = 0, rep_bytes = 0;
    for (const frame& f : ab.frames) {
        req_bytes = std::max(req_bytes, f.bytes);
    }
    for (const frame& f : ba.frames) {
        rep_bytes = std::max(rep_bytes, f.bytes);
    }
    const double exchange_us = static_cast<double>(char_ns) * (req_bytes + rep_bytes) / 1e3;
    const double min_gap_us =
        std::min(ab.min_gap, ba.min_gap) == INT64_MAX ? 0 : static_cast<double>(std::min(ab.min_gap, ba.min_gap)) / 1e3;
    std::printf("{\"baud\": %ld, \"char_us\": %.2f, \"requests\": %zu, \"replies\": %zu, \"request_bytes_max\": %d, "
                "\"reply_bytes_max\": %d, \"seconds\": %.3f, \"writes_per_s\": %.1f, \"exchange_bound_us\": %.1f, "
                "\"bound_writes_per_s\": %.1f, \"min_byte_gap_us\": %.2f, \"slave_turnaround\": %s, "
                "\"master_turnaround\": %s}\n",
                baud, static_cast<double>(char_ns) / 1e3, n, ba.frames.size(), req_bytes, rep_bytes, span_s,
                span_s > 0 ? static_cast<double>(n - 1) / span_s : 0.0, exchange_us,
                exchange_us > 0 ? 1e6 / exchange_us : 0.0, min_gap_us, stats(b_turn).c_str(), stats(a_turn).c_str());
    return 0;
}
