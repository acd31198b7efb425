#include "armguard/drivers/galil/galil_emulator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <future>
#include <iostream>
#include <limits>
#include <stdexcept>
#include <type_traits>
#include <utility>  // before Asio: Boost 1.74's awaitable.hpp uses std::exchange without it

#include <boost/asio.hpp>

#include "armguard/drivers/galil/chain_brake_program.h"
#include "armguard/drivers/galil/galil_servo_amplifier.h"
#include "armguard/drivers/galil/realtime_priority.h"
#include "armguard/multibody/analytic_arm_plant.h"
#include "armguard/multibody/analytic_chain_plant.h"
#include "armguard/multibody/simbody_arm_plant.h"
#include "armguard/multibody/simbody_chain_plant.h"
#include "armguard/systems/analysis/simulator.h"
#include "armguard/systems/framework/diagram_builder.h"

namespace armguard::drivers {
namespace {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

constexpr std::size_t kMaxCommandLine = 256;
// Simulated time between looks at the model's events and the plant's records.
constexpr double kHousekeepingPeriod = 0.01;

// "0.0010, 0.0004": joint speeds in a log line, `separator` between them.
std::string FormatSpeeds(const std::vector<double>& speeds, const char* separator = ", ") {
  std::string text;
  for (std::size_t j = 0; j < speeds.size(); ++j) {
    char value[32];
    std::snprintf(value, sizeof(value), "%s%.4f", j > 0 ? separator : "", speeds[j]);
    text += value;
  }
  return text;
}

bool AtRest(const std::vector<double>& speeds, double rest_speed) {
  return std::all_of(speeds.begin(), speeds.end(),
                     [&](double v) { return std::abs(v) < rest_speed; });
}

// The emulated arm in the diagram: its ports, its initial state and its
// contact record, for the two-link arm and for a chain alike.
struct EmulatedPlant {
  const systems::System* system = nullptr;
  const systems::OutputPort* state = nullptr;
  const systems::InputPort* torque = nullptr;
  std::function<void(systems::Context*)> set_state;
  std::function<const std::vector<multibody::CollisionEvent>&(const systems::Context&)> collisions;
};

template <class Plant>
EmulatedPlant Describe(const Plant* plant, Eigen::VectorXd q0, Eigen::VectorXd v0) {
  EmulatedPlant described;
  described.system = plant;
  described.state = &plant->get_state_output_port();
  described.torque = &plant->get_torque_input_port();
  described.set_state = [plant, q0 = std::move(q0), v0 = std::move(v0)](systems::Context* c) {
    if constexpr (std::is_base_of_v<multibody::ChainPlantBase, Plant>) {
      plant->SetState(c, q0, v0);
    } else {
      plant->SetState(c, {q0[0], q0[1]}, {v0[0], v0[1]});
    }
  };
  described.collisions =
      [plant](const systems::Context& c) -> const std::vector<multibody::CollisionEvent>& {
    return plant->GetCollisions(c);
  };
  return described;
}

// The plant of `options`, its joint limits the hard stops, and its torque
// limits what each joint's amplifier or brake delivers at most.
EmulatedPlant AddEmulatedPlant(const GalilEmulatorOptions& options,
                               systems::DiagramBuilder* builder) {
  const int n = EmulatedJoints(options);
  const Eigen::VectorXd q0 = Eigen::Map<const Eigen::VectorXd>(options.initial_position.data(), n);
  const Eigen::VectorXd v0 = Eigen::Map<const Eigen::VectorXd>(options.initial_velocity.data(), n);
  // The most torque joint j's actuators make: the amplifier at full output
  // with the motor on, the holding brake with it off (the plant clamps its
  // torque input to this; below it, the brake would be cut to the motor's).
  auto actuator_torque = [&](int j) {
    const double amplifier =
        (kGalilMaxVolts + std::abs(options.amplifier_bias[j])) * options.axes[j].torque_per_volt();
    return options.holding_brake.empty() ? amplifier
                                         : std::max(amplifier, options.holding_brake[j]);
  };
  const bool simbody = options.plant == GalilEmulatedPlant::kSimbody;
  if (options.chain) {
    multibody::SerialChain chain = *options.chain;
    for (int j = 0; j < n; ++j) {
      chain.limits[j].position_lower = options.stop_lower[j];
      chain.limits[j].position_upper = options.stop_upper[j];
      chain.limits[j].velocity = 1e3;  // not a physical limit: only the plant's bookkeeping
      chain.limits[j].torque = actuator_torque(j);
    }
    if (simbody) {
      return Describe(builder->AddSystem(std::make_unique<multibody::SimbodyChainPlant>(chain)), q0,
                      v0);
    }
    return Describe(builder->AddSystem(std::make_unique<multibody::AnalyticChainPlant>(chain)), q0,
                    v0);
  }
  multibody::ArmLimits limits;
  for (int j = 0; j < 2; ++j) {
    limits.position_lower[j] = options.stop_lower[j];
    limits.position_upper[j] = options.stop_upper[j];
    limits.velocity[j] = 1e3;  // not a physical limit: only the plant's bookkeeping
    limits.torque[j] = actuator_torque(j);
  }
  if (simbody) {
    return Describe(
        builder->AddSystem(std::make_unique<multibody::SimbodyArmPlant>(options.arm, limits)), q0,
        v0);
  }
  return Describe(
      builder->AddSystem(std::make_unique<multibody::AnalyticArmPlant>(options.arm, limits)), q0,
      v0);
}

// The two entries of a two-link arm's per-joint field, for the brake
// program's constants.
template <class T>
std::array<T, 2> TwoJoints(const std::vector<T>& values) {
  return {values.at(0), values.at(1)};
}

}  // namespace

int EmulatedJoints(const GalilEmulatorOptions& options) {
  return options.chain ? options.chain->size() : 2;
}

void Validate(const GalilEmulatorOptions& o) {
  auto reject = [](const std::string& field, const std::string& value,
                   const std::string& accepted) {
    throw std::invalid_argument("invalid GalilEmulatorOptions: " + field + " = " + value +
                                " is not accepted: " + accepted);
  };
  if (o.handle_limit < 1 || o.handle_limit > 8) {
    reject("handle_limit", std::to_string(o.handle_limit),
           "must be 1 to 8 (a DMC-40x0 has the 8 handles A-H)");
  }
  Validate(o.controller);
  const int joints = EmulatedJoints(o);
  if (o.chain) multibody::Validate(*o.chain);
  if (joints > o.controller.axes) {
    reject("controller.axes", std::to_string(o.controller.axes),
           "at least the arm's " + std::to_string(joints) + " joints (one axis each)");
  }
  for (const auto& [name, size] : {std::pair<const char*, std::size_t>{"axes", o.axes.size()},
                                   {"amplifier_bias", o.amplifier_bias.size()},
                                   {"stop_lower", o.stop_lower.size()},
                                   {"stop_upper", o.stop_upper.size()},
                                   {"initial_position", o.initial_position.size()},
                                   {"initial_velocity", o.initial_velocity.size()}}) {
    if (size != static_cast<std::size_t>(joints)) {
      reject(name, std::to_string(size) + " entries",
             "one per joint of the emulated arm (" + std::to_string(joints) + ")");
    }
  }
  if (!o.holding_brake.empty() && o.holding_brake.size() != static_cast<std::size_t>(joints)) {
    reject("holding_brake", std::to_string(o.holding_brake.size()) + " entries",
           "empty (no brakes) or one per joint (" + std::to_string(joints) + ")");
  }
  for (double capacity : o.holding_brake) {
    if (!(std::isfinite(capacity) && capacity >= 0.0)) {
      reject("holding_brake", std::to_string(capacity), "capacities finite and >= 0 (N m)");
    }
  }
  if (!(std::isfinite(o.brake_slip_speed) && o.brake_slip_speed > 0.0)) {
    reject("brake_slip_speed", std::to_string(o.brake_slip_speed), "finite and > 0 (rad/s)");
  }
  for (int j = 0; j < joints; ++j) {
    const std::string index = "[" + std::to_string(j) + "]";
    Validate(o.axes[j], ("axes" + index).c_str());
    if (!(std::abs(o.amplifier_bias[j]) < 1.0)) {
      reject("amplifier_bias" + index, std::to_string(o.amplifier_bias[j]), "must be within +-1 V");
    }
    if (!(o.stop_lower[j] < o.stop_upper[j])) {
      reject("stop_lower" + index, std::to_string(o.stop_lower[j]),
             "must be below stop_upper" + index + " = " + std::to_string(o.stop_upper[j]));
    }
    if (!(o.initial_position[j] >= o.stop_lower[j] && o.initial_position[j] <= o.stop_upper[j])) {
      reject("initial_position" + index, std::to_string(o.initial_position[j]),
             "must lie between the hard stops");
    }
    if (!std::isfinite(o.initial_velocity[j])) {
      reject("initial_velocity" + index, std::to_string(o.initial_velocity[j]), "must be finite");
    }
  }
  if (!o.chain) multibody::Validate(o.arm);
  if (!(o.realtime_rate > 0.0 && std::isfinite(o.realtime_rate))) {
    reject("realtime_rate", std::to_string(o.realtime_rate), "must be finite and > 0");
  }
  if (o.realtime_priority < 0 || o.realtime_priority > 99) {
    reject("realtime_priority", std::to_string(o.realtime_priority), "must be 0 (normal) to 99");
  }
  if (!(o.brake_margin >= 0.0 && o.brake_margin < 0.5)) {
    reject("brake_margin", std::to_string(o.brake_margin), "must be in [0, 0.5) rad");
  }
  if (!(o.rest_speed > 0.0 && o.rest_speed < 1.0)) {
    reject("rest_speed", std::to_string(o.rest_speed), "must be in (0, 1) rad/s");
  }
  if (!(std::isfinite(o.brake_payload))) {
    reject("brake_payload", std::to_string(o.brake_payload), "must be finite (< 0: the arm's)");
  }
  if (o.reply_latency.count() < 0) {
    reject("reply_latency", std::to_string(o.reply_latency.count()) + " us", "must be >= 0");
  }
}

// ---- the network side ----------------------------------------------------------

class GalilEmulator::Server {
 public:
  class Session;

