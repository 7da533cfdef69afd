// The serial device list of the "Connect a sensor" form, on a folder laid out as /dev is.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "daemon/serial_ports.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

TEST(SerialPorts, ListsUsbAndBluetoothSerialWithTheirStableNames) {
  const fs::path dev = fs::temp_directory_path() / ("marionette-dev-" + std::to_string(::getpid()));
  fs::remove_all(dev);
  fs::create_directories(dev / "serial" / "by-id");
  for (const char* name : {"ttyUSB0", "ttyACM1", "rfcomm0", "ttyS0", "ttyS1", "null", "tty"})
    std::ofstream(dev / name) << "";
  fs::create_symlink("../../ttyUSB0", dev / "serial" / "by-id" / "usb-FTDI_FT232R_A10K1ABC-if00-port0");
  const json ports = marionette::daemon::list_serial_ports(dev);
  ASSERT_EQ(ports["ports"].size(), 3u) << ports.dump();
  EXPECT_EQ(ports["ports"][0],
            json({{"path", (dev / "rfcomm0").string()}, {"name", "rfcomm0"}, {"by_id", nullptr}}));
  EXPECT_EQ(ports["ports"][1]["name"], "ttyACM1");
  EXPECT_EQ(ports["ports"][2]["name"], "ttyUSB0");
  EXPECT_EQ(ports["ports"][2]["by_id"],
            (dev / "serial" / "by-id" / "usb-FTDI_FT232R_A10K1ABC-if00-port0").string());
  fs::remove_all(dev);
  EXPECT_EQ(marionette::daemon::list_serial_ports(dev),
            json({{"ports", json::array()}}));  // no /dev at all: nothing, no error
}
