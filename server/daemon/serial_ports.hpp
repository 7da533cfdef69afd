// The serial devices a sensor may be on, for the viewer's "Connect a sensor" form
// (GET /api/serial-ports): USB serial adapters and boards (ttyUSB*, ttyACM*), Bluetooth serial
// (rfcomm*), and the stable names udev gives them under serial/by-id. Thread-safe.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

namespace marionette::daemon {

// {"ports": [{"path": "/dev/ttyUSB0", "name": "ttyUSB0", "by_id": "/dev/serial/by-id/..." or null}]},
// sorted by path; `dev` is /dev but for tests.
nlohmann::json list_serial_ports(const std::filesystem::path& dev = "/dev");

}  // namespace marionette::daemon