  Server(GalilEmulator& emulator, const std::string& address, std::uint16_t port)
      : emulator_(emulator), acceptor_(io_) {
    boost::system::error_code ec;
    const auto ip = asio::ip::make_address(address, ec);
    if (ec) throw std::runtime_error("emulator: '" + address + "' is not an IP address");
    const tcp::endpoint endpoint(ip, port);
    acceptor_.open(endpoint.protocol(), ec);
    if (!ec) acceptor_.set_option(tcp::acceptor::reuse_address(true), ec);
    if (!ec) acceptor_.bind(endpoint, ec);
    if (!ec) acceptor_.listen(asio::socket_base::max_listen_connections, ec);
    if (ec) {
      throw std::runtime_error("emulator: cannot listen on " + address + ":" +
                               std::to_string(port) + ": " + ec.message());
    }
    port_ = acceptor_.local_endpoint().port();
    std::lock_guard<std::mutex> lock(emulator_.controller_->mutex);
    emulator_.controller_->model.ethernet().address = ip.to_string();
  }

  std::uint16_t port() const { return port_; }

  void Run(bool refuse) {
    if (refuse) {
      boost::system::error_code ignored;
      acceptor_.close(ignored);
    } else {
      Accept();
    }
    thread_ = std::thread([this] {
      std::string error;
      if (!SetRealtimePriority(emulator_.options_.realtime_priority, &error)) {
        emulator_.Log("network thread: " + error);
      }
      io_.run();
    });
  }

