#include "armguard/drivers/galil/galil_controller_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "armguard/drivers/galil/galil_language.h"
#include "armguard/drivers/galil/galil_reply_parser.h"

namespace armguard::drivers {
namespace {

constexpr int kUnrecognized = 1;
constexpr int kOperandError = 4;
constexpr int kOutOfRange = 6;

// The digital filter's output scale (volts per filter unit), see the header.
constexpr double kFilterVoltsPerUnit = 10.0 / 2048.0;

std::string_view Trim(std::string_view text) {
  while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
  while (!text.empty() && text.back() == ' ') text.remove_suffix(1);
  return text;
}

bool ParseNumber(std::string_view text, double* value) {
  try {
    *value = ParseGalilNumber(text);
    return true;
  } catch (const GalilProtocolError&) {
    return false;
  }
}

// Galil's 4.2 fixed point: 32-bit integer part, 1/65536 fraction.
double ToFixedPoint(double value) {
  value = std::clamp(value, -2147483648.0, 2147483647.9999);
  return RoundToGalilFraction(value);
}

// As MG prints a variable: a space in place of '+', 4 decimals.
std::string FormatVariable(double value) {
  value = ToFixedPoint(value);
  char text[48];
  const double magnitude = std::abs(value);
  const bool negative = value < 0.0 && magnitude >= 0.00005;  // no "-0.0000"
  std::snprintf(text, sizeof(text), "%c%.4f", negative ? '-' : ' ', magnitude);
  return text;
}

std::string FormatInteger(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%lld", static_cast<long long>(std::llround(value)));
  return text;
}

std::string FormatFixed4(double value) {
  char text[48];
  if (std::abs(value) < 0.00005) value = 0.0;
  std::snprintf(text, sizeof(text), "%.4f", value);
  return text;
}

// Splits at `separator` outside double quotes.
std::vector<std::string_view> SplitOutsideQuotes(std::string_view text, char separator) {
  std::vector<std::string_view> parts;
  bool quoted = false;
  std::size_t start = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '"') quoted = !quoted;
    if (text[i] == separator && !quoted) {
      parts.push_back(text.substr(start, i - start));
      start = i + 1;
    }
  }
  parts.push_back(text.substr(start));
  return parts;
}

struct SetterRange {
  const char* name;
  double lower, upper;
  bool integer;
};

// DMC-40x0 command reference ranges.
constexpr SetterRange kSetters[] = {
    {"KP", 0.0, 1023.875, false}, {"KI", 0.0, 255.999, false},
    {"KD", 0.0, 4095.875, false}, {"OF", -9.998, 9.998, false},
    {"TL", 0.0, 9.998, false},    {"ER", 1.0, 2147483647.0, true},
    {"OE", 0.0, 3.0, true},       {"DP", -2147483648.0, 2147483647.0, true},
};

const SetterRange* FindSetter(std::string_view name) {
  for (const SetterRange& setter : kSetters) {
    if (name == setter.name) return &setter;
  }
  return nullptr;
}

// "127.0.0.1" as TH prints it: "127,0,0,1".
std::string CommaAddress(const std::string& dotted) {
  std::string text = dotted;
  std::replace(text.begin(), text.end(), '.', ',');
  return text;
}

}  // namespace

const char* GalilErrorText(int code) {
  switch (code) {
    case 0:
      return "";
    case kUnrecognized:
      return "Unrecognized command";
    case kOperandError:
      return "Operand error";
    case kOutOfRange:
      return "Number out of range";
  }
  return "Unknown error";
}

void Validate(const GalilControllerModelOptions& o) {
  auto reject = [](const std::string& field, const std::string& value, const char* accepted) {
    throw std::invalid_argument("invalid GalilControllerModelOptions: " + field + " = " + value +
                                " is not accepted: " + accepted);
  };
  if (o.axes < 1 || o.axes > GalilControllerModel::kMaxAxes) {
    reject("axes", std::to_string(o.axes), "must be 1 to 8");
  }
  if (!(o.servo_period_us >= 62.5 && o.servo_period_us <= 20000.0)) {
    reject("servo_period_us", std::to_string(o.servo_period_us),
           "must be in [62.5, 20000] us (TM of a 1-2 axis DMC-40x0)");
  }
  if (!(o.watchdog_timeout_ms > 0.0 && std::isfinite(o.watchdog_timeout_ms))) {
    reject("watchdog_timeout_ms", std::to_string(o.watchdog_timeout_ms), "must be finite and > 0");
  }
  if (!(o.near_limit_timeout_ms >= 0.0 && std::isfinite(o.near_limit_timeout_ms))) {
    reject("near_limit_timeout_ms", std::to_string(o.near_limit_timeout_ms),
           "must be finite and >= 0 (0: 0.3 x watchdog_timeout_ms)");
  }
  if (!IsGalilVariableName(o.heartbeat_variable)) {
    reject("heartbeat_variable", "'" + o.heartbeat_variable + "'",
           "must be a Galil variable name (letter, then letters/digits, at most 8)");
  }
  if (!IsGalilVariableName(o.timeout_variable)) {
    reject("timeout_variable", "'" + o.timeout_variable + "'",
           "must be a Galil variable name (letter, then letters/digits, at most 8)");
  }
  if (o.max_variables < 64) {
    reject("max_variables", std::to_string(o.max_variables), "must be >= 64 (the brake program's)");
  }
  if (!(o.program_loop_ms > 0.0 && o.program_loop_ms <= 100.0)) {
    reject("program_loop_ms", std::to_string(o.program_loop_ms), "must be in (0, 100] ms");
  }
  if (!o.program.empty()) {
    if (!(o.program_line_us > 0.0 && o.program_line_us <= 1000.0)) {
      reject("program_line_us", std::to_string(o.program_line_us), "must be in (0, 1000] us");
    }
    if (o.heartbeat_variable != "HB" || o.timeout_variable != "WDT") {
      reject("heartbeat_variable", "'" + o.heartbeat_variable + "'",
             "must be HB, with timeout_variable WDT, for a generated program");
    }
    return;  // the program carries its own constants
  }
  if (!o.brake_program) return;  // the motors-off watchdog needs no constants
  Validate(o.brake);
  for (const char axis : o.brake.axes) {
    if (axis - 'A' >= o.axes) {
      reject("brake.axes", std::string(1, axis), "must be axes of this controller");
    }
  }
}

