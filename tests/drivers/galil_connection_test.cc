// GalilConnection against scripted loopback servers.

#include "armguard/drivers/galil/galil_connection.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <functional>
#include <new>
#include <string>
#include <thread>

#include <boost/asio.hpp>

namespace {
// Per thread: the scripted server allocates freely on its own thread.
thread_local long t_allocations = 0;
}  // namespace

// Out of line, so that GCC does not pair the malloc and free it would see
// inlined at each call site (-Wmismatched-new-delete).
[[gnu::noinline]] void* operator new(std::size_t size) {
  ++t_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace armguard::drivers {
namespace {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

// Reads one command (up to CR) from the socket; "" when the peer closed.
std::string ReadCommand(tcp::socket& socket) {
  std::string command;
  char byte = 0;
  boost::system::error_code ec;
  while (asio::read(socket, asio::buffer(&byte, 1), ec) == 1) {
    if (byte == '\r') return command;
    command += byte;
  }
  return "";
}

void Send(tcp::socket& socket, const std::string& bytes) {
  boost::system::error_code ec;
  asio::write(socket, asio::buffer(bytes), ec);
}

// A loopback server on a free port that runs `script` on its first client.
class ScriptedServer {
 public:
  explicit ScriptedServer(std::function<void(tcp::socket&)> script)
      : acceptor_(io_, tcp::endpoint(asio::ip::make_address("127.0.0.1"), 0)) {
    port_ = acceptor_.local_endpoint().port();
    thread_ = std::thread([this, script = std::move(script)] {
      tcp::socket socket(io_);
      boost::system::error_code ec;
      acceptor_.accept(socket, ec);
      if (!ec) script(socket);
    });
  }
  ~ScriptedServer() {
    boost::system::error_code ec;
    acceptor_.close(ec);
    thread_.join();
  }
  std::uint16_t port() const { return port_; }

 private:
  asio::io_context io_;
  tcp::acceptor acceptor_;
  std::uint16_t port_ = 0;
  std::thread thread_;
};

// Answers every command from a fixed table until the client leaves.
void Answer(tcp::socket& socket) {
  while (true) {
    const std::string command = ReadCommand(socket);
    if (command.empty()) return;
    if (command == "MG _TPA,_TPB,_TVA,_TVB") {
      Send(socket, " 1234.0000 -56.0000 0.0000 3.5000\r\n:");
    } else if (command == "SH AB") {
      Send(socket, ":");
    } else if (command == "TC1") {
      Send(socket, "1 Unrecognized command\r\n:");
    } else {
      Send(socket, "?");
    }
  }
}

TEST(GalilConnection, CommandsAndReplies) {
  ScriptedServer server(Answer);
  GalilConnection connection;
  connection.Connect("127.0.0.1", server.port(), 1s);
  EXPECT_TRUE(connection.is_open());
  EXPECT_TRUE(connection.no_delay());
  EXPECT_EQ(connection.address(), "127.0.0.1:" + std::to_string(server.port()));
  std::array<double, 4> values{};
  connection.CommandNumbers("MG _TPA,_TPB,_TVA,_TVB", values, 1s);
  EXPECT_EQ(values, (std::array<double, 4>{1234.0, -56.0, 0.0, 3.5}));
  connection.CommandAccepted("SH AB", 1s);
  EXPECT_GT(connection.last_round_trip().count(), 0);
  // A reply of the wrong shape is a protocol error.
  std::array<double, 2> two{};
  EXPECT_THROW(connection.CommandNumbers("SH AB", two, 1s), GalilProtocolError);
  // The link works; only the stream's framing is in doubt until the next
  // command resynchronizes it.
  EXPECT_TRUE(connection.is_open());
  EXPECT_TRUE(connection.out_of_step());
}

TEST(GalilConnection, QuestionMarkBecomesErrorWithTc1Text) {
  ScriptedServer server(Answer);
  GalilConnection connection;
  connection.Connect("127.0.0.1", server.port(), 1s);
  try {
    connection.Command("XYZZY", 1s);
    FAIL() << "no error";
  } catch (const GalilCommandRejected& e) {
    EXPECT_EQ(e.command(), "XYZZY");
    EXPECT_EQ(e.code(), 1);
    EXPECT_EQ(e.text(), "Unrecognized command");
    EXPECT_NE(std::string(e.what()).find("'XYZZY': rejected ('?'), TC1: 1 Unrecognized command"),
              std::string::npos)
        << e.what();
  }
  // The link is still usable after a rejection.
  connection.CommandAccepted("SH AB", 1s);
}

TEST(GalilConnection, ReplySplitAcrossSegments) {
  ScriptedServer server([](tcp::socket& socket) {
    ReadCommand(socket);
    for (const char* piece : {" 12", "34.0000 -5", "6.0000 0.0000 3.5000\r", "\n", ":"}) {
      Send(socket, piece);
      std::this_thread::sleep_for(2ms);
    }
    ReadCommand(socket);
  });
  GalilConnection connection;
  connection.Connect("127.0.0.1", server.port(), 1s);
  std::array<double, 4> values{};
  connection.CommandNumbers("MG _TPA,_TPB,_TVA,_TVB", values, 1s);
  EXPECT_EQ(values, (std::array<double, 4>{1234.0, -56.0, 0.0, 3.5}));
}

TEST(GalilConnection, TimeoutThenLateReplyIsDiscarded) {
  ScriptedServer server([](tcp::socket& socket) {
    ReadCommand(socket);  // MG _TPA: answered late
    std::this_thread::sleep_for(150ms);
    Send(socket, " 1.0000\r\n:");
    EXPECT_EQ(ReadCommand(socket), "OF 0,0");  // its own reply follows the late one
    Send(socket, ":");
    EXPECT_EQ(ReadCommand(socket), "MG _TPA");
    Send(socket, " 2.0000\r\n:");
    ReadCommand(socket);
  });
  GalilConnection connection;
  connection.Connect("127.0.0.1", server.port(), 1s);
  const auto start = Clock::now();
  EXPECT_THROW(connection.Command("MG _TPA", 20ms), GalilTimeoutError);
  const auto waited = Clock::now() - start;
  EXPECT_GE(waited, 20ms);
  EXPECT_LT(waited, 120ms);  // the deadline, not the late reply, ended the wait
  EXPECT_EQ(connection.outstanding_replies(), 1);
  EXPECT_TRUE(connection.is_open());
  connection.CommandAccepted("OF 0,0", 1s);
  EXPECT_EQ(connection.outstanding_replies(), 0);
  std::array<double, 1> value{};
  connection.CommandNumbers("MG _TPA", value, 1s);
  EXPECT_EQ(value[0], 2.0);
}

TEST(GalilConnection, PeerClosingIsAConnectionError) {
  ScriptedServer server([](tcp::socket& socket) {
    ReadCommand(socket);
    socket.close();
  });
  GalilConnection connection;
  connection.Connect("127.0.0.1", server.port(), 1s);
  try {
    connection.Command("MG _TPA", 1s);
    FAIL() << "no error";
  } catch (const GalilConnectionError& e) {
    EXPECT_NE(std::string(e.what()).find("closed the connection"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(connection.is_open());
  EXPECT_THROW(connection.Command("MG _TPA", 1s), GalilConnectionError);
}

TEST(GalilConnection, GarbageIsAProtocolError) {
  ScriptedServer server([](tcp::socket& socket) {
    ReadCommand(socket);
    Send(socket, std::string("\x13\x37garbage\r\n:", 12));
    ReadCommand(socket);
  });
  GalilConnection connection;
  connection.Connect("127.0.0.1", server.port(), 1s);
  try {
    connection.Command("MG _TPA", 1s);
    FAIL() << "no error";
  } catch (const GalilProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("malformed reply"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("0x13"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(connection.is_open());
  EXPECT_TRUE(connection.out_of_step());
}

// After garbage the next command first brings the stream back in step: the
// resynchronizing MG's reply is found behind the rest of the garbage (and a
// stray ':' that would have been taken for a reply), then the command runs.
TEST(GalilConnection, ResynchronizesAfterGarbage) {
  ScriptedServer server([](tcp::socket& socket) {
    ReadCommand(socket);
    Send(socket, std::string("\x13garbage\r\n:", 11));
    const std::string marker = ReadCommand(socket);  // "MG 9000001"
    Send(socket, std::string("more\xff:garbage: ") + marker.substr(3) + ".0000\r\n:");
    ReadCommand(socket);
    Send(socket, " 1234.0000\r\n:");
  });
  GalilConnection connection;
  connection.Connect("127.0.0.1", server.port(), 1s);
  EXPECT_THROW(connection.Command("MG _TPA", 1s), GalilProtocolError);
  ASSERT_TRUE(connection.out_of_step());
  std::array<double, 1> value{};
  connection.CommandNumbers("MG _TPA", value, 1s);
  EXPECT_EQ(value[0], 1234.0);
  EXPECT_FALSE(connection.out_of_step());
  EXPECT_EQ(connection.resynchronizations(), 1);
}

TEST(GalilConnection, UnsolicitedBytesAreAProtocolError) {
  ScriptedServer server([](tcp::socket& socket) {
    ReadCommand(socket);
    Send(socket, ":");
    std::this_thread::sleep_for(5ms);
    Send(socket, "hello\r\n");  // unasked
    ReadCommand(socket);
  });
  GalilConnection connection;
  connection.Connect("127.0.0.1", server.port(), 1s);
  connection.CommandAccepted("SH AB", 1s);
  std::this_thread::sleep_for(20ms);
  EXPECT_THROW(connection.Command("MG _TPA", 1s), GalilProtocolError);
}

TEST(GalilConnection, RefusedConnection) {
  std::uint16_t port = 0;
  {
    asio::io_context io;
    tcp::acceptor acceptor(io, tcp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
    port = acceptor.local_endpoint().port();
  }  // closed: nothing listens there now
  GalilConnection connection;
  const auto start = Clock::now();
  try {
    connection.Connect("127.0.0.1", port, 1s);
    FAIL() << "no error";
  } catch (const GalilConnectionError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot connect"), std::string::npos) << e.what();
  }
  EXPECT_LT(Clock::now() - start, 500ms);
  EXPECT_FALSE(connection.is_open());
}

TEST(GalilConnection, ConnectTimesOut) {
  // A listener that never accepts, with its backlog already full: the next
  // handshake is left unanswered, as with a controller that has gone away.
  asio::io_context io;
  tcp::acceptor acceptor(io);
  acceptor.open(tcp::v4());
  acceptor.bind(tcp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
  acceptor.listen(0);
  const std::uint16_t port = acceptor.local_endpoint().port();
  tcp::socket filler(io);
  filler.connect(acceptor.local_endpoint());
  GalilConnection connection;
  const auto start = Clock::now();
  try {
    connection.Connect("127.0.0.1", port, 50ms);
    FAIL() << "no error";
  } catch (const GalilTimeoutError& e) {
    EXPECT_NE(std::string(e.what()).find("no connection to Galil controller"), std::string::npos);
  }
  const auto waited = Clock::now() - start;
  EXPECT_GE(waited, 50ms);
  EXPECT_LT(waited, 300ms);
  EXPECT_FALSE(connection.is_open());
}

TEST(GalilConnection, RejectsBadCommands) {
  GalilConnection connection;
  EXPECT_THROW(connection.Command("", 1s), std::invalid_argument);
  EXPECT_THROW(connection.Command("SH\rMO", 1s), std::invalid_argument);
  EXPECT_THROW(connection.Command(std::string(kGalilMaxCommandLength + 1, 'A'), 1s),
               std::invalid_argument);
  EXPECT_THROW(connection.Command("SH", 1s), GalilConnectionError);  // not connected
}

TEST(GalilConnection, SteadyStateCommandsDoNotAllocate) {
  ScriptedServer server(Answer);
  GalilConnection connection;
  connection.Connect("127.0.0.1", server.port(), 1s);
  std::array<double, 4> values{};
  for (int i = 0; i < 10; ++i) connection.CommandNumbers("MG _TPA,_TPB,_TVA,_TVB", values, 1s);
  const long before = t_allocations;
  for (int i = 0; i < 1000; ++i) {
    connection.CommandNumbers("MG _TPA,_TPB,_TVA,_TVB", values, 1s);
    connection.CommandAccepted("SH AB", 1s);
  }
  EXPECT_EQ(t_allocations - before, 0);
  EXPECT_EQ(values[0], 1234.0);
  // The counter does see allocations on this thread.
  ::operator delete(::operator new(16));
  EXPECT_EQ(t_allocations - before, 1);
}

}  // namespace
}  // namespace armguard::drivers
