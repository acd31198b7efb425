// Framing and number parsing of Galil replies (drivers/galil/galil_reply_parser.h).

#include "armguard/drivers/galil/galil_reply_parser.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>
#include <string>
#include <vector>

// Counts heap allocations so that a test can show the parser's hot path
// allocates nothing.
namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// Out of line, so that GCC does not pair the malloc and free it would see
// inlined at each call site (-Wmismatched-new-delete).
[[gnu::noinline]] void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace armguard::drivers {
namespace {

using Status = GalilReplyFramer::Status;

struct Reply {
  GalilReplyKind kind;
  std::string data;
  bool operator==(const Reply&) const = default;
};

// Feeds `stream` in chunks of the given sizes (cycling) and collects replies;
// fails the test on a framing error.
std::vector<Reply> Frame(const std::string& stream, const std::vector<std::size_t>& chunks) {
  GalilReplyFramer framer;
  std::vector<Reply> replies;
  std::size_t position = 0;
  std::size_t chunk_index = 0;
  while (position < stream.size()) {
    const std::size_t chunk =
        std::min(chunks[chunk_index++ % chunks.size()], stream.size() - position);
    std::span<const char> piece(stream.data() + position, chunk);
    while (!piece.empty()) {
      std::size_t used = 0;
      const Status status = framer.Consume(piece, &used);
      EXPECT_LE(used, piece.size());
      EXPECT_NE(status, Status::kError) << framer.error();
      if (status == Status::kError) return replies;
      if (status == Status::kComplete) {
        replies.push_back({framer.kind(), std::string(framer.data())});
      }
      piece = piece.subspan(used);
    }
    position += chunk;
  }
  EXPECT_FALSE(framer.in_reply()) << "stream ended inside a reply";
  return replies;
}

// Feeds `stream` whole; returns the framer's error (empty if none).
std::string FrameError(const std::string& stream) {
  GalilReplyFramer framer;
  std::span<const char> rest(stream.data(), stream.size());
  while (!rest.empty()) {
    std::size_t used = 0;
    const Status status = framer.Consume(rest, &used);
    if (status == Status::kError) return std::string(framer.error());
    rest = rest.subspan(used);
  }
  return "";
}

TEST(GalilReplyFramer, AcceptedDataAndRejected) {
  EXPECT_EQ(Frame(":", {64}), (std::vector<Reply>{{GalilReplyKind::kAccepted, ""}}));
  EXPECT_EQ(Frame(" 12.0000\r\n:", {64}),
            (std::vector<Reply>{{GalilReplyKind::kData, " 12.0000"}}));
  EXPECT_EQ(Frame("?", {64}), (std::vector<Reply>{{GalilReplyKind::kRejected, ""}}));
  EXPECT_EQ(Frame("1 Unrecognized command\r\n:", {64}),
            (std::vector<Reply>{{GalilReplyKind::kData, "1 Unrecognized command"}}));
}

TEST(GalilReplyFramer, MultiLineAndEmptyLineData) {
  EXPECT_EQ(Frame("DMC4020 Rev 1.2h\r\nsecond line\r\n:", {64}),
            (std::vector<Reply>{{GalilReplyKind::kData, "DMC4020 Rev 1.2h\nsecond line"}}));
  EXPECT_EQ(Frame("\r\n:", {64}), (std::vector<Reply>{{GalilReplyKind::kData, ""}}));
}

TEST(GalilReplyFramer, SeveralRepliesInOneRead) {
  const std::string stream = ":?-3.0000,0.0000\r\n::1 Unrecognized command\r\n:?";
  const std::vector<Reply> expected = {{GalilReplyKind::kAccepted, ""},
                                       {GalilReplyKind::kRejected, ""},
                                       {GalilReplyKind::kData, "-3.0000,0.0000"},
                                       {GalilReplyKind::kAccepted, ""},
                                       {GalilReplyKind::kData, "1 Unrecognized command"},
                                       {GalilReplyKind::kRejected, ""}};
  EXPECT_EQ(Frame(stream, {stream.size()}), expected);
}

TEST(GalilReplyFramer, ConsumeStopsRightAfterOneReply) {
  GalilReplyFramer framer;
  const std::string stream = " 1\r\n: 2\r\n:";
  std::size_t used = 0;
  ASSERT_EQ(framer.Consume(stream, &used), Status::kComplete);
  EXPECT_EQ(used, 5u);
  EXPECT_EQ(framer.data(), " 1");
  ASSERT_EQ(framer.Consume(std::span<const char>(stream).subspan(used), &used), Status::kComplete);
  EXPECT_EQ(framer.data(), " 2");
}

TEST(GalilReplyFramer, RepliesSplitAcrossReadsAtEveryPoint) {
  const std::string stream = ": 1234.0000 -56.0000 0.0000 3.5000\r\n:?4 Operand error\r\n:0,0\r\n:";
  const std::vector<Reply> whole = Frame(stream, {stream.size()});
  ASSERT_EQ(whole.size(), 5u);
  // Byte by byte, every two-piece split, and seeded random chunkings.
  EXPECT_EQ(Frame(stream, {1}), whole);
  for (std::size_t split = 1; split < stream.size(); ++split) {
    EXPECT_EQ(Frame(stream, {split, stream.size()}), whole) << "split at " << split;
  }
  std::mt19937 random(12345);
  std::uniform_int_distribution<std::size_t> size(1, 9);
  for (int trial = 0; trial < 500; ++trial) {
    std::vector<std::size_t> chunks(7);
    for (auto& c : chunks) c = size(random);
    EXPECT_EQ(Frame(stream, chunks), whole) << "trial " << trial;
  }
}

TEST(GalilReplyFramer, RejectsGarbage) {
  EXPECT_NE(FrameError(std::string("\x01\x02\x03", 3)).find("not printable"), std::string::npos);
  EXPECT_NE(FrameError("12\x7f:").find("0x7f at offset 2"), std::string::npos);
  EXPECT_NE(FrameError(std::string("1\0", 2)).find("0x00"), std::string::npos);
  EXPECT_NE(FrameError("\xff\xfe").find("0xff"), std::string::npos);
  EXPECT_NE(FrameError("12\n:").find("not printable ASCII and not CR"), std::string::npos);
  EXPECT_NE(FrameError("12\rX").find("CR not followed by LF"), std::string::npos);
  EXPECT_NE(FrameError("12\r\n?").find("'?' after data"), std::string::npos);
}

TEST(GalilReplyFramer, RejectsOverlongLinesAndReplies) {
  EXPECT_EQ(FrameError(std::string(kGalilMaxLineLength, '1') + "\r\n:"), "");
  EXPECT_NE(FrameError(std::string(kGalilMaxLineLength + 1, '1')).find("512-byte"),
            std::string::npos);
  std::string many_lines;
  for (int i = 0; i < 5; ++i) many_lines += std::string(250, '2') + "\r\n";
  EXPECT_NE(FrameError(many_lines + ":").find("1024-byte"), std::string::npos);
  // A stream that never ends a line is rejected once the limit is hit, not
  // buffered for ever.
  GalilReplyFramer framer;
  const std::string endless(4096, '7');
  std::size_t used = 0;
  EXPECT_EQ(framer.Consume(endless, &used), Status::kError);
  EXPECT_EQ(used, kGalilMaxLineLength + 1);
}

TEST(GalilReplyFramer, StaysInErrorUntilReset) {
  GalilReplyFramer framer;
  std::size_t used = 0;
  ASSERT_EQ(framer.Consume(std::string("\x07"), &used), Status::kError);
  EXPECT_EQ(framer.Consume(std::string(":"), &used), Status::kError);
  EXPECT_EQ(used, 0u);
  framer.Reset();
  EXPECT_EQ(framer.Consume(std::string(":"), &used), Status::kComplete);
  EXPECT_EQ(framer.kind(), GalilReplyKind::kAccepted);
}

TEST(GalilReplyFramer, RandomBytesNeverOverrun) {
  // Arbitrary streams (biased towards the framing bytes) must end in a reply,
  // a need for more, or an error; never consume past the input or hand out
  // more data than the limit.
  std::mt19937 random(2024);
  const char alphabet[] = {':', '?', '\r', '\n',   ' ',    '1',   '-',
                           '.', ',', 'A',  '\x00', '\x1b', '\xff'};
  std::uniform_int_distribution<int> pick(0, sizeof(alphabet) - 1);
  std::uniform_int_distribution<int> length(1, 3000);
  for (int trial = 0; trial < 2000; ++trial) {
    std::string stream(length(random), ' ');
    for (char& c : stream) c = alphabet[pick(random)];
    GalilReplyFramer framer;
    std::span<const char> rest(stream);
    while (!rest.empty()) {
      std::size_t used = 0;
      const Status status = framer.Consume(rest, &used);
      ASSERT_LE(used, rest.size());
      if (status == Status::kError) break;
      if (status == Status::kComplete) {
        ASSERT_LE(framer.data().size(), kGalilMaxReplyLength);
      } else {
        ASSERT_EQ(used, rest.size());
      }
      rest = rest.subspan(used);
    }
  }
}

TEST(ParseGalilNumber, AcceptsGalilFixedPoint) {
  EXPECT_EQ(ParseGalilNumber("12"), 12.0);
  EXPECT_EQ(ParseGalilNumber("-3.0000"), -3.0);
  EXPECT_EQ(ParseGalilNumber(" 1234.5678"), 1234.5678);
  EXPECT_EQ(ParseGalilNumber("+5"), 5.0);
  EXPECT_EQ(ParseGalilNumber(".5"), 0.5);
  EXPECT_EQ(ParseGalilNumber("5."), 5.0);
  EXPECT_EQ(ParseGalilNumber("-0.0001"), -0.0001);
  EXPECT_EQ(ParseGalilNumber("0000000021"), 21.0);  // PF 10.0 with leading zeros
  EXPECT_EQ(ParseGalilNumber("2147483647.9999"), 2147483647.9999);
  EXPECT_EQ(ParseGalilNumber("-2147483648"), -2147483648.0);
}

TEST(ParseGalilNumber, RejectsWhatGalilDoesNotPrint) {
  for (const char* text : {"", " ", "-", ".", "1e3", "1E3", "$0015", "nan", "inf", "-inf", "1.2.3",
                           "--1", "1 2", "0x10", "12abc", "1,2", "- 1", "1 "}) {
    EXPECT_THROW(ParseGalilNumber(text), GalilProtocolError) << "'" << text << "'";
  }
  try {
    ParseGalilNumber("$0015");
    FAIL();
  } catch (const GalilProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("'$0015' is not a Galil number"), std::string::npos);
  }
}

TEST(ParseGalilNumbers, MgAndInterrogationFormats) {
  std::array<double, 4> four{};
  ParseGalilNumbers(" 1234.0000 -56.0000 0.0000 3.5000", four);
  EXPECT_EQ(four, (std::array<double, 4>{1234.0, -56.0, 0.0, 3.5}));
  std::array<double, 2> two{};
  ParseGalilNumbers("0,0", two);
  EXPECT_EQ(two, (std::array<double, 2>{0.0, 0.0}));
  ParseGalilNumbers("-9, 5", two);
  EXPECT_EQ(two, (std::array<double, 2>{-9.0, 5.0}));
  ParseGalilNumbers(" 7 , -8 ", two);
  EXPECT_EQ(two, (std::array<double, 2>{7.0, -8.0}));
  ParseGalilNumbers("-3.0000,0.0000", two);
  EXPECT_EQ(two, (std::array<double, 2>{-3.0, 0.0}));
  ParseGalilNumbers(" 1.0000-2.0000", two);
  EXPECT_EQ(two, (std::array<double, 2>{1.0, -2.0}));
  ParseGalilNumbers("-1.-2", two);
  EXPECT_EQ(two, (std::array<double, 2>{-1.0, -2.0}));
}

TEST(ParseGalilNumbers, RejectsWrongFieldCountsAndNonNumbers) {
  std::array<double, 4> four{};
  const auto message = [&](const std::string& data) {
    try {
      ParseGalilNumbers(data, four);
    } catch (const GalilProtocolError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(" 1.0000 2.0000 3.0000").find("reply has 3 fields"), std::string::npos);
  EXPECT_NE(message(" 1.0000 2.0000 3.0000").find("expected 4 numbers"), std::string::npos);
  EXPECT_NE(message("1 2 3 4 5").find("more than 4 fields"), std::string::npos);
  EXPECT_NE(message("1,,2,3").find("empty field 2"), std::string::npos);
  EXPECT_NE(message("1,2,3,").find("empty field 4"), std::string::npos);
  EXPECT_NE(message("").find("no numbers"), std::string::npos);
  EXPECT_NE(message("1,abc,3,4").find("field 2 'abc' is not a Galil number"), std::string::npos);
  EXPECT_NE(message("1,2\n3,4").find("several lines"), std::string::npos);
  EXPECT_NE(message("1 2 3 nan").find("field 4 'nan'"), std::string::npos);
  EXPECT_NE(message("1 2 3 4-5").find("more than 4 fields"), std::string::npos);
  EXPECT_NE(message("1 2 3 --4").find("field 4 '--4'"), std::string::npos);
  EXPECT_NE(message(std::string("1 2 3 \x01")).find("\\x01"), std::string::npos);
}

TEST(GalilReplyParser, ValidRepliesDoNotAllocate) {
  GalilReplyFramer framer;
  const std::string stream = " 1234.0000 -56.0000 0.0000 3.5000\r\n::?";
  std::array<double, 4> values{};
  const long before = g_allocations.load();
  for (int i = 0; i < 1000; ++i) {
    std::span<const char> rest(stream);
    while (!rest.empty()) {
      std::size_t used = 0;
      if (framer.Consume(rest, &used) == Status::kComplete &&
          framer.kind() == GalilReplyKind::kData) {
        ParseGalilNumbers(framer.data(), values);
      }
      rest = rest.subspan(used);
    }
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_EQ(values[1], -56.0);
  // The counter does see allocations.
  ::operator delete(::operator new(16));
  EXPECT_EQ(g_allocations.load() - before, 1);
}

TEST(EscapeForMessage, EscapesAndCuts) {
  EXPECT_EQ(EscapeForMessage(std::string("a\r\n\x01\\", 5)), "a\\r\\n\\x01\\\\");
  EXPECT_EQ(EscapeForMessage("abcdef", 3), "abc...");
}

}  // namespace
}  // namespace armguard::drivers
