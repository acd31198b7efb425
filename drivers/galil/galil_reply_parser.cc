#include "armguard/drivers/galil/galil_reply_parser.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <system_error>

namespace armguard::drivers {
namespace {

bool IsPrintable(char byte) { return byte >= 0x20 && byte <= 0x7e; }
bool IsDigit(char byte) { return byte >= '0' && byte <= '9'; }

}  // namespace

const char* ToString(GalilReplyKind kind) {
  switch (kind) {
    case GalilReplyKind::kAccepted:
      return "accepted";
    case GalilReplyKind::kData:
      return "data";
    case GalilReplyKind::kRejected:
      return "rejected";
  }
  return "unknown";
}

void GalilReplyFramer::Reset() {
  state_ = State::kLineStart;
  kind_ = GalilReplyKind::kAccepted;
  finished_ = false;
  line_size_ = 0;
  offset_ = 0;
  lines_ = 0;
  data_size_ = 0;
  error_size_ = 0;
}

GalilReplyFramer::Status GalilReplyFramer::Fail(const char* what, char byte) {
  const int written =
      std::snprintf(error_.data(), error_.size(), "%s (byte 0x%02x at offset %zu of the reply)",
                    what, static_cast<unsigned>(static_cast<unsigned char>(byte)), offset_);
  error_size_ = written < 0 ? 0 : std::min(static_cast<std::size_t>(written), error_.size() - 1);
  state_ = State::kError;
  return Status::kError;
}

void GalilReplyFramer::FinishReply(GalilReplyKind kind) {
  kind_ = kind;
  // Lines are stored with a '\n' after each; the data ends without one.
  if (data_size_ > 0) --data_size_;
  finished_ = true;
  state_ = State::kLineStart;
}

GalilReplyFramer::Status GalilReplyFramer::Consume(std::span<const char> input,
                                                   std::size_t* consumed) {
  *consumed = 0;
  if (state_ == State::kError) return Status::kError;
  if (finished_) {
    // The previous reply was handed out; start the next one.
    finished_ = false;
    line_size_ = 0;
    offset_ = 0;
    lines_ = 0;
    data_size_ = 0;
  }
  for (std::size_t i = 0; i < input.size(); ++i) {
    const char byte = input[i];
    *consumed = i + 1;
    switch (state_) {
      case State::kLineStart:
        if (byte == ':') {
          ++offset_;
          FinishReply(lines_ == 0 ? GalilReplyKind::kAccepted : GalilReplyKind::kData);
          return Status::kComplete;
        }
        if (byte == '?') {
          if (lines_ > 0)
            return Fail("'?' after data lines: a reply is data then ':', or a bare '?'", byte);
          ++offset_;
          FinishReply(GalilReplyKind::kRejected);
          return Status::kComplete;
        }
        [[fallthrough]];
      case State::kInLine:
        if (byte == '\r') {
          state_ = State::kExpectLineFeed;
          ++offset_;
          break;
        }
        if (!IsPrintable(byte)) return Fail("not printable ASCII and not CR", byte);
        if (line_size_ >= kGalilMaxLineLength) {
          return Fail("data line longer than the 512-byte limit", byte);
        }
        // One byte stays free for the '\n' that ends the line.
        if (data_size_ + 1 >= data_.size()) {
          return Fail("reply longer than the 1024-byte limit", byte);
        }
        data_[data_size_++] = byte;
        ++line_size_;
        ++offset_;
        state_ = State::kInLine;
        break;
      case State::kExpectLineFeed:
        if (byte != '\n') return Fail("CR not followed by LF", byte);
        data_[data_size_++] = '\n';
        ++offset_;
        ++lines_;
        line_size_ = 0;
        state_ = State::kLineStart;
        break;
      case State::kError:
        return Status::kError;
    }
  }
  return Status::kNeedMore;
}

std::string EscapeForMessage(std::string_view text, std::size_t max_length) {
  std::string out;
  const std::size_t n = std::min(text.size(), max_length);
  out.reserve(n + 8);
  for (std::size_t i = 0; i < n; ++i) {
    const char byte = text[i];
    if (byte == '\r') {
      out += "\\r";
    } else if (byte == '\n') {
      out += "\\n";
    } else if (byte == '\\') {
      out += "\\\\";
    } else if (IsPrintable(byte)) {
      out += byte;
    } else {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "\\x%02x",
                    static_cast<unsigned>(static_cast<unsigned char>(byte)));
      out += hex;
    }
  }
  if (text.size() > max_length) out += "...";
  return out;
}

