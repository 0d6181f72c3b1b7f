// A Modbus slave's answer as arbitrary bytes, through libmodbus's own framing (TCP's MBAP header
// or RTU's slave address and CRC) to keyrig's master (hal/libmodbus/modbus_master). The master's
// link is one end of a socketpair; the bytes wait on the other end, which is then shut, so a
// short answer ends at once instead of at the response timeout.
//
// Input: byte 0 chooses TCP or RTU, FC16 (registers) or FC15 (coils), how many values (1–16),
// and whether to make the answer's framing right (TCP: the transaction id of the request;
// RTU: the slave address and a correct CRC), so the fuzzer reaches the content checks as often
// as the framing ones. The other bytes are the answer.
//
// Properties: no crash, no hang (libFuzzer's -timeout), and a write reported done only when the
// answer is a well-framed echo of that request (its function and quantity; over RTU the
// request's slave address and a good CRC, over TCP its transaction id); a failed write leaves the master able to go on (the next
// write either resynchronises or reports the link down, and `connected()` says so).
// (The answer may hold a second, well-framed echo: the next write may then succeed.)
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <vector>

#include "fuzz/fuzz_support.hpp"
#include "kr/hal/libmodbus/modbus_master.hpp"

namespace {

using namespace kr;

constexpr std::uint8_t unit = 17;
constexpr std::uint16_t address = 0x0102;

std::uint16_t crc16(const std::uint8_t* p, std::size_t n) {
    std::uint16_t crc = 0xFFFF;
    for (std::size_t i = 0; i < n; ++i) {
        crc ^= p[i];
        for (int b = 0; b < 8; ++b) {
            crc = (crc & 1) ? static_cast<std::uint16_t>((crc >> 1) ^ 0xA001) : static_cast<std::uint16_t>(crc >> 1);
        }
    }
    return crc;
}

/// Whether `reply` begins with an answer to the write: RTU: slave address, function, quantity and
/// CRC; TCP: transaction id 1 (the context's first request), function and quantity.
bool well_framed_echo(const std::vector<std::uint8_t>& reply, bool rtu, std::uint8_t function, int quantity) {
    const std::size_t head = rtu ? 0 : 6; // the PDU's unit byte
    if (reply.size() < head + 6 + (rtu ? 2u : 0u)) {
        return false;
    }
    if (!rtu && (reply[0] != 0 || reply[1] != 1)) {
        return false;
    }
    // Over TCP libmodbus 3.1.6 (Debian 12's) matches a reply by its transaction id and does not
    // look at the protocol id, the unit id or the length field; RTU matches the slave address.
    if ((rtu && reply[head] != unit) || reply[head + 1] != function) {
        return false;
    }
    if (((reply[head + 4] << 8) | reply[head + 5]) != quantity) {
        return false;
    }
    if (rtu) {
        const std::uint16_t crc = crc16(reply.data(), 6);
        return reply[6] == (crc & 0xFF) && reply[7] == (crc >> 8);
    }
    return true;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) {
        return 0;
    }
    const std::uint8_t choice = data[0];
    const bool rtu = (choice & 1) != 0;
    const bool frame_it = (choice & 2) != 0;
    const bool coils = (choice & 4) != 0;
    const int quantity = 1 + (choice >> 4);
    const std::uint8_t function = coils ? 0x0F : 0x10;
    std::vector<std::uint8_t> reply(data + 1, data + size);
    if (frame_it) {
        if (rtu && reply.size() >= 3) {
            reply[0] = unit;
            const std::uint16_t crc = crc16(reply.data(), reply.size() - 2);
            reply[reply.size() - 2] = static_cast<std::uint8_t>(crc & 0xFF);
            reply[reply.size() - 1] = static_cast<std::uint8_t>(crc >> 8);
        } else if (!rtu && reply.size() >= 7) {
            reply[0] = 0, reply[1] = 1, reply[2] = 0, reply[3] = 0; // transaction 1, protocol 0
            reply[6] = unit;
        }
    }

    int ends[2];
    KR_FUZZ_CHECK(::socketpair(AF_UNIX, SOCK_STREAM, 0, ends) == 0);
    // The answer is written whole before the request leaves: keep it within the socket's buffer.
    if (reply.size() > 4096) {
        reply.resize(4096);
    }
    KR_FUZZ_CHECK(::write(ends[1], reply.data(), reply.size()) == static_cast<ssize_t>(reply.size()));
    ::shutdown(ends[1], SHUT_WR);

    hal::modbus::link_settings settings;
    settings.type = rtu ? hal::modbus::link_settings::kind::rtu : hal::modbus::link_settings::kind::tcp;
    settings.device = "/dev/null"; // never opened: the socketpair end is the line
    settings.host = "127.0.0.1";
    settings.port = 1; // a reconnect finds nothing listening and fails at once
    settings.response_timeout = std::chrono::milliseconds(20);
    hal::modbus::modbus_master master(settings);
    KR_FUZZ_CHECK(master.adopt_descriptor(ends[0]) == hal::status::ok);

    std::array<std::uint16_t, 16> words{};
    std::array<bool, 16> bits{};
    auto write = [&] {
        return coils ? master.write_coils(unit, address, std::span<const bool>(bits.data(), quantity))
                     : master.write_registers(unit, address, std::span<const std::uint16_t>(words.data(), quantity));
    };
    const hal::status first = write();
    if (first == hal::status::ok) {
        KR_FUZZ_CHECK(well_framed_echo(reply, rtu, function, quantity));
    } else {
        KR_FUZZ_CHECK(!master.error().message.empty());
    }
    KR_FUZZ_CHECK(first != hal::status::disconnected || !master.connected());
    // Whatever is left of the answer (or nothing, then the end of the link) meets the next write,
    // after any resynchronisation the first one asked for.
    const hal::status second = write();
    KR_FUZZ_CHECK(second != hal::status::disconnected || !master.connected());
    ::close(ends[1]);
    return 0;
}
