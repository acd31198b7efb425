#pragma once
/// @file
/// Text from a file or the command line made safe to print: a message that
/// echoes a value must not be cut at a NUL byte nor send escape sequences
/// to the terminal.

#include <string>
#include <string_view>

namespace armguard::cli {

/// `text` with every byte that is not printable shown as \xNN: control
/// characters (C0, DEL, and the C1 controls U+0080-U+009F, which some
/// terminals obey), and bytes that are not part of valid UTF-8. A
/// backslash stays as it is; printable UTF-8 (é, °) stays.
std::string PrintableText(std::string_view text);

}  // namespace armguard::cli
