#include "armguard/drivers/galil/galil_connection.h"

#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include <boost/asio/connect.hpp>
#include <boost/asio/write.hpp>

namespace armguard::drivers {
namespace {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

std::string Milliseconds(std::chrono::nanoseconds duration) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.3f ms",
                std::chrono::duration<double, std::milli>(duration).count());
  return text;
}

// Waits until the socket is ready for `events` (POLLIN / POLLOUT) or the
// deadline passes. ppoll takes nanoseconds, so short cycle timeouts keep
// their precision. Returns false on timeout.
bool WaitFor(int fd, short events, Clock::time_point deadline) {
  while (true) {
    const auto remaining = std::max(deadline - Clock::now(), Clock::duration::zero());
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(remaining).count();
    timespec timeout{static_cast<std::time_t>(ns / 1000000000), static_cast<long>(ns % 1000000000)};
    pollfd descriptor{fd, events, 0};
    const int ready = ::ppoll(&descriptor, 1, &timeout, nullptr);
    if (ready > 0) return true;  // ready, or an error/hang-up the next call reports
    if (ready == 0) return false;
    if (errno != EINTR) return true;  // let the socket call report the error
  }
}

}  // namespace

GalilConnection::GalilConnection() : socket_(io_) {}

GalilConnection::~GalilConnection() { Close(); }

bool GalilConnection::is_open() const { return socket_.is_open(); }

bool GalilConnection::no_delay() const {
  if (!socket_.is_open()) return false;
  tcp::no_delay option;
  boost::system::error_code ec;
  socket_.get_option(option, ec);
  return !ec && option.value();
}

std::uint16_t GalilConnection::local_port() const {
  if (!socket_.is_open()) return 0;
  boost::system::error_code ec;
  const auto endpoint = socket_.local_endpoint(ec);
  return ec ? 0 : endpoint.port();
}

std::string GalilConnection::local_address() const {
  if (!socket_.is_open()) return std::string();
  boost::system::error_code ec;
  const auto endpoint = socket_.local_endpoint(ec);
  return ec ? std::string() : endpoint.address().to_string();
}

void GalilConnection::Close() {
  boost::system::error_code ignored;
  if (socket_.is_open()) {
    socket_.shutdown(tcp::socket::shutdown_both, ignored);
    socket_.close(ignored);
  }
  framer_.Reset();
  rx_begin_ = rx_end_ = 0;
  outstanding_replies_ = 0;
}

std::string GalilConnection::Describe(std::string_view command) const {
  return "Galil controller " + address_ + ", command '" + EscapeForMessage(command) + "'";
}

void GalilConnection::FailConnection(const std::string& what) {
  Close();
  throw GalilConnectionError(what);
}

void GalilConnection::FailProtocol(const std::string& what) {
  // The link works; only the stream's framing is in doubt.
  out_of_step_ = true;
  throw GalilProtocolError(what);
}

void GalilConnection::Resynchronize(std::chrono::nanoseconds timeout) {
  if (!socket_.is_open())
    throw GalilConnectionError("Galil controller " + address_ + ": not connected");
  const Clock::time_point deadline = Clock::now() + timeout;
  framer_.Reset();
  rx_begin_ = rx_end_ = 0;
  outstanding_replies_ = 0;  // whatever they were, they are discarded below
  // A number no reply of this session has carried: 9,000,000 + a counter.
  char marker[16];
  const int marker_size =
      std::snprintf(marker, sizeof(marker), "%ld", 9000000L + (++resync_marker_ % 1000000L));
  const int command_size = std::snprintf(tx_.data(), tx_.size(), "MG %s", marker);
  const std::string_view command(tx_.data(), static_cast<std::size_t>(command_size));
  tx_[static_cast<std::size_t>(command_size)] = '\r';
  Send(static_cast<std::size_t>(command_size) + 1, deadline, "MG (resynchronize)");
  // Read until the marker's digits, then CR LF ':' (the end of its reply),
  // have been seen; everything before is what was out of step.
  int matched = 0;                   // digits of the marker matched so far
  const char* const kEnd = "\r\n:";  // after the marker's reply data
  int end_matched = -1;              // -1: still looking for the marker
  while (end_matched < 3) {
    boost::system::error_code ec;
    const std::size_t received = socket_.receive(asio::buffer(rx_.data(), rx_.size()), 0, ec);
    if (ec == asio::error::would_block || ec == asio::error::try_again) {
      if (!WaitFor(socket_.native_handle(), POLLIN, deadline)) {
        throw GalilTimeoutError(Describe(command) +
                                ": no resynchronizing reply within the timeout");
      }
      continue;
    }
    if (ec == asio::error::eof) {
      FailConnection(Describe(command) + ": the controller closed the connection");
    }
    if (ec) FailConnection(Describe(command) + ": receiving failed: " + ec.message());
    for (std::size_t i = 0; i < received && end_matched < 3; ++i) {
      const char c = rx_[i];
      if (end_matched < 0) {
        matched = c == marker[matched] ? matched + 1 : (c == marker[0] ? 1 : 0);
        if (matched == marker_size) end_matched = 0;
      } else if (c == kEnd[end_matched]) {
        ++end_matched;
      } else if (end_matched > 0 || c == ':' || c == '?') {
        end_matched = -1;  // not the marker's reply after all
        matched = 0;
      }
    }
  }
  rx_begin_ = rx_end_ = 0;
  out_of_step_ = false;
  ++resynchronizations_;
}