  void Stop() {
    if (thread_.joinable()) {
      // Close everything on the network thread, then stop it.
      std::promise<void> closed;
      asio::post(io_, [this, &closed] {
        boost::system::error_code ignored;
        acceptor_.close(ignored);
        for (const auto& weak : sessions_) {
          if (auto session = weak.lock()) session->Close("emulator stopping");
        }
        closed.set_value();
      });
      closed.get_future().wait();
      work_.reset();
      io_.stop();
      thread_.join();
    }
  }

 private:
  void Accept() {
    acceptor_.async_accept([this](const boost::system::error_code& ec, tcp::socket socket) {
      if (ec) {
        if (ec != asio::error::operation_aborted) {
          emulator_.Log("accept failed: " + ec.message());
          Accept();
        }
        return;
      }
      boost::system::error_code ignored;
      const auto peer = socket.remote_endpoint(ignored);
      const std::string who = peer.address().to_string() + ":" + std::to_string(peer.port());
      if (emulator_.active_clients_.load() >= emulator_.options_.handle_limit) {
        // As the controller does with a master beyond its handles: a reset
        // (counted and logged first, so that both are there when the client
        // notices).
        ++emulator_.reset_clients_;
        emulator_.Log("client " + who + " reset: all " +
                      std::to_string(emulator_.options_.handle_limit) + " handles in use");
        socket.set_option(asio::socket_base::linger(true, 0), ignored);
        socket.close(ignored);
      } else {
        socket.set_option(tcp::no_delay(true), ignored);
        ++emulator_.active_clients_;
        ++emulator_.accepted_clients_;
        // The first free handle letter, entered in the table TH lists before
        // the session reads its first command.
        int handle = 0;
        while (handle_used_[handle]) ++handle;  // a free one exists: fewer than handle_limit open
        handle_used_[handle] = true;
        {
          GalilEthernetHandle entry;
          entry.connected = true;
          entry.controller_port = port_;
          entry.peer_address = peer.address().to_string();
          entry.peer_port = peer.port();
          std::lock_guard<std::mutex> lock(emulator_.controller_->mutex);
          emulator_.controller_->model.ethernet().handles[handle] = entry;
        }
        auto session = std::make_shared<Session>(*this, std::move(socket), who, next_id_++, handle);
        sessions_.push_back(session);
        emulator_.Log("client " + who + " connected (handle " + std::to_string(session->id()) +
                      std::string(", IH") + static_cast<char>('A' + handle) + ", " +
                      std::to_string(emulator_.active_clients_.load()) + " open)");
        session->Start();
      }
      // Forget sessions that have ended.
      std::erase_if(sessions_, [](const std::weak_ptr<Session>& s) { return s.expired(); });
      Accept();
    });
  }