double NearLimitTimeoutMs(const GalilControllerModelOptions& o) {
  if (o.near_limit_timeout_ms > 0.0) return o.near_limit_timeout_ms;
  return std::min(o.watchdog_timeout_ms, std::max(30.0, 0.3 * o.watchdog_timeout_ms));
}

GalilControllerModel::GalilControllerModel(GalilControllerModelOptions options)
    : options_(std::move(options)) {
  Validate(options_);
  program_loop_ticks_ =
      std::max(1, static_cast<int>(std::lround(options_.program_loop_ms /
                                               (options_.servo_period_us * 0.0009765625))));
  if (!options_.program.empty()) program_.emplace(options_.program, options_.program_line_us);
  if (options_.watchdog) {
    // The program runs from #AUTO at power-up.
    watchdog_running_ = true;
    RunAutoSection();
  }
}

std::optional<double> GalilControllerModel::variable(const std::string& name) const {
  const auto found = variables_.find(name);
  if (found == variables_.end()) return std::nullopt;
  return found->second;
}

std::vector<std::string> GalilControllerModel::TakeEvents() {
  std::vector<std::string> events;
  events.swap(events_);
  return events;
}

void GalilControllerModel::Event(std::string text) {
  if (events_.size() < 1000) events_.push_back(std::move(text));
}

void GalilControllerModel::ResetHistory(Axis& axis) {
  axis.history_count = 0;
  axis.history_head = 0;
  axis.tv = 0.0;
}

void GalilControllerModel::ExecuteLine(std::string_view line, std::string* reply) {
  for (std::string_view command : SplitOutsideQuotes(line, ';')) {
    std::string data;
    bool has_data = false;
    const int code = Execute(command, &data, &has_data);
    if (code != 0) {
      error_code_ = code;
      *reply += '?';
      return;  // the rest of the line is not executed
    }
    if (has_data) {
      *reply += data;
      *reply += "\r\n";
    }
    *reply += ':';
  }
}

bool GalilControllerModel::ParseAxes(std::string_view letters,
                                     std::array<bool, kMaxAxes>* selected) const {
  selected->fill(false);
  letters = Trim(letters);
  if (letters.empty()) {
    for (int i = 0; i < options_.axes; ++i) (*selected)[i] = true;
    return true;
  }
  for (char c : letters) {
    if (c == ' ') continue;
    const int index = c - 'A';
    if (index < 0 || index >= options_.axes) return false;
    (*selected)[index] = true;
  }
  return true;
}

const double* GalilControllerModel::AxisField(const Axis& axis, std::string_view name) {
  if (name == "KP") return &axis.kp;
  if (name == "KI") return &axis.ki;
  if (name == "KD") return &axis.kd;
  if (name == "OF") return &axis.of;
  if (name == "TL") return &axis.tl;
  if (name == "ER") return &axis.er;
  if (name == "OE") return &axis.oe;
  if (name == "DP") return &axis.tp;
  return nullptr;
}

