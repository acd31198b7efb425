#pragma once
/// @file
/// Framing and parsing of the replies of a Galil DMC controller's Ethernet
/// command port.
///
/// Every command the host sends (ASCII, terminated by a carriage return) is
/// answered by exactly one reply:
///
///   ":"                 accepted, no data (e.g. "SH AB")
///   "<line>\r\n...:"    accepted with data: one or more lines, each ended by
///                       CR LF, then the colon (e.g. "MG _TPA" -> " 12.0000\r\n:")
///   "?"                 rejected; "TC1" then tells why ("1 Unrecognized command")
///
/// A reply is framed by these bytes, never by a fixed size: it can arrive in
/// pieces over several reads, and one read can hold several replies (and the
/// start of the next). GalilReplyFramer consumes a byte stream incrementally
/// into a fixed-capacity buffer: it never allocates and never writes past its
/// buffer, and it rejects what is not a reply (control or non-ASCII bytes, a CR
/// without LF, a '?' after data, lines or replies longer than the limits below)
/// with a message that says what was wrong and where.
///
/// The numeric helpers parse the data of interrogation replies: Galil prints
/// numbers in fixed point ("-3.0000", " 1234.0000", "21", optionally with a
/// space where a '+' sign would go), separated by commas (TP, TV, "OF ?,?") or
/// spaces (MG with several operands). They reject empty fields, a wrong number
/// of fields, exponents, hexadecimal ("$0015", the PF/VF negative formats),
/// "nan"/"inf" and anything else that is not such a number.

#include <array>
#include <cstddef>
#include <span>
#include <string>
#include <string_view>

#include "armguard/drivers/galil/galil_errors.h"

namespace armguard::drivers {

/// Longest data line accepted in a reply, in bytes without the CR LF. The
/// longest reply here is the driver's measurement of eight joints: MG of 25
/// operands (TIME, then _TP, _TV and _MO of each axis), up to about 13 + 8 x
/// (11 + 12 + 7) = 253 characters with their separators after an hour's
/// TIME and at full speed; 512 leaves room while catching a stream that
/// never ends a line.
inline constexpr std::size_t kGalilMaxLineLength = 512;
/// Longest reply accepted, all data lines with their separators.
inline constexpr std::size_t kGalilMaxReplyLength = 1024;

/// What a complete reply said.
enum class GalilReplyKind {
  kAccepted,  ///< ":" with no data
  kData,      ///< one or more data lines, then ":"
  kRejected   ///< "?"
};

/// Returns "accepted", "data" or "rejected".
const char* ToString(GalilReplyKind kind);

/// Incremental framer of the controller's reply stream.
///
///   GalilReplyFramer framer;
///   std::size_t used = 0;
///   switch (framer.Consume(bytes, &used)) { ... }
///
/// Consume() stops right after the end of one reply, so bytes that follow it
/// stay with the caller for the next reply.
class GalilReplyFramer {
 public:
  /// Outcome of Consume().
  enum class Status {
    kNeedMore,  ///< every byte was consumed and no reply is complete yet
    kComplete,  ///< a reply is complete: see kind() and data()
    kError      ///< the stream is not a valid reply: see error()
  };

  GalilReplyFramer() = default;

  /// Consumes bytes of `input` until a reply is complete, the input ends or an
  /// error is found; `*consumed` receives how many bytes were used (on error,
  /// up to and including the offending byte). After kComplete the next call
  /// starts a new reply; after kError every call returns kError until Reset().
  Status Consume(std::span<const char> input, std::size_t* consumed);

  /// Kind of the last complete reply.
  GalilReplyKind kind() const { return kind_; }
  /// Data of the last complete reply: its lines joined by '\n', without the
  /// final CR LF and colon ("" for ':' and '?'). Valid until the next
  /// Consume() or Reset().
  std::string_view data() const { return {data_.data(), data_size_}; }
  /// Why the stream was rejected (after kError), e.g. "byte 0x07 at offset 3
  /// of the reply is not printable ASCII".
  std::string_view error() const { return {error_.data(), error_size_}; }
  /// True when bytes of an unfinished reply have been consumed.
  bool in_reply() const { return state_ == State::kError || (!finished_ && offset_ > 0); }

  /// Forgets any partial reply and any error.
  void Reset();

 private:
  enum class State { kLineStart, kInLine, kExpectLineFeed, kError };

  Status Fail(const char* what, char byte);
  void FinishReply(GalilReplyKind kind);

  State state_ = State::kLineStart;
  GalilReplyKind kind_ = GalilReplyKind::kAccepted;
  bool finished_ = false;      // the previous call returned kComplete
  std::size_t line_size_ = 0;  // bytes of the current line so far
  std::size_t offset_ = 0;     // bytes of the current reply so far
  std::size_t lines_ = 0;      // complete lines of the current reply
  std::array<char, kGalilMaxReplyLength> data_{};
  std::size_t data_size_ = 0;
  std::array<char, 160> error_{};
  std::size_t error_size_ = 0;
};

/// Parses one Galil number: optional leading spaces, an optional sign ('-',
/// '+' or a space in its place), digits with an optional fraction ("12",
/// "-3.0000", ".5"). Throws GalilProtocolError naming the text otherwise
/// (exponents, hexadecimal, nan/inf, trailing characters, empty text).
double ParseGalilNumber(std::string_view text);

/// Parses exactly `values.size()` numbers from one data line, separated by
/// commas and/or spaces (" 1.0000 -2.0000", "0,0", "-9, 5"), or by nothing but
/// the sign of the next one (" 1.0000-2.0000"). Throws
/// GalilProtocolError when the data has several lines, an empty field, a
/// field that is not a number, or a different number of fields, with a
/// message that quotes the data (non-printable bytes escaped) and says how
/// many fields were expected. Does not allocate unless it throws.
void ParseGalilNumbers(std::string_view data, std::span<double> values);

/// `text` with every byte outside printable ASCII written as \xNN, CR as \r,
/// LF as \n, cut to `max_length` characters of input (then "..."). For error
/// messages.
std::string EscapeForMessage(std::string_view text, std::size_t max_length = 80);

}  // namespace armguard::drivers