  GalilEmulator& emulator_;
  asio::io_context io_;
  // Keeps io_.run() going while nothing is pending (e.g. when refusing).
  asio::executor_work_guard<asio::io_context::executor_type> work_ = asio::make_work_guard(io_);
  tcp::acceptor acceptor_;
  std::uint16_t port_ = 0;
  std::thread thread_;
  std::vector<std::weak_ptr<Session>> sessions_;
  int next_id_ = 1;
  // Ethernet handles A..H in use (network thread only; the model's table,
  // which TH prints, is updated with them under the controller's mutex).
  std::array<bool, 8> handle_used_{};

  void ReleaseHandle(int handle) {
    handle_used_[handle] = false;
    std::lock_guard<std::mutex> lock(emulator_.controller_->mutex);
    emulator_.controller_->model.ethernet().handles[handle] = GalilEthernetHandle{};
  }

 public:
  class Session : public std::enable_shared_from_this<Session> {
   public:
    Session(Server& server, tcp::socket socket, std::string who, int id, int handle)
        : server_(server),
          socket_(std::move(socket)),
          timer_(server.io_),
          who_(std::move(who)),
          id_(id),
          handle_(handle) {}
    int id() const { return id_; }

    void Start() { Read(); }

    void Close(const std::string& why) {
      if (closed_) return;
      closed_ = true;
      // Logged first, so that the log says why before the client can notice.
      double now = 0.0;
      {
        std::lock_guard<std::mutex> lock(server_.emulator_.controller_->mutex);
        now = server_.emulator_.controller_->time;
      }
      char at[48];
      std::snprintf(at, sizeof(at), " at t = %.4f s", now);
      server_.emulator_.Log("client " + who_ + " (handle " + std::to_string(id_) + ") closed: " +
                            why + " (" + std::to_string(commands_) + " commands)" + at);
      boost::system::error_code ignored;
      timer_.cancel();
      socket_.shutdown(tcp::socket::shutdown_both, ignored);
      socket_.close(ignored);
      server_.ReleaseHandle(handle_);
      --server_.emulator_.active_clients_;
    }

