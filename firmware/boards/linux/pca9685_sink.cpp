#include "kr/firmware/boards/linux/pca9685_sink.hpp"

namespace kr::player {

hal::pca9685::settings pca9685_settings_for(const rig::rig_model& rig, const std::string& device) {
    hal::pca9685::settings s;
    for (const rig::device_model& d : rig.devices) {
        if (d.name == device) {
            s.oscillator_hz = d.oscillator_hz;
            s.prescale = d.prescale;
        }
    }
    auto use = [&](const rig::register_target& t) {
        if (t.address >= 0 && t.address < hal::pca9685::channels) {
            s.kinds[static_cast<std::size_t>(t.address)] = t.pwm == rig::pwm_signal::duty
                                                               ? hal::pca9685::channel_kind::duty
                                                               : hal::pca9685::channel_kind::pulse_us;
        }
    };
    for (const rig::output_model& o : rig.outputs) {
        if (o.device != device) {
            continue;
        }
        switch (o.kind) {
        case rig::output_kind::reg: use(o.target); break;
        case rig::output_kind::rgb:
            for (const rig::register_target& t : o.rgb) {
                use(t);
            }
            break;
        case rig::output_kind::pan_tilt:
            use(o.pan);
            use(o.tilt);
            break;
        case rig::output_kind::coil:
        case rig::output_kind::line: break; // the rig refuses these on a PCA9685
        }
    }
    return s;
}

} // namespace kr::player