int GalilControllerModel::Execute(std::string_view command, std::string* data, bool* has_data) {
  ++commands_;
  command = Trim(command);
  if (command.empty()) return 0;
  if (command == "\x12\x16") {
    *data = options_.model + " " + options_.firmware + " (armguard emulator)";
    *has_data = true;
    return 0;
  }
  const std::size_t equals = command.find('=');
  if (equals != std::string_view::npos && command.find('"') > equals) {
    const std::string_view name = Trim(command.substr(0, equals));
    const std::string_view value = command.substr(equals + 1);
    // OFA=1.5: the field of one axis.
    if (name.size() == 3 && FindSetter(name.substr(0, 2)) != nullptr && IsGalilUpper(name[2])) {
      const int index = name[2] - 'A';
      if (index >= options_.axes) return kOperandError;
      std::string args(static_cast<std::size_t>(index), ',');
      args += value;
      return AxisSetter(name.substr(0, 2), args, data, has_data);
    }
    if (Trim(value).empty()) {  // NAME= interrogates
      if (!IsGalilVariableName(name)) return kUnrecognized;
      const auto found = variables_.find(std::string(name));
      if (found == variables_.end()) return kUnrecognized;
      *data = FormatVariable(found->second);
      *has_data = true;
      return 0;
    }
    return Assign(name, value);
  }
  if (command.size() < 2 || !IsGalilUpper(command[0]) || !IsGalilUpper(command[1])) {
    return kUnrecognized;
  }
  const std::string_view name = command.substr(0, 2);
  const std::string_view args = Trim(command.substr(2));

  if (name == "TC") {
    if (args.empty() || args == "0") {
      *data = std::to_string(error_code_);
    } else if (args == "1") {
      *data = std::to_string(error_code_);
      if (error_code_ != 0) *data += std::string(" ") + GalilErrorText(error_code_);
    } else {
      return kOperandError;
    }
    *has_data = true;
    return 0;
  }
  if (name == "MG") {
    *has_data = true;
    return Message(args, data);
  }
  if (name == "TP" || name == "TV" || name == "TT" || name == "TE") {
    std::array<bool, kMaxAxes> selected{};
    if (!ParseAxes(args, &selected)) return kOperandError;
    for (int i = 0; i < options_.axes; ++i) {
      if (!selected[i]) continue;
      const Axis& axis = axes_[i];
      if (!data->empty()) *data += ',';
      if (name == "TP") *data += FormatInteger(axis.tp);
      if (name == "TV") *data += FormatInteger(axis.tv);
      if (name == "TE") *data += FormatInteger(axis.rp - axis.tp);
      if (name == "TT") *data += FormatFixed4(axis.tt);
    }
    *has_data = true;
    return 0;
  }
  if (FindSetter(name) != nullptr) return AxisSetter(name, args, data, has_data);
  if (name == "TM") {
    if (args == "?") {
      *data = FormatInteger(options_.servo_period_us);
      *has_data = true;
      return 0;
    }
    double value = 0.0;
    if (!ParseNumber(args, &value)) return kOperandError;
    // The emulator's servo period is fixed when it starts.
    return value == options_.servo_period_us ? 0 : kOutOfRange;
  }
  if (name == "SH" || name == "MO" || name == "ST") return AxisCommand(name, args, data, has_data);
  if (name == "AB") {
    if (!(args.empty() || args == "0" || args == "1")) return kOperandError;
    for (int i = 0; i < options_.axes; ++i) {
      if (axes_[i].oe != 0.0 && axes_[i].servo) {
        axes_[i].servo = false;
        Event(std::string("AB: motor ") + static_cast<char>('A' + i) + " off (OE set)");
      }
    }
    if (args != "1" && watchdog_running_) {
      watchdog_running_ = false;
      Event("AB: programs aborted; the heartbeat watchdog is no longer running");
    }
    return 0;
  }
  if (name == "TH") {
    // The reply's shape follows Galil's TH (DMC-40x0 command reference,
    // TH "Tell Handle"; see drivers/galil/README.md for the sources).
    if (!args.empty()) return kOperandError;
    *data = "CONTROLLER IP ADDRESS " + CommaAddress(ethernet_.address) + " ETHERNET ADDRESS " +
            ethernet_.ethernet_address;
    for (std::size_t i = 0; i < ethernet_.handles.size(); ++i) {
      const GalilEthernetHandle& h = ethernet_.handles[i];
      *data += "\r\nIH";
      *data += static_cast<char>('A' + i);
      if (h.connected) {
        *data += " TCP PORT " + std::to_string(h.controller_port) + " TO IP ADDRESS " +
                 CommaAddress(h.peer_address) + " PORT " + std::to_string(h.peer_port);
      } else {
        *data += " AVAILABLE";
      }
    }
    *has_data = true;
    return 0;
  }
  if (name == "XQ") {
    const std::string_view label = Trim(args.substr(0, args.find(',')));
    if (label != "#AUTO") return kUnrecognized;
    if (!watchdog_running_) Event("XQ #AUTO: heartbeat watchdog and brake running");
    watchdog_running_ = true;
    braking_ = false;
    RunAutoSection();
    return 0;
  }
  return kUnrecognized;
}

int GalilControllerModel::AxisSetter(std::string_view name, std::string_view args,
                                     std::string* data, bool* has_data) {
  const SetterRange& range = *FindSetter(name);
  const std::vector<std::string_view> fields = SplitOutsideQuotes(args, ',');
  if (static_cast<int>(fields.size()) > options_.axes) return kOperandError;
  // Check every field before changing anything.
  std::array<std::optional<double>, kMaxAxes> values{};
  std::array<bool, kMaxAxes> asked{};
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::string_view field = Trim(fields[i]);
    if (field.empty()) continue;
    if (field == "?") {
      asked[i] = true;
      continue;
    }
    double value = 0.0;
    if (!ParseNumber(field, &value)) return kOperandError;
    if (value < range.lower || value > range.upper) return kOutOfRange;
    if (range.integer) value = std::round(value);
    values[i] = ToFixedPoint(value);
  }
  if (fields.size() == 1 && Trim(fields[0]).empty()) return kOperandError;  // "KP" alone
  for (std::size_t i = 0; i < fields.size(); ++i) {
    Axis& axis = axes_[i];
    if (values[i]) {
      if (name == "DP") {
        axis.dp_offset = *values[i] - static_cast<double>(axis.raw);
        axis.tp = *values[i];
        axis.rp = *values[i];
        axis.integral = axis.previous_error = 0.0;
        ResetHistory(axis);
      } else {
        *AxisField(axis, name) = *values[i];
      }
    }
    if (asked[i]) {
      if (*has_data) *data += ',';
      const double value = *AxisField(axis, name);
      *data += range.integer ? FormatInteger(value) : FormatFixed4(value);
      *has_data = true;
    }
  }
  return 0;
}

int GalilControllerModel::AxisCommand(std::string_view name, std::string_view args, std::string*,
                                      bool*) {
  std::array<bool, kMaxAxes> selected{};
  if (!ParseAxes(args, &selected)) return kOperandError;
  if (name == "SH") ++servo_on_commands_;
  for (int i = 0; i < options_.axes; ++i) {
    if (!selected[i]) continue;
    Axis& axis = axes_[i];
    if (name == "SH") {
      if (!axis.servo) {
        axis.rp = axis.tp;  // hold where it is: no jump in the position error
        axis.integral = axis.previous_error = 0.0;
      }
      axis.servo = true;
    } else if (name == "MO") {
      axis.servo = false;
      axis.integral = axis.previous_error = 0.0;
    }
  }
  return 0;
}