   private:
    const GalilEmulatorOptions& options() const { return server_.emulator_.options_; }

    void Read() {
      auto self = shared_from_this();
      socket_.async_read_some(
          asio::buffer(rx_), [this, self](const boost::system::error_code& ec, std::size_t n) {
            if (closed_) return;
            if (ec) {
              Close(ec == asio::error::eof ? "the client left" : ec.message());
              return;
            }
            for (std::size_t i = 0; i < n; ++i) {
              const char byte = rx_[i];
              if (byte == '\r') {
                lines_.push_back(std::move(line_));
                line_.clear();
              } else if (byte != '\n' && line_.size() < kMaxCommandLine) {
                line_ += byte;  // beyond the limit the rest of the line is dropped
              }
            }
            Pump();
            Read();
          });
    }

    void Pump() {
      if (closed_ || busy_ || lines_.empty()) return;
      busy_ = true;
      std::string line = std::move(lines_.front());
      lines_.pop_front();
      ++commands_;
      const long drop = options().drop_after_commands;
      if (drop >= 0 && commands_ > drop) {
        Close("fault injection: dropped after " + std::to_string(drop) + " commands");
        return;
      }
      if (options().reply_latency.count() > 0 && commands_ > options().latency_after_commands) {
        auto self = shared_from_this();
        timer_.expires_after(options().reply_latency);
        timer_.async_wait(
            [this, self, line = std::move(line)](const boost::system::error_code& ec) {
              if (!ec && !closed_) Execute(line);
            });
      } else {
        Execute(line);
      }
    }

    void Execute(const std::string& line) {
      reply_.clear();
      const long garbage = options().garbage_after_commands;
      const long burst = options().garbage_replies;
      if (garbage >= 0 && commands_ > garbage && (burst < 0 || commands_ <= garbage + burst)) {
        // Bytes no controller sends: control and non-ASCII characters.
        static const char kGarbage[] = "\x07\xfe\x13garbage\x00\xff\r\n:";
        reply_.assign(kGarbage, sizeof(kGarbage) - 1);
      } else {
        std::vector<std::string> events;
        {
          std::lock_guard<std::mutex> lock(server_.emulator_.controller_->mutex);
          server_.emulator_.controller_->model.ExecuteLine(line, &reply_);
          events = server_.emulator_.controller_->model.TakeEvents();
        }
        for (const auto& event : events) server_.emulator_.Log(event);
      }
      auto self = shared_from_this();
      asio::async_write(socket_, asio::buffer(reply_),
                        [this, self](const boost::system::error_code& ec, std::size_t) {
                          busy_ = false;
                          if (closed_) return;
                          if (ec) {
                            Close("sending failed: " + ec.message());
                            return;
                          }
                          Pump();
                        });
    }

