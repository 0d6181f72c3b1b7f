// A rig as loaded and validated: what each show channel drives, on which device, and how its
// value becomes a register word, a line level or a pair of servo angles.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "kr/core/time.hpp"
#include "kr/hal/register_format.hpp"

namespace kr::rig {

enum class device_type : std::uint8_t { modbus_tcp, modbus_rtu, gpiod, sim, pca9685 };

/// What a device's loss does to the show (docs/rig-format.md, "Faults").
enum class fault_policy : std::uint8_t {
    stop_all,        ///< every output ramps to its safe pose and the player ends in the fault state
    continue_others, ///< the show goes on for the other devices; the loss is counted and reported
};

/// What an output does when the e-stop input trips.
enum class estop_action : std::uint8_t {
    hold, ///< keep the last value written
    safe, ///< jump to the safe pose (within one tick, no ramp)
    off,  ///< registers: the `off` word (e.g. 0 = no servo pulse, detached); lines and coils: low
};

/// How keyrig sim simulates a Modbus device's bus (docs/rig-format.md, "Simulating a bus"):
/// the slave answers every unit the rig's outputs use, each request takes `request_ms`, and in
/// each fault window every request fails as said (a timeout costs the device's timeout_ms).
struct bus_fault {
    enum class kind : std::uint8_t { timeout, disconnected, exception };
    double from_s = 0; ///< seconds since the start of the run
    double to_s = 0;   ///< exclusive
    kind what = kind::timeout;
    std::string pointer;
};
struct bus_simulation {
    double request_ms = 0;
    std::vector<bus_fault> faults;
};

struct device_model {
    std::string name;
    device_type type = device_type::sim;
    std::string host = "127.0.0.1"; ///< modbus-tcp
    int port = 502;                 ///< modbus-tcp
    std::string serial_port;        ///< modbus-rtu ("port" in the file)
    int baud = 115200;
    char parity = 'N';
    int data_bits = 8;
    int stop_bits = 1;
    int frame_gap_us = 0;              ///< modbus-rtu: silence before each request (0: none)
    int unit = 1;                      ///< Modbus slave id
    int timeout_ms = 50;               ///< Modbus response timeout
    std::string chip;                  ///< gpiod: "gpiochip0" or a path
    std::string i2c_bus;               ///< pca9685: the i2c-dev node, e.g. /dev/i2c-1 ("bus")
    int i2c_address = 0x40;            ///< pca9685: 7-bit ("address")
    double pwm_hz = 50;                ///< pca9685: the PWM frequency asked for
    double oscillator_hz = 25'000'000; ///< pca9685: the chip's oscillator (measured, ideally)
    std::uint8_t prescale = 121;       ///< pca9685: PRE_SCALE for pwm_hz (computed)
    fault_policy on_fault = fault_policy::stop_all;
    int fault_after_ms = 1000; ///< lost when no frame has been written for this long
    bus_simulation sim;        ///< modbus-tcp / modbus-rtu: how keyrig sim simulates the slave
    std::string pointer;       ///< where it is in the file (for later messages)
};

/// How keyrig sim models the actuator behind an output (docs/rig-format.md, "Actuator models").
enum class actuator_kind : std::uint8_t {
    automatic, ///< by output kind: a servo for a register whose map reads like a pulse width
    none,      ///< the actuator follows what it is sent at once (LEDs)
    servo,     ///< limited speed, deadband and pulse resolution
    valve,     ///< needs a minimum time on and off to actuate
};

struct actuator_model {
    actuator_kind kind = actuator_kind::automatic;
    double seconds_per_60deg = 0.1; ///< servo: the data sheet's speed (channel units are degrees)
    double deadband_us = 4;         ///< servo: a command change smaller than this does not move it
    double resolution_us = 1;       ///< servo: pulse widths are quantized to this
    double min_on_ms = 20;          ///< valve: shorter pulses do not open it
    double min_off_ms = 20;         ///< valve: shorter gaps do not close it
    double tracking_error = 0;      ///< flag the actuator this far behind (channel units; 0: 1% of range)
};

/// Linear map from channel units to device units: in[0] ↦ out[0], in[1] ↦ out[1], rounded to
/// nearest by the output's format.
struct linear_map {
    double in0 = 0, in1 = 1, out0 = 0, out1 = 1;
    [[nodiscard]] double apply(double v) const noexcept { return out0 + (v - in0) * (out1 - out0) / (in1 - in0); }
};

struct limits_model {
    bool present = false;
    double min = 0, max = 0; ///< channel units, applied before the map
};

/// One servo-like register target (also each axis of a pan-tilt output).
/// What a PCA9685 channel's word is (docs/rig-format.md, "PCA9685 boards").
enum class pwm_signal : std::uint8_t {
    none,     ///< not a PCA9685 channel: a register
    pulse_us, ///< a servo pulse, µs (the map's "out"); 0: full off
    duty,     ///< a duty of 4096 counts (the map's "out", 0 … 1, scaled to 0 … 4095); 0: full off
};

struct register_target {
    int unit = 1;
    int address = 0;
    hal::modbus::register_format format = hal::modbus::register_format::u16;
    hal::modbus::word_order order = hal::modbus::word_order::high_first;
    linear_map map;
    limits_model limits;
    bool reverse = false; ///< mirror the channel value within its map's input range
    double trim = 0;      ///< channel units added before limits (centre adjustment)
    // The safety envelope (channel units; 0 = unlimited) and the poses the player falls back to.
    double max_speed = 0;        ///< per second
    double max_acceleration = 0; ///< per second²
    bool has_safe = false;
    double safe = 0;     ///< the safe pose: homing starts here, stopping ends here
    double off_word = 0; ///< e-stop "off": this device value is written (default 0)
    actuator_model actuator;
    pwm_signal pwm = pwm_signal::none; ///< on a PCA9685: the address is its channel, 0 … 15
};

enum class output_kind : std::uint8_t { reg, coil, line, rgb, pan_tilt };

struct output_model {
    std::string channel;
    std::string device;
    output_kind kind = output_kind::reg;
    std::string pointer;
    register_target target;                  ///< reg
    std::array<register_target, 3> rgb{};    ///< rgb: one per component
    double gamma = 1.0;                      ///< rgb: value^gamma before the map
    int coil = 0;                            ///< coil address (unit in target.unit)
    int line = 0;                            ///< gpiod line offset
    double threshold = 0.5;                  ///< coil/line: on at ≥ threshold + hysteresis/2 …
    double hysteresis = 0;                   ///< … off at < threshold − hysteresis/2
    double min_on_ms = 0, min_off_ms = 0;    ///< coil/line: valves need these
    register_target pan, tilt;               ///< pan_tilt
    char pan_axis = 'Z', tilt_axis = 'Y';    ///< pan_tilt: the rig's axes (see docs/rig-format.md)
    bool safe_level = false;                 ///< coil/line: the level of the safe pose
    actuator_model valve;                    ///< coil/line: the actuator keyrig sim models
    estop_action estop = estop_action::safe; ///< default: safe if a safe pose is given, else hold
    /// pan_tilt: aimed at points from outside (keyrig serve's look_at), blended in over
    /// blend_ms instead of the show's channel and back to it blend_ms after a point's ttl_ms.
    bool live = false;
    std::array<double, 3> mount_position{};           ///< live: the head's pivot in the room, metres
    std::array<double, 4> mount_rotation{1, 0, 0, 0}; ///< live: w, x, y, z — the rig's axes in the room's
    double blend_ms = 300;
    double ttl_ms = 2000;
};

/// An input line that drives the show: where it is and how it reads.
struct input_model {
    bool present = false;
    std::string device; ///< a gpiod or sim device
    int line = 0;
    bool active_high = true;
    double debounce_ms = 20;
    std::string pointer;
};

/// The show's triggers: start (an edge to active starts playing), stop (ramps to safe),
/// estop (latched; every output takes its e-stop action) and reset (clears a released e-stop).
struct inputs_model {
    input_model start, stop, estop, reset;
};

struct rig_model {
    int rate_hz = core::default_rate_hz;
    /// "audio_latency_ms": how long after the sound card plays a sample it is heard on this
    /// rig's speakers (DAC, amplifier); `keyrig play --audio-latency-ms` overrides it.
    double audio_latency_ms = 0;
    std::vector<device_model> devices;
    std::vector<output_model> outputs;
    inputs_model inputs;
};

} // namespace kr::rig
