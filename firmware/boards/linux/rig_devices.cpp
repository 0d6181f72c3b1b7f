#include "kr/firmware/boards/linux/rig_devices.hpp"

#include <cstdio>
#include <thread>
#include <variant>

#include "kr/firmware/boards/linux/direct_sink.hpp"
#include "kr/firmware/boards/linux/pca9685_sink.hpp"
#include "kr/firmware/boards/linux/simulated_device.hpp"
#include "kr/firmware/player/player.hpp"
#include "kr/hal/i2c/i2c_dev.hpp"
#include "kr/hal/sim/sim_inputs.hpp"
#if KEYRIG_HAVE_GPIOD
#include "kr/hal/gpiod/gpiod_lines.hpp"
#endif
#if KEYRIG_HAVE_MODBUS
#include "kr/hal/libmodbus/modbus_master.hpp"
#endif

namespace kr::player {
namespace {

bool drives_something(const rig::rig_model& rig, const std::string& device) {
    for (const rig::output_model& o : rig.outputs) {
        if (o.device == device) {
            return true;
        }
    }
    return false;
}

/// The rig's inputs on `device`, as (role, line offset) in role order.
std::vector<std::pair<trigger_role, const rig::input_model*>> inputs_on(const rig::rig_model& rig,
                                                                        const std::string& device) {
    std::vector<std::pair<trigger_role, const rig::input_model*>> out;
    const std::pair<trigger_role, const rig::input_model*> all[] = {{trigger_role::start, &rig.inputs.start},
                                                                    {trigger_role::stop, &rig.inputs.stop},
                                                                    {trigger_role::estop, &rig.inputs.estop},
                                                                    {trigger_role::reset, &rig.inputs.reset}};
    for (const auto& [role, in] : all) {
        if (in->present && in->device == device) {
            out.emplace_back(role, in);
        }
    }
    return out;
}

std::string where(const std::string& rig_file, const rig::device_model& d) {
    return rig_file + ": " + d.pointer + " (\"" + d.name + "\"): ";
}

} // namespace

std::vector<output_sink*> opened_devices::sink_pointers() const {
    std::vector<output_sink*> out;
    for (const opened_device& d : devices) {
        out.push_back(d.sink.get());
    }
    return out;
}

void opened_devices::release_all() noexcept {
    for (opened_device& d : devices) {
        if (d.sink) {
            d.sink->release();
        }
    }
}

std::vector<std::pair<std::string, std::uint64_t>> opened_devices::detail_counts(std::size_t device) const {
    if (device >= devices.size() || !devices[device].sink) {
        return {};
    }
    if (const pca9685_sink* p = devices[device].pca9685) {
        const hal::pca9685::counters c = p->details();
        return {{"transfers", c.transfers},         {"setups", c.setups},
                {"mode1_lost", c.mode1_lost},       {"errors", c.errors},
                {"dropped_replaced", c.dropped_replaced}, {"dropped_error", c.dropped_error},
                {"dropped_at_stop", c.dropped_at_stop}};
    }
    if (const modbus_sink* m = devices[device].modbus) {
        const hal::modbus::output_counters c = m->details();
        return {{"published", c.published},
                {"written", c.written},
                {"requests", c.requests},
                {"reconnects", c.reconnects},
                {"dropped_replaced", c.dropped_replaced},
                {"dropped_timeout", c.dropped_timeout},
                {"dropped_exception", c.dropped_exception},
                {"dropped_disconnected", c.dropped_disconnected},
                {"dropped_io_error", c.dropped_io_error},
                {"dropped_at_stop", c.dropped_at_stop}};
    }
    return {};
}

std::string opened_devices::details(std::size_t device) const {
    if (device >= devices.size() || !devices[device].sink) {
        return "";
    }
    if (const pca9685_sink* p = devices[device].pca9685) {
        const hal::pca9685::counters c = p->details();
        return "transfers " + std::to_string(c.transfers) + ", set-ups " + std::to_string(c.setups) +
               " (MODE1 found reset " + std::to_string(c.mode1_lost) + "), errors " + std::to_string(c.errors) +
               ", dropped: replaced " + std::to_string(c.dropped_replaced) + ", error " +
               std::to_string(c.dropped_error) + ", at stop " + std::to_string(c.dropped_at_stop);
    }
    if (const modbus_sink* m = devices[device].modbus) {
        const hal::modbus::output_counters c = m->details();
        return "published " + std::to_string(c.published) + " = written " + std::to_string(c.written) +
               " + dropped " + std::to_string(c.dropped()) + "; requests " + std::to_string(c.requests) +
               ", reconnects " + std::to_string(c.reconnects) + ", dropped: replaced " +
               std::to_string(c.dropped_replaced) + ", timeout " + std::to_string(c.dropped_timeout) +
               ", exception " + std::to_string(c.dropped_exception) + ", disconnected " +
               std::to_string(c.dropped_disconnected) + ", I/O " + std::to_string(c.dropped_io_error) +
               ", at stop " + std::to_string(c.dropped_at_stop);
    }
    return "";
}

opened_devices open_rig_devices(const rig::rig_model& rig, const std::string& rig_file,
                                const hal::monotonic_clock& clock, triggers& trig) {
    opened_devices out;
    out.devices.resize(rig.devices.size());
    std::vector<std::size_t> connecting; // Modbus devices, by index
    for (std::size_t i = 0; i < rig.devices.size(); ++i) {
        const rig::device_model& d = rig.devices[i];
        opened_device& dev = out.devices[i];
        const bool drives = drives_something(rig, d.name);
        const auto inputs = inputs_on(rig, d.name);
        std::vector<unsigned> input_lines;
        for (const auto& [role, in] : inputs) {
            input_lines.push_back(static_cast<unsigned>(in->line));
        }
        switch (d.type) {
        case rig::device_type::modbus_tcp:
        case rig::device_type::modbus_rtu: {
            if (!drives) {
                break;
            }
#if KEYRIG_HAVE_MODBUS
            hal::modbus::link_settings link;
            link.type = d.type == rig::device_type::modbus_tcp ? hal::modbus::link_settings::kind::tcp
                                                               : hal::modbus::link_settings::kind::rtu;
            link.host = d.host;
            link.port = d.port;
            link.device = d.serial_port;
            link.baud = d.baud;
            link.parity = d.parity;
            link.data_bits = d.data_bits;
            link.stop_bits = d.stop_bits;
            link.frame_gap = std::chrono::microseconds(d.frame_gap_us);
            link.response_timeout = std::chrono::milliseconds(d.timeout_ms);
            auto sink = std::make_unique<modbus_sink>(std::make_shared<hal::modbus::modbus_master>(link), clock,
                                                      modbus_sink::worker::thread);
            dev.modbus = sink.get();
            dev.sink = std::move(sink);
            connecting.push_back(i);
#else
            out.problems.push_back(where(rig_file, d) +
                                   "this keyrig was built without Modbus support (KEYRIG_MODBUS=OFF)");
#endif
            break;
        }
        case rig::device_type::gpiod: {
#if KEYRIG_HAVE_GPIOD
            std::shared_ptr<hal::gpiod::gpiod_outputs> lines;
            const std::vector<unsigned> offsets = player::line_offsets(rig, d.name);
            if (!offsets.empty()) {
                auto opened = hal::gpiod::gpiod_outputs::open(d.chip, offsets);
                if (!opened.bank) {
                    out.problems.push_back(where(rig_file, d) + opened.message);
                    break;
                }
                lines = std::move(opened.bank);
            }
            if (!input_lines.empty()) {
                auto opened = hal::gpiod::gpiod_inputs::open(d.chip, input_lines);
                if (!opened.bank) {
                    out.problems.push_back(where(rig_file, d) + opened.message);
                    break;
                }
                dev.inputs = std::move(opened.bank);
            }
            if (lines) {
                hal::digital_output_bank* raw = lines.get();
                dev.sink = std::make_unique<direct_sink>(nullptr, raw, std::vector<std::shared_ptr<void>>{lines});
            }
#else
            out.problems.push_back(where(rig_file, d) +
                                   "this keyrig was built without GPIO support (KEYRIG_GPIOD=OFF)");
#endif
            break;
        }
        case rig::device_type::pca9685: {
            if (!drives) {
                break;
            }
            char address[8];
            std::snprintf(address, sizeof address, "0x%02x", d.i2c_address);
            auto opened = hal::i2c::i2c_dev::open(d.i2c_bus, d.i2c_address);
            if (auto* why = std::get_if<std::string>(&opened)) {
                out.problems.push_back(where(rig_file, d) + *why);
                break;
            }
            auto sink =
                std::make_unique<pca9685_sink>(std::shared_ptr<hal::i2c_register_device>(
                                                   std::move(std::get<std::unique_ptr<hal::i2c::i2c_dev>>(opened))),
                                               clock, pca9685_settings_for(rig, d.name), pca9685_sink::worker::thread);
            if (const hal::status s = sink->initialise(); s != hal::status::ok) {
                out.problems.push_back(where(rig_file, d) + "no PCA9685 answers at " + address + " on " + d.i2c_bus +
                                       " (" + hal::to_string(s) + "; i2cdetect -y N lists what answers)");
                break;
            }
            dev.pca9685 = sink.get();
            dev.sink = std::move(sink);
            break;
        }
        case rig::device_type::sim: {
            if (drives) {
                dev.sink = simulate_device(rig, d.name, clock).sink;
            }
            if (!input_lines.empty()) {
                unsigned highest = 0;
                for (unsigned l : input_lines) {
                    highest = std::max(highest, l);
                }
                dev.inputs = std::make_shared<hal::sim::sim_inputs>(clock, highest + 1);
            }
            break;
        }
        }
        // Bind the inputs: a gpiod bank numbers its lines in request order, a sim bank by offset.
        if (dev.inputs) {
            for (std::size_t n = 0; n < inputs.size(); ++n) {
                const rig::input_model& in = *inputs[n].second;
                const std::uint32_t index = d.type == rig::device_type::gpiod ? static_cast<std::uint32_t>(n)
                                                                              : static_cast<std::uint32_t>(in.line);
                trig.bind(inputs[n].first,
                          {dev.inputs.get(), index, in.active_high, core::micros_from_seconds(in.debounce_ms * 1e-3)});
            }
        }
    }
    // Modbus links connect in the background; each must be up within its tolerance.
    for (const std::size_t i : connecting) {
        const rig::device_model& d = rig.devices[i];
        modbus_sink& sink = *out.devices[i].modbus;
        const auto give_up = std::chrono::steady_clock::now() + std::chrono::milliseconds(d.fault_after_ms);
        while (!sink.output()->link_up() && std::chrono::steady_clock::now() < give_up) {
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        if (!sink.output()->link_up()) {
            const std::string target =
                d.type == rig::device_type::modbus_tcp ? d.host + ":" + std::to_string(d.port) : d.serial_port;
            out.problems.push_back(where(rig_file, d) + "no Modbus connection to " + target + " within " +
                                   std::to_string(d.fault_after_ms) + " ms (fault_after_ms)");
        }
    }
    return out;
}

} // namespace kr::player