bool GalilControllerModel::Operand(std::string_view token, double* value) const {
  if (token.empty()) return false;
  if (IsGalilDigit(token[0]) || token[0] == '-' || token[0] == '.' || token[0] == '+') {
    return ParseNumber(token, value);
  }
  if (token == "TIME") {
    *value = static_cast<double>(ticks_);
    return true;
  }
  if (token == "_TM") {
    *value = options_.servo_period_us;
    return true;
  }
  if (token.size() == 4 && token[0] == '_') {
    const int index = token[3] - 'A';
    if (index < 0 || index >= options_.axes) return false;
    const Axis& axis = axes_[index];
    const std::string_view field = token.substr(1, 2);
    if (field == "TP")
      *value = axis.tp;
    else if (field == "TV")
      *value = axis.tv;
    else if (field == "TT")
      *value = axis.tt;
    else if (field == "TE")
      *value = axis.rp - axis.tp;
    else if (field == "MO")
      *value = axis.servo ? 0.0 : 1.0;
    else if (const double* f = AxisField(axis, field); f != nullptr && field != "DP")
      *value = *f;
    else
      return false;
    return true;
  }
  if (IsGalilVariableName(token)) {
    const auto found = variables_.find(std::string(token));
    if (found == variables_.end()) return false;
    *value = found->second;
    return true;
  }
  return false;
}

int GalilControllerModel::Message(std::string_view args, std::string* data) {
  bool first = true;
  for (std::string_view part : SplitOutsideQuotes(args, ',')) {
    const std::string_view token = Trim(part);
    if (token.size() >= 2 && token.front() == '"' && token.back() == '"') {
      *data += token.substr(1, token.size() - 2);
    } else {
      double value = 0.0;
      if (!Operand(token, &value)) return kUnrecognized;
      const std::string text = FormatVariable(value);
      // A negative operand after another gets a space (a positive one has
      // its sign space already).
      if (!first && text[0] == '-') *data += ' ';
      *data += text;
    }
    first = false;
  }
  return 0;
}

int GalilControllerModel::Assign(std::string_view name, std::string_view value_text) {
  if (!IsGalilVariableName(name)) return kUnrecognized;
  double value = 0.0;
  if (!Operand(Trim(value_text), &value)) return kOperandError;
  const std::string key(name);
  if (variables_.find(key) == variables_.end() &&
      static_cast<int>(variables_.size()) >= options_.max_variables) {
    return kOutOfRange;
  }
  variables_[key] = ToFixedPoint(value);
  return 0;
}

const std::array<double, GalilControllerModel::kMaxAxes>& GalilControllerModel::ServoTick(
    double time, const std::array<long long, kMaxAxes>& raw_counts) {
  time_ = time;
  ++ticks_;
  const double period = options_.servo_period_us * 1e-6;
  for (int i = 0; i < options_.axes; ++i) {
    Axis& axis = axes_[i];
    axis.raw = raw_counts[i];
    axis.tp = static_cast<double>(axis.raw) + axis.dp_offset;
    // TV: the average over the last kVelocityWindow samples.
    axis.history[axis.history_head] = axis.tp;
    axis.history_head = (axis.history_head + 1) % kVelocityWindow;
    axis.history_count = std::min(axis.history_count + 1, kVelocityWindow);
    const int oldest = (axis.history_head - axis.history_count + kVelocityWindow) % kVelocityWindow;
    axis.tv = axis.history_count > 1
                  ? (axis.tp - axis.history[oldest]) / ((axis.history_count - 1) * period)
                  : 0.0;
    double volts = 0.0;
    if (axis.servo) {
      const double error = axis.rp - axis.tp;
      axis.integral += error;
      const double filter =
          axis.kp * error + axis.kd * (error - axis.previous_error) + axis.ki * axis.integral / 8.0;
      axis.previous_error = error;
      volts = std::clamp(axis.of + filter * kFilterVoltsPerUnit, -axis.tl, axis.tl);
      if (axis.oe != 0.0 && std::abs(error) > axis.er) {
        axis.servo = false;
        volts = 0.0;
        Event(std::string("excessive position error: motor ") + static_cast<char>('A' + i) +
              " off (|TE| = " + FormatInteger(std::abs(error)) +
              " > ER = " + FormatInteger(axis.er) + ", OE set)");
      }
    }
    axis.tt = volts;
    output_[i] = volts;
  }

  // The program's loop, one pass every program_loop_ticks_ (its WT and its
  // lines); what it writes (OF, MO) acts from the next servo update on.
  if (watchdog_running_ && program_) {
    AdvanceProgram();
  } else if (watchdog_running_ && ticks_ % program_loop_ticks_ == 0) {
    RunProgramLoop();
  }
  return output_;
}

// ---- the program of watchdog.dmc ------------------------------------------------
//
// Each function below is the label of watchdog.dmc with the same name, line
// for line: the same variables, the same order of operations (Galil
// evaluates strictly left to right, so the program parenthesises every
// product), every assignment stored as a Galil variable (1/65536). Keep the
// two in step.

double& GalilControllerModel::Var(const char* name) { return variables_[name]; }

void GalilControllerModel::Set(const char* name, double value) {
  variables_[name] = ToFixedPoint(value);
}