    Server& server_;
    tcp::socket socket_;
    asio::steady_timer timer_;
    std::string who_;
    int id_;
    int handle_;  // its Ethernet handle, 0 = A
    std::array<char, 512> rx_{};
    std::string line_;
    std::deque<std::string> lines_;
    std::string reply_;
    bool busy_ = false;
    bool closed_ = false;
    long commands_ = 0;
  };
};

// ---- the emulator ----------------------------------------------------------------

GalilEmulator::GalilEmulator(GalilEmulatorOptions options) : options_(std::move(options)) {
  Validate(options_);
  if (options_.chain && options_.controller.brake_program) {
    // A chain's controller runs the brake program generated for it, aiming
    // brake_margin inside the hard stops, its model carrying brake_payload
    // (or what the arm carries).
    multibody::SerialChain believed = *options_.chain;
    if (options_.brake_payload >= 0.0) believed.payload = options_.brake_payload;
    for (int j = 0; j < believed.size(); ++j) {
      believed.limits[j].position_lower = options_.stop_lower[j];
      believed.limits[j].position_upper = options_.stop_upper[j];
    }
    ChainBrakeConstants constants =
        MakeChainBrakeConstants(believed, options_.axes, options_.brake_margin);
    constants.watchdog_ms = options_.controller.watchdog_timeout_ms;
    constants.near_limit_watchdog_ms = NearLimitTimeoutMs(options_.controller);
    options_.controller.program = MakeChainBrakeProgram(believed, constants).text;
  } else if (options_.chain) {
    options_.controller.program.clear();  // the motors-off watchdog (watchdog_motors_off.dmc)
  } else if (options_.brake_from_arm) {
    multibody::ArmParameters believed = options_.arm;
    if (options_.brake_payload >= 0.0) believed.payload = options_.brake_payload;
    options_.controller.brake =
        MakeGalilBrakeConstants(believed, TwoJoints(options_.axes), TwoJoints(options_.stop_lower),
                                TwoJoints(options_.stop_upper), options_.brake_margin);
  }
  controller_ =
      std::make_shared<SharedGalilController>(options_.controller, EmulatedJoints(options_));
}

GalilEmulator::~GalilEmulator() { Stop(); }

void GalilEmulator::Log(const std::string& line) {
  std::lock_guard<std::mutex> lock(log_mutex_);
  if (options_.log) {
    options_.log(line);
  } else {
    std::cout << line << std::endl;
  }
}

void GalilEmulator::Start() {
  if (started_.exchange(true)) throw std::logic_error("GalilEmulator::Start() called twice");
  simulation_thread_ = std::thread([this] { RunSimulation(); });
  {
    std::unique_lock<std::mutex> lock(ready_mutex_);
    ready_.wait(lock, [this] { return simulation_ready_; });
  }
  if (failed_.load()) {
    simulation_thread_.join();
    throw std::runtime_error("emulator: the simulation did not start: " + simulation_error_);
  }
  // Serve once the servo loop runs (its first tick has read the encoders).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (true) {
    {
      std::lock_guard<std::mutex> lock(controller_->mutex);
      if (controller_->model.ticks() > 0) break;
    }
    if (failed_.load() || std::chrono::steady_clock::now() > deadline) {
      stop_.store(true);
      simulation_thread_.join();
      throw std::runtime_error("emulator: the servo loop did not start");
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  try {
    server_ = std::make_unique<Server>(*this, options_.address, options_.port);
  } catch (...) {
    stop_.store(true);
    simulation_thread_.join();
    throw;
  }
  port_ = server_->port();
  server_->Run(options_.refuse_connections);
  Log(options_.refuse_connections
          ? "fault injection: refusing connections on port " + std::to_string(port_)
          : "serving on " + options_.address + ":" + std::to_string(port_) + " (" +
                std::to_string(options_.handle_limit) + " handles)");
}

void GalilEmulator::Stop() {
  if (!started_.load()) return;
  if (server_) {
    server_->Stop();
    server_.reset();
  }
  stop_.store(true);
  if (simulation_thread_.joinable()) simulation_thread_.join();
  started_.store(false);
}

void GalilEmulator::DrainEvents() {
  std::vector<std::string> events;
  {
    std::lock_guard<std::mutex> lock(controller_->mutex);
    events = controller_->model.TakeEvents();
  }
  for (const auto& event : events) Log(event);
}

void GalilEmulator::RunSimulation() {
  auto signal_ready = [this](const std::string& error) {
    std::lock_guard<std::mutex> lock(ready_mutex_);
    simulation_error_ = error;
    if (!error.empty()) failed_.store(true);
    simulation_ready_ = true;
    ready_.notify_all();
  };
  bool ready = false;
  std::string priority_error;
  if (!SetRealtimePriority(options_.realtime_priority, &priority_error)) {
    Log("simulation thread: " + priority_error);
  }
  try {
    systems::DiagramBuilder builder;
    const EmulatedPlant plant = AddEmulatedPlant(options_, &builder);
    const double tick =
        options_.controller.servo_period_us * 1e-6 * (options_.galil_clock ? 1000.0 / 1024.0 : 1.0);
    auto* amplifier = builder.AddSystem(std::make_unique<GalilServoAmplifier>(
        controller_, options_.axes, options_.amplifier_bias, options_.initial_position, tick,
        options_.holding_brake, options_.brake_slip_speed));
    builder.Connect(*plant.state, amplifier->get_state_input_port());
    builder.Connect(amplifier->get_torque_output_port(), *plant.torque);
    auto diagram = builder.Build("galil_emulator");
    auto context = diagram->CreateDefaultContext();
    plant.set_state(&diagram->GetMutableSubsystemContext(*plant.system, context.get()));
    systems::Simulator simulator(*diagram, std::move(context));
    simulator.set_integrator(options_.integrator, options_.integrator_settings);
    simulator.set_target_realtime_rate(options_.realtime_rate);
    simulator.Initialize();
    // Every 10 ms of simulated time: the model's events and the plant's
    // collisions to the log, the realtime rate.
    std::size_t logged_collisions = 0;
    std::size_t logged_motors_off = 0;
    const auto wall_start = std::chrono::steady_clock::now();
    amplifier->SetRunControl(
        &stop_,
        [&] {
          DrainEvents();
          {
            std::vector<GalilMotorsOffRecord> fresh;
            {
              std::lock_guard<std::mutex> lock(controller_->mutex);
              for (; logged_motors_off < controller_->motors_off.size(); ++logged_motors_off) {
                fresh.push_back(controller_->motors_off[logged_motors_off]);
              }
            }
            for (const auto& off : fresh) {
              char text[64];
              std::snprintf(text, sizeof(text), "motors off at t = %.3f s: arm speed ", off.time);
              Log(text + FormatSpeeds(off.speed) + " rad/s (" +
                  (AtRest(off.speed, options_.rest_speed) ? "at rest" : "MOVING") + ")");
            }
          }
          const systems::Context& root = simulator.get_context();
          const auto& collisions =
              plant.collisions(diagram->GetSubsystemContext(*plant.system, root));
          for (; logged_collisions < collisions.size(); ++logged_collisions) {
            const auto& c = collisions[logged_collisions];
            char text[160];
            std::snprintf(
                text, sizeof(text), "hard stop: joint %d hit its %s stop at t = %.3f s, %.3f rad/s",
                c.joint + 1, c.limit == multibody::JointLimitSide::kLower ? "lower" : "upper",
                c.time, c.speed);
            Log(text);
          }
          const double wall =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
          std::lock_guard<std::mutex> lock(results_mutex_);
          collisions_ = collisions;
          achieved_realtime_rate_ = wall > 0.0 ? root.get_time() / wall : 0.0;
          max_realtime_lag_ = simulator.get_statistics().max_realtime_lag_seconds;
        },
        std::max(1, static_cast<int>(std::lround(kHousekeepingPeriod / tick))));
    signal_ready("");
    ready = true;
    // One AdvanceTo() for the whole run, paced against one wall-clock origin
    // (so a stall is caught up, as physical time would be); Stop() ends it
    // through the amplifier's stop flag.
    try {
      simulator.AdvanceTo(std::numeric_limits<double>::max());
    } catch (const EmulatorStopped&) {
    }
  } catch (const std::exception& e) {
    if (!ready) {
      signal_ready(e.what());
      return;
    }
    failed_.store(true);
    Log(std::string("simulation stopped on an error: ") + e.what());
  }
}

std::vector<double> GalilEmulator::arm_state(double* time) const {
  std::lock_guard<std::mutex> lock(controller_->mutex);
  if (time != nullptr) *time = controller_->time;
  return controller_->arm_state;
}

bool GalilEmulator::motor_off(int joint) const {
  std::lock_guard<std::mutex> lock(controller_->mutex);
  return controller_->model.motor_off(options_.axes.at(joint).axis - 'A');
}

long GalilEmulator::watchdog_trips() const {
  std::lock_guard<std::mutex> lock(controller_->mutex);
  return controller_->model.watchdog_trips();
}

long GalilEmulator::commands_executed() const {
  std::lock_guard<std::mutex> lock(controller_->mutex);
  return controller_->model.commands_executed();
}

long GalilEmulator::servo_on_commands() const {
  std::lock_guard<std::mutex> lock(controller_->mutex);
  return controller_->model.servo_on_commands();
}

std::optional<double> GalilEmulator::variable(const std::string& name) const {
  std::lock_guard<std::mutex> lock(controller_->mutex);
  return controller_->model.variable(name);
}

std::vector<GalilBrakeRecord> GalilEmulator::brakes() const {
  std::lock_guard<std::mutex> lock(controller_->mutex);
  return controller_->model.brakes();
}

std::vector<GalilMotorsOffRecord> GalilEmulator::motors_off_records() const {
  std::lock_guard<std::mutex> lock(controller_->mutex);
  return controller_->motors_off;
}

std::string GalilEmulator::StopReport() const {
  const auto offs = motors_off_records();
  const auto brakes = this->brakes();
  std::vector<double> largest(EmulatedJoints(options_), 0.0);
  bool all_at_rest = true;
  for (const auto& off : offs) {
    for (std::size_t j = 0; j < largest.size(); ++j) {
      largest[j] = std::max(largest[j], std::abs(off.speed[j]));
    }
    all_at_rest = all_at_rest && AtRest(off.speed, options_.rest_speed);
  }
  double longest_ms = 0.0;
  int timed_out = 0, unfinished = 0;
  for (const auto& brake : brakes) {
    if (brake.rest_time >= 0.0) {
      longest_ms = std::max(longest_ms, (brake.rest_time - brake.start_time) * 1e3);
    } else if (brake.timed_out) {
      ++timed_out;
    } else {
      ++unfinished;
    }
  }
  char head[64];
  std::snprintf(head, sizeof(head), "%zu motors-off events (largest speed at motors off ",
                offs.size());
  char tail[200];
  std::snprintf(tail, sizeof(tail),
                " rad/s, at rest: %s), %zu brakes started (at rest after %.1f ms at most, %d timed "
                "out, %d unfinished)",
                all_at_rest ? "yes" : "no", brakes.size(), longest_ms, timed_out, unfinished);
  return head + FormatSpeeds(largest, ",") + tail;
}

std::vector<multibody::CollisionEvent> GalilEmulator::collisions() const {
  std::lock_guard<std::mutex> lock(results_mutex_);
  return collisions_;
}

double GalilEmulator::achieved_realtime_rate() const {
  std::lock_guard<std::mutex> lock(results_mutex_);
  return achieved_realtime_rate_;
}

double GalilEmulator::max_realtime_lag() const {
  std::lock_guard<std::mutex> lock(results_mutex_);
  return max_realtime_lag_;
}

}  // namespace armguard::drivers
