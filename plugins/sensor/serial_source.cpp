#include "sensor/serial_source.hpp"

#include <boost/asio/post.hpp>

#include <chrono>

namespace marionette::sensor {

namespace asio = boost::asio;

serial_source::serial_source(sdk::host_ref host, const nlohmann::json& params)
    : source_stage(host, params),
      device_(params.value("device", std::string())),
      baud_(params.value("baud", 115200u)),
      reopen_(params.value("reopen_s", 0.5)),
      port_(io_.context()),
      timer_(io_.context()),
      parser_(new_parser()) {
  if (device_.empty()) throw sdk::bad_params("device: must name a serial device");
  if (baud_ < 50) throw sdk::bad_params("baud: must be at least 50");
  if (!(reopen_ > 0.0)) throw sdk::bad_params("reopen_s: must be > 0");
}

serial_source::~serial_source() { io_.stop(); }

void serial_source::start() {
  source_stage::start();
  asio::post(io_.context(), [this] { try_open(); });
  io_.start();
}

void serial_source::stop() {
  io_.stop();
  boost::system::error_code ignored;
  port_.close(ignored);
  source_stage::stop();
}

void serial_source::try_open() {
  boost::system::error_code ec;
  port_.open(device_, ec);
  if (!ec) port_.set_option(asio::serial_port::baud_rate(baud_), ec);
  if (!ec) port_.set_option(asio::serial_port::character_size(8), ec);
  if (!ec) port_.set_option(asio::serial_port::parity(asio::serial_port::parity::none), ec);
  if (!ec) port_.set_option(asio::serial_port::stop_bits(asio::serial_port::stop_bits::one), ec);
  if (!ec) port_.set_option(asio::serial_port::flow_control(asio::serial_port::flow_control::none), ec);
  if (ec) {
    boost::system::error_code ignored;
    port_.close(ignored);
    if (!warned_) host().warn("cannot open " + device_ + ": " + ec.message() + "; retrying");
    warned_ = true;
    return schedule_open();
  }
  warned_ = false;
  host().info("opened " + device_ + " at " + std::to_string(baud_) + " baud");
  host().count("connections");
  parser_->reset();
  set_connected(true);
  do_read();
}

void serial_source::schedule_open() {
  timer_.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(reopen_)));
  timer_.async_wait([this](boost::system::error_code ec) {
    if (!ec) try_open();
  });
}

void serial_source::do_read() {
  port_.async_read_some(asio::buffer(buffer_), [this](boost::system::error_code ec, std::size_t n) {
    if (ec == asio::error::operation_aborted) return;
    if (n > 0) parser_->feed(std::string_view(buffer_.data(), n), host().now(), *this);
    if (ec) return close_port(ec);
    do_read();
  });
}

// Unplugged (EIO), hung up (EOF) or failed: close, and look for the device again.
void serial_source::close_port(const boost::system::error_code& why) {
  parser_->finish(host().now(), *this);
  host().warn("lost " + device_ + ": " + why.message() + "; reopening");
  boost::system::error_code ignored;
  port_.close(ignored);
  set_connected(false);
  schedule_open();
}

}  // namespace marionette::sensor