GalilConnection::Outcome GalilConnection::RunUntil(const bool* done, Clock::time_point deadline) {
  while (!*done) {
    if (io_.stopped()) io_.restart();
    if (io_.run_one_until(deadline) == 0 && !*done) {
      if (Clock::now() < deadline && !io_.stopped()) continue;
      // Cancel the operation and let its handler run (with
      // operation_aborted), so that nothing refers to this call's locals.
      boost::system::error_code ignored;
      socket_.cancel(ignored);
      io_.restart();
      while (!*done) {
        if (io_.run_one() == 0) break;
      }
      return Outcome::kTimeout;
    }
  }
  return Outcome::kDone;
}

void GalilConnection::Connect(const std::string& host, std::uint16_t port,
                              std::chrono::nanoseconds timeout) {
  Close();
  address_ = host + ":" + std::to_string(port);
  const Clock::time_point deadline = Clock::now() + timeout;
  boost::system::error_code ec;
  tcp::resolver resolver(io_);
  const auto endpoints =
      resolver.resolve(host, std::to_string(port), tcp::resolver::numeric_service, ec);
  if (ec) {
    throw GalilConnectionError("cannot resolve Galil controller address " + address_ + ": " +
                               ec.message());
  }
  bool done = false;
  boost::system::error_code connect_ec;
  asio::async_connect(socket_, endpoints,
                      [&](const boost::system::error_code& result, const tcp::endpoint&) {
                        connect_ec = result;
                        done = true;
                      });
  io_.restart();
  if (RunUntil(&done, deadline) == Outcome::kTimeout) {
    Close();
    throw GalilTimeoutError("no connection to Galil controller " + address_ + " within " +
                            Milliseconds(timeout));
  }
  if (connect_ec) {
    Close();
    throw GalilConnectionError("cannot connect to Galil controller " + address_ + ": " +
                               connect_ec.message());
  }
  socket_.set_option(tcp::no_delay(true), ec);
  // Commands use non-blocking calls and ppoll() for their deadlines: no
  // Asio operation (and so no handler allocation) per command.
  if (!ec) socket_.non_blocking(true, ec);
  if (ec) {
    Close();
    throw GalilConnectionError("cannot set TCP_NODELAY / non-blocking mode on the connection to " +
                               address_ + ": " + ec.message());
  }
}

void GalilConnection::Send(std::size_t size, Clock::time_point deadline, std::string_view command) {
  std::size_t sent = 0;
  while (sent < size) {
    boost::system::error_code ec;
    sent += socket_.send(asio::buffer(tx_.data() + sent, size - sent), 0, ec);
    if (ec == asio::error::would_block || ec == asio::error::try_again) {
      if (!WaitFor(socket_.native_handle(), POLLOUT, deadline)) {
        // Part of the command may be on its way: the stream is out of step.
        Close();
        throw GalilTimeoutError(Describe(command) + ": sending timed out");
      }
    } else if (ec) {
      FailConnection(Describe(command) + ": sending failed: " + ec.message());
    }
  }
}

GalilReplyKind GalilConnection::ReceiveReply(Clock::time_point deadline, std::string_view command) {
  while (true) {
    // Frame what is buffered.
    while (rx_begin_ < rx_end_) {
      std::size_t used = 0;
      const auto status = framer_.Consume(
          std::span<const char>(rx_.data() + rx_begin_, rx_end_ - rx_begin_), &used);
      const std::string_view bytes(rx_.data() + rx_begin_, used);
      rx_begin_ += used;
      if (status == GalilReplyFramer::Status::kError) {
        FailProtocol(Describe(command) + ": malformed reply: " + std::string(framer_.error()) +
                     "; bytes '" + EscapeForMessage(bytes) + "'");
      }
      if (status == GalilReplyFramer::Status::kComplete) {
        if (outstanding_replies_ > 0) {
          --outstanding_replies_;  // the late reply of a command that timed out
          continue;
        }
        if (rx_begin_ != rx_end_) {
          FailProtocol(
              Describe(command) + ": " + std::to_string(rx_end_ - rx_begin_) +
              " unexpected bytes after the reply: '" +
              EscapeForMessage(std::string_view(rx_.data() + rx_begin_, rx_end_ - rx_begin_)) +
              "'");
        }
        rx_begin_ = rx_end_ = 0;
        return framer_.kind();
      }
    }
    rx_begin_ = rx_end_ = 0;
    // Read what is there; wait only when nothing is.
    boost::system::error_code ec;
    const std::size_t received = socket_.receive(asio::buffer(rx_.data(), rx_.size()), 0, ec);
    if (ec == asio::error::would_block || ec == asio::error::try_again) {
      if (!WaitFor(socket_.native_handle(), POLLIN, deadline)) {
        // The reply may still come: it will be discarded before the next
        // one. Bytes of it already in the framer count towards it.
        ++outstanding_replies_;
        throw GalilTimeoutError(Describe(command) + ": no reply within the timeout" +
                                (framer_.in_reply() ? " (a partial reply arrived)" : ""));
      }
      continue;
    }
    if (ec == asio::error::eof) {
      FailConnection(Describe(command) + ": the controller closed the connection");
    }
    if (ec) FailConnection(Describe(command) + ": receiving failed: " + ec.message());
    rx_end_ = received;
  }
}