void GalilControllerModel::RunAutoSection() {
  if (program_) {
    program_->Start("#AUTO", static_cast<double>(ticks_) * options_.servo_period_us * 0.0009765625);
    return;
  }
  if (!options_.brake_program) {
    RunMotorsOffAutoSection();
    return;
  }
  const GalilBrakeConstants& c = options_.brake;
  // Constants as the program's literals (4 decimals), stored as variables.
  auto constant = [this](const char* name, double value) {
    Set(name, std::round(value * 1e4) / 1e4);
  };
  constant(options_.timeout_variable.c_str(), options_.watchdog_timeout_ms);
  constant("WDTS", NearLimitTimeoutMs(options_));
  constant("CPR1", c.counts_per_radian[0]);
  constant("CPR2", c.counts_per_radian[1]);
  constant("QZ1", c.angle_at_zero[0]);
  constant("QZ2", c.angle_at_zero[1]);
  constant("NMV1", 1000.0 * c.torque_per_volt[0]);
  constant("NMV2", 1000.0 * c.torque_per_volt[1]);
  constant("QLO1", c.target_lower[0]);
  constant("QLO2", c.target_lower[1]);
  constant("QHI1", c.target_upper[0]);
  constant("QHI2", c.target_upper[1]);
  constant("BMN1", c.min_deceleration[0]);
  constant("BMN2", c.min_deceleration[1]);
  constant("AMX1", c.max_deceleration[0]);
  constant("AMX2", c.max_deceleration[1]);
  constant("VRS", c.rest_speed);
  constant("KRS", c.damping);
  constant("MAL", 1000.0 * c.alpha);
  constant("MBE", 1000.0 * c.beta);
  constant("MDE", 1000.0 * c.delta);
  constant("MG1", 1000.0 * c.gravity1);
  constant("MG2", 1000.0 * c.gravity2);
  constant("BLW", c.loop_wait_ms);
  constant("BTMX", c.timeout_ms);
  constant("BHLD", c.hold_ms);
  Set("BRK", 0.0);
  Set(options_.heartbeat_variable.c_str(), 0.0);
  Set("HBL", Var(options_.heartbeat_variable.c_str()));
  Set("WDTRIP", 0.0);
  Set("BRKON", 0.0);
  Set("BRKN", 0.0);
  Set("BRKT", 0.0);
  Set("T0", static_cast<double>(ticks_));
  Set("PL1", axes_[c.axes[0] - 'A'].tp);
  Set("PL2", axes_[c.axes[1] - 'A'].tp);
  Set("TLS", static_cast<double>(ticks_));
  Set("VL1", 0.0);
  Set("VL2", 0.0);
}

void GalilControllerModel::RunProgramLoop() {
  if (!options_.brake_program) {
    RunMotorsOffLoop();
    return;
  }
  const GalilBrakeConstants& c = options_.brake;
  Axis& axis1 = axes_[c.axes[0] - 'A'];
  Axis& axis2 = axes_[c.axes[1] - 'A'];
  const double ms_per_tick = options_.servo_period_us * 0.0009765625;  // _TM*0.0009765625
  // #WDOG: the speeds, _TP differentiated over TIME (TV lags: its 0.25 s average).
  Set("TNW", static_cast<double>(ticks_));
  Set("PA1", axis1.tp);
  Set("PA2", axis2.tp);
  Set("DTM", ((Var("TNW") - Var("TLS")) * options_.servo_period_us) * 0.0009765625);
  if (Var("DTM") > 0.0) {
    Set("VL1", ((Var("PA1") - Var("PL1")) * 1000.0) / (Var("DTM") * Var("CPR1")));
    Set("VL2", ((Var("PA2") - Var("PL2")) * 1000.0) / (Var("DTM") * Var("CPR2")));
  }
  Set("PL1", Var("PA1"));
  Set("PL2", Var("PA2"));
  Set("TLS", Var("TNW"));
  const char* hb = options_.heartbeat_variable.c_str();
  if (Var(hb) != Var("HBL")) {
    Set("HBL", Var(hb));
    Set("T0", Var("TNW"));
  }
  if (!axis1.servo && !axis2.servo) {  // IF ((_MOA=1)&(_MOB=1))
    Set("T0", Var("TNW"));
    Set("BRKON", 0.0);
  }
  // Near a limit (a joint needing more than its least deceleration to stop
  // before its target) the heartbeat may be silent only WDTS ms.
  Set("QP1", Var("QZ1") + (Var("PA1") / Var("CPR1")));
  Set("QP2", Var("QZ2") + (Var("PA2") / Var("CPR2")));
  Set("EZ1", Var("QP1") - Var("QLO1"));
  if (Var("VL1") > 0.0) Set("EZ1", Var("QHI1") - Var("QP1"));
  Set("EZ2", Var("QP2") - Var("QLO2"));
  if (Var("VL2") > 0.0) Set("EZ2", Var("QHI2") - Var("QP2"));
  Set("ZN", 0.0);
  for (const char* j : {"1", "2"}) {
    const std::string ez = std::string("EZ") + j, vl = std::string("VL") + j,
                      bmn = std::string("BMN") + j;
    if (Var(ez.c_str()) > 0.001) {
      if (ToFixedPoint((Var(vl.c_str()) * Var(vl.c_str())) / (2.0 * Var(ez.c_str()))) >
          Var(bmn.c_str())) {
        Set("ZN", 1.0);
      }
    } else {
      Set("ZN", 1.0);
    }
  }
  Set("WDL", Var(options_.timeout_variable.c_str()));
  if (Var("ZN") == 1.0 && Var("WDTS") < Var(options_.timeout_variable.c_str())) {
    Set("WDL", Var("WDTS"));
  }
  if (Var("BRKON") == 0.0 && (axis1.servo || axis2.servo)) {
    Set("SIL", ((Var("TNW") - Var("T0")) * options_.servo_period_us) * 0.0009765625);
    const double timeout = Var("WDL");
    bool start = false;
    bool requested = false;
    if (Var("BRK") == 1.0) {
      start = requested = true;
    } else if (Var("SIL") > timeout) {
      Set("WDTRIP", Var("WDTRIP") + 1.0);
      ++watchdog_trips_;
      start = true;
    }
    if (start) {
      // #BSTART
      Set("BRKON", 1.0);
      Set("BRKN", Var("BRKN") + 1.0);
      Set("BRT0", Var("TNW"));
      Set("RS1", 0.0);
      Set("RS2", 0.0);
      Set("RH", 0.0);
      Set("VH1", 0.0);
      Set("VH2", 0.0);
      braking_ = true;
      GalilBrakeRecord record;
      record.start_time = time_;
      record.requested = requested;
      record.start_speed = {Var("VL1"), Var("VL2")};
      if (brakes_.size() < 10000) brakes_.push_back(record);
      char text[200];
      if (requested) {
        std::snprintf(text, sizeof(text),
                      "brake: BRK=1 from the host: brake started at v = %.4f, %.4f rad/s",
                      Var("VL1"), Var("VL2"));
      } else {
        std::snprintf(text, sizeof(text),
                      "watchdog: heartbeat %s unchanged for %.1f ms (> %s = %.1f ms): brake "
                      "started at v = %.4f, %.4f rad/s",
                      hb, Var("SIL"),
                      Var("ZN") == 1.0 ? "WDTS (near a limit)" : options_.timeout_variable.c_str(),
                      timeout, Var("VL1"), Var("VL2"));
      }
      Event(text);
    }
  }
  if (Var("BRKON") == 1.0) RunBrake(ms_per_tick);
  // WT BLW; JP #WDOG: the next pass is program_loop_ticks_ later.
}

