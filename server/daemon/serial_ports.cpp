#include "daemon/serial_ports.hpp"

#include <map>
#include <string>

namespace marionette::daemon {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
// The built-in UARTs (ttyS*) are left out: every PC lists dozens that nothing is plugged into.
bool sensor_like(const std::string& name) {
  for (const char* prefix : {"ttyUSB", "ttyACM", "rfcomm", "ttyAMA", "ttyTHS"})
    if (name.starts_with(prefix)) return true;
  return false;
}
}  // namespace

json list_serial_ports(const fs::path& dev) {
  std::error_code ec;
  std::map<std::string, json> ports;  // by canonical path
  for (const auto& entry : fs::directory_iterator(dev, ec)) {
    const std::string name = entry.path().filename().string();
    if (!sensor_like(name)) continue;
    ports[entry.path().string()] = {{"path", entry.path().string()}, {"name", name}, {"by_id", nullptr}};
  }
  for (const auto& entry : fs::directory_iterator(dev / "serial" / "by-id", ec)) {
    std::error_code resolved;
    const fs::path target = fs::canonical(entry.path(), resolved);
    if (resolved) continue;
    // The link names the device by its maker and serial number: the path that survives re-plugging.
    const fs::path in_dev = dev / target.filename();
    if (auto it = ports.find(in_dev.string()); it != ports.end())
      it->second["by_id"] = entry.path().string();
    else
      ports[in_dev.string()] = {
          {"path", in_dev.string()}, {"name", target.filename().string()}, {"by_id", entry.path().string()}};
  }
  json list = json::array();
  for (auto& [path, port] : ports) list.push_back(std::move(port));
  return {{"ports", std::move(list)}};
}

}  // namespace marionette::daemon