GalilReplyView GalilConnection::Command(std::string_view command,
                                        std::chrono::nanoseconds timeout) {
  if (command.empty() || command.size() > kGalilMaxCommandLength ||
      command.find_first_of("\r\n") != std::string_view::npos) {
    throw std::invalid_argument("Galil command '" + EscapeForMessage(command) +
                                "' is not accepted: it must be 1 to " +
                                std::to_string(kGalilMaxCommandLength) + " bytes without CR or LF");
  }
  if (!socket_.is_open()) {
    throw GalilConnectionError(Describe(command) + ": not connected");
  }
  if (out_of_step_) Resynchronize(timeout);
  // Bytes waiting before the command is sent are replies nobody asked for
  // (unless a timed-out command's reply is still due).
  boost::system::error_code ec;
  const std::size_t waiting = socket_.available(ec);
  if (ec) FailConnection(Describe(command) + ": connection lost: " + ec.message());
  if (outstanding_replies_ == 0 && (waiting > 0 || rx_begin_ != rx_end_)) {
    const std::size_t n = std::min(waiting, rx_.size());
    socket_.receive(asio::buffer(rx_.data(), n), 0, ec);
    FailProtocol(Describe(command) + ": " + std::to_string(waiting) +
                 " bytes arrived before the command was sent: '" +
                 EscapeForMessage(std::string_view(rx_.data(), ec ? 0 : n)) + "'");
  }

  std::memcpy(tx_.data(), command.data(), command.size());
  tx_[command.size()] = '\r';
  const Clock::time_point start = Clock::now();
  const Clock::time_point deadline = start + timeout;
  Send(command.size() + 1, deadline, command);
  const GalilReplyKind kind = ReceiveReply(deadline, command);
  last_round_trip_ = Clock::now() - start;
  if (kind != GalilReplyKind::kRejected) return {kind, framer_.data()};

  // '?': ask why, unless TC1 itself was refused.
  if (command == "TC1") {
    throw GalilCommandRejected(std::string(command), -1, "",
                               Describe(command) + ": rejected ('?')");
  }
  int code = -1;
  std::string text;
  std::string why;
  try {
    const GalilReplyView tell = Command("TC1", timeout);
    const std::string_view data = tell.data;
    const std::size_t space = data.find(' ');
    text = std::string(space == std::string_view::npos ? "" : data.substr(space + 1));
    try {
      code = static_cast<int>(ParseGalilNumber(data.substr(0, space)));
      why = std::to_string(code) + " " + text;
    } catch (const GalilProtocolError&) {
      why = "TC1 answered '" + EscapeForMessage(data) + "'";
    }
  } catch (const GalilError& e) {
    why = "TC1 failed: " + std::string(e.what());
  }
  throw GalilCommandRejected(std::string(command), code, text,
                             Describe(command) + ": rejected ('?'), TC1: " + why);
}

void GalilConnection::CommandNumbers(std::string_view command, std::span<double> values,
                                     std::chrono::nanoseconds timeout) {
  const GalilReplyView reply = Command(command, timeout);
  if (reply.kind != GalilReplyKind::kData) {
    FailProtocol(Describe(command) + ": expected " + std::to_string(values.size()) +
                 " numbers, got a bare ':'");
  }
  try {
    ParseGalilNumbers(reply.data, values);
  } catch (const GalilProtocolError& e) {
    FailProtocol(Describe(command) + ": " + e.what());
  }
}

void GalilConnection::CommandAccepted(std::string_view command, std::chrono::nanoseconds timeout) {
  const GalilReplyView reply = Command(command, timeout);
  if (reply.kind != GalilReplyKind::kAccepted) {
    FailProtocol(Describe(command) + ": expected ':', got data '" + EscapeForMessage(reply.data) +
                 "'");
  }
}

}  // namespace armguard::drivers