void GalilControllerModel::RunBrake(double ms_per_tick) {
  const GalilBrakeConstants& c = options_.brake;
  Axis& axis1 = axes_[c.axes[0] - 'A'];
  Axis& axis2 = axes_[c.axes[1] - 'A'];
  constexpr double kDegrees = 57.2958;  // @SIN, @COS take degrees
  auto degrees_cos = [](double degrees) {
    return ToFixedPoint(std::cos(degrees / 57.29577951308232));
  };
  auto degrees_sin = [](double degrees) {
    return ToFixedPoint(std::sin(degrees / 57.29577951308232));
  };
  // #BRAKE (QP1, QP2 from #WDOG)
  Set("CS1", degrees_cos(Var("QP1") * kDegrees));
  Set("CS2", degrees_cos(Var("QP2") * kDegrees));
  Set("SN2", degrees_sin(Var("QP2") * kDegrees));
  Set("CS12", degrees_cos((Var("QP1") + Var("QP2")) * kDegrees));
  // Per joint: the deceleration (galil_brake_program.h).
  const char* rest[2] = {"RS1", "RS2"};
  const char* speed[2] = {"VL1", "VL2"};
  const char* position[2] = {"QP1", "QP2"};
  const char* distance[2] = {"EA1", "EA2"};
  const char* deceleration[2] = {"DA1", "DA2"};
  const char* acceleration[2] = {"AC1", "AC2"};
  const char* lower[2] = {"QLO1", "QLO2"};
  const char* upper[2] = {"QHI1", "QHI2"};
  const char* least[2] = {"BMN1", "BMN2"};
  const char* most[2] = {"AMX1", "AMX2"};
  for (int j = 0; j < 2; ++j) {
    const double v = Var(speed[j]);
    if (Var(rest[j]) == 0.0 && std::abs(v) < Var("VRS")) {
      Set(rest[j], 1.0);
      char text[160];
      const double elapsed = (Var("TNW") - Var("BRT0")) * ms_per_tick;
      const double magnitude = std::fabs(v);  // a double for %f (cppcheck)
      std::snprintf(text, sizeof(text),
                    "brake: joint %d (axis %c) at rest after %.1f ms (|v| = %.4f rad/s)", j + 1,
                    c.axes[j], elapsed, magnitude);
      Event(text);
    }
    if (Var(rest[j]) == 1.0) {
      Set(acceleration[j], 0.0 - (Var("KRS") * v));
      if (Var("RH") == 1.0) Set(acceleration[j], 0.0 - (Var("KRS") * Var(j == 0 ? "VH1" : "VH2")));
      continue;
    }
    if (v > 0.0) {
      Set(distance[j], Var(upper[j]) - Var(position[j]));
    } else {
      Set(distance[j], Var(position[j]) - Var(lower[j]));
    }
    Set(deceleration[j], Var(most[j]));
    if (Var(distance[j]) > 0.001) Set(deceleration[j], (v * v) / (2.0 * Var(distance[j])));
    if (Var(deceleration[j]) < Var(least[j])) Set(deceleration[j], Var(least[j]));
    if (Var(deceleration[j]) > Var(most[j])) Set(deceleration[j], Var(most[j]));
    // No more than stops the joint within this loop: else a joint near rest
    // would swing through zero, loop after loop, faster than VRS.
    if (Var("DTM") > 0.0) {
      Set("DCP", (std::abs(v) * 1000.0) / Var("DTM"));
      if (Var(deceleration[j]) > Var("DCP")) Set(deceleration[j], Var("DCP"));
    }
    if (v > 0.0) {
      Set(acceleration[j], 0.0 - Var(deceleration[j]));
    } else {
      Set(acceleration[j], Var(deceleration[j]));
    }
  }
  // The computed torque of the nominal model (docs/method.md section 1).
  Set("M11", Var("MAL") + ((2.0 * Var("MBE")) * Var("CS2")));
  Set("M12", Var("MDE") + (Var("MBE") * Var("CS2")));
  Set("HCO", Var("MBE") * Var("SN2"));
  const double v1 = Var("VL1"), v2 = Var("VL2");
  Set("TQ1", (((Var("M11") * Var("AC1")) + (Var("M12") * Var("AC2"))) -
              (Var("HCO") * (((2.0 * v1) * v2) + (v2 * v2)))) +
                 ((Var("MG1") * Var("CS1")) + (Var("MG2") * Var("CS12"))));
  Set("TQ2", (((Var("M12") * Var("AC1")) + (Var("MDE") * Var("AC2"))) + ((Var("HCO") * v1) * v1)) +
                 (Var("MG2") * Var("CS12")));
  Set("OV1", Var("TQ1") / Var("NMV1"));
  Set("OV2", Var("TQ2") / Var("NMV2"));
  // OF outside +-9.998 V would be an error that stops the program: clamp.
  for (const char* volts : {"OV1", "OV2"}) {
    if (Var(volts) > 9.998) Set(volts, 9.998);
    if (Var(volts) < -9.998) Set(volts, -9.998);
  }
  axis1.of = Var("OV1");  // OF OV1,OV2 (on the joints' axes)
  axis2.of = Var("OV2");
  Set("BEL", ((Var("TNW") - Var("BRT0")) * options_.servo_period_us) * 0.0009765625);
  // Both at rest: held (damped) until neither encoder moved by more than a
  // count over BHLD ms.
  Set("BST", 0.0);
  if (Var("RS1") == 1.0 && Var("RS2") == 1.0) {
    if (std::abs(v1) < Var("VRS") && std::abs(v2) < Var("VRS")) {
      if (Var("RH") == 0.0) {
        Set("RH", 1.0);
        Set("PH1", Var("PA1"));
        Set("PH2", Var("PA2"));
        Set("BHT0", Var("TNW"));
      } else {
        // The speeds over the hold so far damp the joints while held.
        Set("BHE", ((Var("TNW") - Var("BHT0")) * options_.servo_period_us) * 0.0009765625);
        Set("VH1", ((Var("PA1") - Var("PH1")) * 1000.0) / (Var("BHE") * Var("CPR1")));
        Set("VH2", ((Var("PA2") - Var("PH2")) * 1000.0) / (Var("BHE") * Var("CPR2")));
        if (Var("BHE") >= Var("BHLD")) {
          if (std::abs(Var("PA1") - Var("PH1")) <= 1.0 &&
              std::abs(Var("PA2") - Var("PH2")) <= 1.0) {
            Set("BST", 1.0);
          } else {
            Set("PH1", Var("PA1"));
            Set("PH2", Var("PA2"));
            Set("BHT0", Var("TNW"));
          }
        }
      }
    } else {
      Set("RH", 0.0);
    }
  }
  if (Var("BST") == 0.0 && Var("BEL") > Var("BTMX")) Set("BST", 2.0);
  const double elapsed_ms = Var("BEL");
  const bool at_rest = Var("BST") == 1.0;
  const bool timed_out = Var("BST") == 2.0;
  if (at_rest || timed_out) {
    // OF 0,0; MO; BRKON=0; BRK=0; BRKT=...
    axis1.of = axis2.of = 0.0;
    for (Axis* axis : {&axis1, &axis2}) {
      axis->servo = false;
      axis->integral = axis->previous_error = 0.0;
    }
    Set("BRKON", 0.0);
    Set("BRK", 0.0);
    Set("BRKT", elapsed_ms);
    braking_ = false;
    if (!brakes_.empty()) {
      brakes_.back().motors_off_time = time_;
      if (at_rest) brakes_.back().rest_time = time_;
      brakes_.back().timed_out = timed_out;
    }
    char text[200];
    if (at_rest) {
      std::snprintf(text, sizeof(text),
                    "brake: arm at rest after %.1f ms (held a count still): motors off (MO)",
                    elapsed_ms);
    } else {
      std::snprintf(text, sizeof(text),
                    "brake: NOT at rest after %.1f ms (> BTMX = %.0f ms, v = %.4f, %.4f rad/s): "
                    "motors off (MO)",
                    elapsed_ms, Var("BTMX"), v1, v2);
    }
    Event(text);
  }
}

