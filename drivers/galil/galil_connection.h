#pragma once
/// @file
/// GalilConnection: one TCP connection to a Galil DMC controller's command
/// port, on Boost.Asio.
///
/// Galil's advice for TCP is one command per line, waiting for its colon (or
/// question mark) before sending the next, with Nagle's algorithm off; this
/// class does exactly that. Command() sends "<command>\r" and frames the reply
/// with GalilReplyFramer under a per-call deadline. A '?' is followed at once by
/// "TC1" and becomes a GalilCommandRejected carrying TC1's code and text.
///
/// Buffers are fixed arrays, and a command uses the socket's non-blocking
/// calls with ppoll() for its deadline (Asio's asynchronous operations would
/// allocate a handler each when started outside io_context::run), so a
/// command in steady state does not allocate; only failures, which throw, do.
///
/// After a timeout the late reply may still arrive: the connection remembers
/// how many replies are outstanding and discards them before the reply of the
/// next command, so that the zero-torque / motors-off commands of a fault
/// path read their own replies.

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>

#include "armguard/drivers/galil/galil_errors.h"
#include "armguard/drivers/galil/galil_reply_parser.h"

namespace armguard::drivers {

/// Longest command accepted by Command(), without the terminator.
inline constexpr std::size_t kGalilMaxCommandLength = 200;

/// The result of one Command(): what the controller answered.
struct GalilReplyView {
  GalilReplyKind kind = GalilReplyKind::kAccepted;  ///< never kRejected
  std::string_view data;                            ///< valid until the next call on the connection
};

/// The connection of the file comment. Not thread-safe: one user at a time.
class GalilConnection {
 public:
  /// Not connected; Connect() opens it.
  GalilConnection();
  /// Close()s the connection.
  ~GalilConnection();
  GalilConnection(const GalilConnection&) = delete;
  GalilConnection& operator=(const GalilConnection&) = delete;

  /// Connects to host:port (host is a name or a numeric address) within
  /// `timeout`, and turns Nagle's algorithm off. Throws GalilTimeoutError or
  /// GalilConnectionError (refused, unreachable, unknown host) naming the
  /// address. Closes any previous connection first.
  void Connect(const std::string& host, std::uint16_t port, std::chrono::nanoseconds timeout);

  /// Sends `command` (no CR, at most kGalilMaxCommandLength bytes) and waits
  /// at most `timeout` for its reply. Throws:
  ///   GalilCommandRejected  the controller answered '?' (with TC1's answer,
  ///                         read within another `timeout`);
  ///   GalilTimeoutError     no complete reply in time;
  ///   GalilConnectionError  not connected, or the peer closed/reset;
  ///   GalilProtocolError    the reply is malformed, or bytes arrived unasked;
  ///   std::invalid_argument the command is empty, too long or holds CR/LF.
  /// A connection error closes the connection. A protocol error leaves it
  /// open but out of step (a garbage reply may have held or lost frame
  /// ends): the next Command() resynchronizes first (Resynchronize()).
  GalilReplyView Command(std::string_view command, std::chrono::nanoseconds timeout);

  /// Command() whose reply must be one line of exactly values.size() numbers
  /// (e.g. "MG _TPA,_TPB,_TVA,_TVB"); throws GalilProtocolError otherwise,
  /// naming the command.
  void CommandNumbers(std::string_view command, std::span<double> values,
                      std::chrono::nanoseconds timeout);

  /// Command() that must be answered by a bare ':' (e.g. "SH AB").
  void CommandAccepted(std::string_view command, std::chrono::nanoseconds timeout);

  /// Brings the reply stream back in step after a protocol error: discards
  /// every byte buffered or arriving, sends "MG n" with a number n used once,
  /// and reads until n's reply has been seen, within `timeout`. Throws
  /// GalilTimeoutError (the connection stays out of step) or
  /// GalilConnectionError. Allocates nothing.
  void Resynchronize(std::chrono::nanoseconds timeout);
  /// The stream is out of step (a protocol error since the last resync).
  bool out_of_step() const { return out_of_step_; }
  /// Resynchronizations that succeeded.
  long resynchronizations() const { return resynchronizations_; }

  /// Shuts the connection down and closes it; safe to call at any time.
  void Close();
  /// True while the socket is open (Connect() succeeded, no Close() or
  /// closing error since).
  bool is_open() const;
  /// "host:port" of the last Connect() ("" before).
  const std::string& address() const { return address_; }

  /// Send-to-reply time of the last Command() that got its reply.
  std::chrono::nanoseconds last_round_trip() const { return last_round_trip_; }
  /// This end's port of the open connection (0 when closed): the PORT that
  /// TH shows at the end of this connection's handle line.
  std::uint16_t local_port() const;
  /// This end's IP address of the open connection ("" when closed).
  std::string local_address() const;
  /// True when Nagle's algorithm is off on the open connection.
  bool no_delay() const;
  /// Replies still expected from commands that timed out.
  int outstanding_replies() const { return outstanding_replies_; }

 private:
  enum class Outcome { kDone, kTimeout, kError };

  /// Writes tx_[0, size) by the deadline.
  void Send(std::size_t size, std::chrono::steady_clock::time_point deadline,
            std::string_view command);
  /// Reads until the framer completes one reply (discarding outstanding
  /// replies first); returns its kind, data in framer_.
  GalilReplyKind ReceiveReply(std::chrono::steady_clock::time_point deadline,
                              std::string_view command);
  /// Runs the io_context until `*done` or the deadline; cancels on timeout.
  Outcome RunUntil(const bool* done, std::chrono::steady_clock::time_point deadline);
  [[noreturn]] void FailConnection(const std::string& what);
  [[noreturn]] void FailProtocol(const std::string& what);
  std::string Describe(std::string_view command) const;

  boost::asio::io_context io_;
  boost::asio::ip::tcp::socket socket_;
  std::string address_;
  GalilReplyFramer framer_;
  std::array<char, kGalilMaxCommandLength + 1> tx_{};
  std::array<char, 4096> rx_{};
  std::size_t rx_begin_ = 0;  // unframed bytes are rx_[rx_begin_, rx_end_)
  std::size_t rx_end_ = 0;
  int outstanding_replies_ = 0;
  bool out_of_step_ = false;
  long resync_marker_ = 0;
  long resynchronizations_ = 0;
  std::chrono::nanoseconds last_round_trip_{0};
};

}  // namespace armguard::drivers
