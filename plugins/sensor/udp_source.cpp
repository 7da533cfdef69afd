#include "sensor/udp_source.hpp"

#include <chrono>

namespace marionette::sensor {

namespace asio = boost::asio;
using asio::ip::udp;

udp_source::udp_source(sdk::host_ref host, const nlohmann::json& params)
    : source_stage(host, params),
      listen_(params.value("listen", std::string())),
      timeout_(params.value("timeout_s", 1.0)),
      socket_(io_.context()),
      timer_(io_.context()),
      parser_(new_parser()),
      buffer_(65536) {
  host_port::parse(listen_, "listen");
  if (!(timeout_ > 0.0)) throw sdk::bad_params("timeout_s: must be > 0");
}

udp_source::~udp_source() { io_.stop(); }

void udp_source::start() {
  source_stage::start();
  const host_port hp = host_port::parse(listen_, "listen");
  udp::resolver resolver(io_.context());
  const udp::endpoint endpoint =
      resolver.resolve(hp.host, std::to_string(hp.port), udp::resolver::passive).begin()->endpoint();
  socket_.open(endpoint.protocol());
  socket_.bind(endpoint);
  local_port_ = socket_.local_endpoint().port();
  host().info("receiving sensor datagrams on " + endpoint.address().to_string() + ":" +
              std::to_string(local_port_.load()));
  do_receive();
  io_.start();
}

void udp_source::stop() {
  io_.stop();
  boost::system::error_code ignored;
  socket_.close(ignored);
  source_stage::stop();
}

void udp_source::do_receive() {
  socket_.async_receive_from(asio::buffer(buffer_), sender_,
                             [this](boost::system::error_code ec, std::size_t n) {
                               if (ec == asio::error::operation_aborted) return;
                               if (!ec) {
                                 if (!receiving_) {
                                   receiving_ = true;
                                   set_connected(true);
                                 }
                                 arm_timeout();
                                 const double now = host().now();
                                 parser_->feed(std::string_view(buffer_.data(), n), now, *this);
                                 parser_->finish(now, *this);
                               }
                               do_receive();
                             });
}

void udp_source::arm_timeout() {
  timer_.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(timeout_)));
  timer_.async_wait([this](boost::system::error_code ec) {
    if (ec) return;
    receiving_ = false;
    set_connected(false);
  });
}

}  // namespace marionette::sensor