// ---- a generated program (chain_brake_program.h), run by DmcProgram ---------------

// The controller as a running program sees it: its operands and variables,
// OF and MO.
class GalilControllerModel::ProgramMachine final : public DmcMachine {
 public:
  explicit ProgramMachine(GalilControllerModel* model) : model_(*model) {}
  bool Read(std::string_view operand, double* value) const override {
    return model_.Operand(operand, value);
  }
  bool Assign(std::string_view name, double value) override {
    const std::string key(name);
    const auto found = model_.variables_.find(key);
    if (found != model_.variables_.end()) {
      found->second = value;
      return true;
    }
    if (static_cast<int>(model_.variables_.size()) >= model_.options_.max_variables) return false;
    model_.variables_.emplace(key, value);
    return true;
  }
  bool SetOffset(int axis, double volts) override {
    if (axis >= model_.options_.axes) return false;
    model_.axes_[axis].of = volts;
    return true;
  }
  void MotorsOff(std::string_view letters) override {
    for (int i = 0; i < model_.options_.axes; ++i) {
      if (!letters.empty() && letters.find(static_cast<char>('A' + i)) == std::string_view::npos) {
        continue;
      }
      Axis& axis = model_.axes_[i];
      axis.servo = false;
      axis.of = 0.0;
      axis.integral = axis.previous_error = 0.0;
    }
  }

