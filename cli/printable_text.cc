#include "armguard/cli/printable_text.h"

#include <cstdio>

namespace armguard::cli {

namespace {

void AppendEscaped(std::string* out, unsigned char byte) {
  char code[5];
  std::snprintf(code, sizeof code, "\\x%02x", byte);
  out->append(code);
}

// Bytes of the UTF-8 sequence that starts at text[k] (2 to 4), or 0 when it
// is not a valid, shortest, printable one (C1 controls count as not).
std::size_t Utf8Length(std::string_view text, std::size_t k) {
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(text[i]); };
  const unsigned char lead = byte(k);
  std::size_t length = 0;
  unsigned int code = 0;
  if (lead >= 0xc2 && lead <= 0xdf) {
    length = 2;
    code = lead & 0x1fu;
  } else if (lead >= 0xe0 && lead <= 0xef) {
    length = 3;
    code = lead & 0x0fu;
  } else if (lead >= 0xf0 && lead <= 0xf4) {
    length = 4;
    code = lead & 0x07u;
  } else {
    return 0;
  }
  if (k + length > text.size()) return 0;
  for (std::size_t i = 1; i < length; ++i) {
    if ((byte(k + i) & 0xc0u) != 0x80u) return 0;
    code = (code << 6) | (byte(k + i) & 0x3fu);
  }
  const bool shortest =
      (length == 3 && code >= 0x800) || (length == 4 && code >= 0x10000) || length == 2;
  const bool valid = shortest && code <= 0x10ffff && !(code >= 0xd800 && code <= 0xdfff);
  const bool c1_control = code >= 0x80 && code <= 0x9f;
  return valid && !c1_control ? length : 0;
}

}  // namespace

std::string PrintableText(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t k = 0; k < text.size();) {
    const auto byte = static_cast<unsigned char>(text[k]);
    if (byte >= 0x20 && byte < 0x7f) {
      out.push_back(static_cast<char>(byte));
      ++k;
    } else if (byte >= 0x80) {
      const std::size_t length = Utf8Length(text, k);
      if (length > 0) {
        out.append(text.substr(k, length));
        k += length;
      } else {
        AppendEscaped(&out, byte);
        ++k;
      }
    } else {
      AppendEscaped(&out, byte);
      ++k;
    }
  }
  return out;
}

}  // namespace armguard::cli