namespace {

// Validates the shape of a Galil number; returns the text from_chars should
// read (sign and digits, no leading '+' or space) or an empty view.
std::string_view NumberBody(std::string_view text, bool* negative) {
  std::size_t i = 0;
  while (i < text.size() && text[i] == ' ') ++i;
  *negative = false;
  if (i < text.size() && (text[i] == '-' || text[i] == '+')) {
    *negative = text[i] == '-';
    ++i;
  }
  const std::size_t start = i;
  std::size_t digits = 0;
  while (i < text.size() && IsDigit(text[i])) {
    ++i;
    ++digits;
  }
  if (i < text.size() && text[i] == '.') {
    ++i;
    while (i < text.size() && IsDigit(text[i])) {
      ++i;
      ++digits;
    }
  }
  if (digits == 0 || i != text.size()) return {};
  return text.substr(start);
}

const char kNumberForm[] =
    " (accepted: optional sign, digits, optional '.' and digits, e.g. -3.0000; "
    "no exponent, hex or nan/inf)";

// Parses a Galil number into *value; false when `text` is not one.
bool TryParseNumber(std::string_view text, double* value) {
  bool negative = false;
  const std::string_view body = NumberBody(text, &negative);
  if (body.empty()) return false;
  const auto result =
      std::from_chars(body.data(), body.data() + body.size(), *value, std::chars_format::fixed);
  if (result.ec != std::errc() || result.ptr != body.data() + body.size()) return false;
  if (negative) *value = -*value;
  return true;
}

}  // namespace

double ParseGalilNumber(std::string_view text) {
  double value = 0.0;
  if (!TryParseNumber(text, &value)) {
    throw GalilProtocolError("'" + EscapeForMessage(text) + "' is not a Galil number" +
                             kNumberForm);
  }
  return value;
}

void ParseGalilNumbers(std::string_view data, std::span<double> values) {
  const auto context = [&] {
    return " in reply '" + EscapeForMessage(data) + "' (expected " + std::to_string(values.size()) +
           " numbers)";
  };
  if (data.find('\n') != std::string_view::npos) {
    throw GalilProtocolError("reply has several lines where one line of numbers was expected" +
                             context());
  }
  std::size_t count = 0;
  std::size_t i = 0;
  const std::size_t n = data.size();
  while (true) {
    // A field: leading spaces, then everything up to the next ',' or the
    // space that follows a number.
    while (i < n && data[i] == ' ') ++i;
    if (i == n || data[i] == ',') {
      if (count == 0 && i == n) {
        throw GalilProtocolError("reply has no numbers" + context());
      }
      throw GalilProtocolError("empty field " + std::to_string(count + 1) + context());
    }
    // A sign right after a digit also starts a new field: MG may print
    // consecutive operands with only the sign between them ("1.0000-2.0000").
    std::size_t end = i;
    if (data[end] == '-' || data[end] == '+') ++end;
    while (end < n && data[end] != ',' && data[end] != ' ' &&
           !((data[end] == '-' || data[end] == '+') &&
             (IsDigit(data[end - 1]) || data[end - 1] == '.'))) {
      ++end;
    }
    if (count == values.size()) {
      throw GalilProtocolError("reply has more than " + std::to_string(values.size()) + " fields" +
                               context());
    }
    const std::string_view field = data.substr(i, end - i);
    if (!TryParseNumber(field, &values[count])) {
      throw GalilProtocolError("field " + std::to_string(count + 1) + " '" +
                               EscapeForMessage(field) + "' is not a Galil number" + context() +
                               kNumberForm);
    }
    ++count;
    // A field ends at a space or a comma; spaces around a comma belong to it.
    i = end;
    while (i < n && data[i] == ' ') ++i;
    if (i == n) break;
    if (data[i] == ',') ++i;
  }
  if (count != values.size()) {
    throw GalilProtocolError("reply has " + std::to_string(count) + " fields" + context());
  }
}

}  // namespace armguard::drivers