 private:
  GalilControllerModel& model_;
};

void GalilControllerModel::AdvanceProgram() {
  auto value = [this](const std::string& name) { return variable(name).value_or(0.0); };
  const int joints = std::clamp(static_cast<int>(value("NJ")), 0, kMaxAxes);
  const double trips_before = value("WDTRIP"), braking_before = value("BRKON");
  std::array<double, kMaxAxes> rest_before{};
  for (int j = 0; j < joints; ++j) rest_before[j] = value("RS" + std::to_string(j + 1));
  ProgramMachine machine(this);
  const double ms_per_tick = options_.servo_period_us * 0.0009765625;
  program_->Advance(static_cast<double>(ticks_) * ms_per_tick, machine);
  if (!program_->running()) {
    watchdog_running_ = false;
    braking_ = false;
    Event("program stopped: " +
          (program_->error().empty() ? std::string("it ended (EN)") : program_->error()));
    return;
  }
  // The events watchdog.dmc's model logs, from the program's variables.
  auto speeds = [&] {
    std::string text;
    for (int j = 0; j < joints; ++j) {
      char speed[32];
      std::snprintf(speed, sizeof(speed), "%s%.4f", j == 0 ? "" : ", ",
                    value("VL" + std::to_string(j + 1)));
      text += speed;
    }
    return text;
  };
  if (value("WDTRIP") > trips_before) ++watchdog_trips_;
  if (braking_before == 0.0 && value("BRKON") == 1.0) {
    braking_ = true;
    const bool requested = value("BRK") == 1.0;  // else the heartbeat was stale
    GalilBrakeRecord record;
    record.start_time = time_;
    record.requested = requested;
    for (int j = 0; j < joints; ++j) record.start_speed[j] = value("VL" + std::to_string(j + 1));
    if (brakes_.size() < 10000) brakes_.push_back(record);
    char text[160];
    if (!requested) {
      std::snprintf(text, sizeof(text),
                    "watchdog: heartbeat HB unchanged for %.1f ms (> %.1f ms%s)", value("SIL"),
                    value("WDL"), value("ZN") == 1.0 ? ", WDTS: near a limit" : "");
      Event(std::string(text) + ": brake started at v = " + speeds() + " rad/s");
    } else {
      Event("brake: BRK=1 from the host: brake started at v = " + speeds() + " rad/s");
    }
  }
  for (int j = 0; j < joints; ++j) {
    if (rest_before[j] == 0.0 && value("RS" + std::to_string(j + 1)) == 1.0) {
      char text[120];
      std::snprintf(text, sizeof(text), "brake: joint %d at rest after %.1f ms", j + 1,
                    (value("TNW") - value("BRT0")) * ms_per_tick);
      Event(text);
    }
  }
  if (braking_before == 1.0 && value("BRKON") == 0.0) {
    braking_ = false;
    const bool at_rest = value("BST") == 1.0;
    if (!brakes_.empty()) {
      brakes_.back().motors_off_time = time_;
      if (at_rest) brakes_.back().rest_time = time_;
      brakes_.back().timed_out = !at_rest;
    }
    char text[120];
    std::snprintf(text, sizeof(text), "brake: %s after %.1f ms: motors off (MO)",
                  at_rest ? "arm at rest (held a count still)" : "NOT at rest (> BTMX)",
                  value("BRKT"));
    Event(at_rest ? std::string(text) : std::string(text) + ", v = " + speeds() + " rad/s");
  }
}

// ---- the program of watchdog_motors_off.dmc --------------------------------------

void GalilControllerModel::RunMotorsOffAutoSection() {
  Set(options_.timeout_variable.c_str(), std::round(options_.watchdog_timeout_ms * 1e4) / 1e4);
  Set(options_.heartbeat_variable.c_str(), 0.0);
  Set("HBL", Var(options_.heartbeat_variable.c_str()));
  Set("WDTRIP", 0.0);
  Set("T0", static_cast<double>(ticks_));
}

void GalilControllerModel::RunMotorsOffLoop() {
  // #WDOG
  Set("TNW", static_cast<double>(ticks_));
  const char* hb = options_.heartbeat_variable.c_str();
  if (Var(hb) != Var("HBL")) {
    Set("HBL", Var(hb));
    Set("T0", Var("TNW"));
  }
  // IF ((_MOA=1)&(_MOB=1)&...) over the controller's axes: silence with
  // every motor off is no fault.
  bool all_off = true;
  for (int i = 0; i < options_.axes; ++i) all_off = all_off && !axes_[i].servo;
  if (all_off) Set("T0", Var("TNW"));
  Set("SIL", ((Var("TNW") - Var("T0")) * options_.servo_period_us) * 0.0009765625);
  if (Var("SIL") > Var(options_.timeout_variable.c_str())) {
    // MO; WDTRIP=WDTRIP+1; T0=TNW
    for (int i = 0; i < options_.axes; ++i) {
      Axis& axis = axes_[i];
      axis.servo = false;
      axis.of = 0.0;
      axis.integral = axis.previous_error = 0.0;
    }
    Set("WDTRIP", Var("WDTRIP") + 1.0);
    ++watchdog_trips_;
    Set("T0", Var("TNW"));
    char text[160];
    std::snprintf(text, sizeof(text),
                  "watchdog: heartbeat %s unchanged for %.1f ms (> %s = %.1f ms): motors off (MO), "
                  "no brake program",
                  hb, Var("SIL"), options_.timeout_variable.c_str(),
                  Var(options_.timeout_variable.c_str()));
    Event(text);
  }
}

}  // namespace armguard::drivers
