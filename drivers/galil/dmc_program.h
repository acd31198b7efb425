#pragma once
/// @file
/// DmcProgram: a program in Galil's DMC language, parsed and run line by
/// line against a controller, in the controller's own time. The emulated
/// controller (galil_controller_model.h) runs the brake programs armguard
/// generates for serial chains (chain_brake_program.h) with it, so that
/// what the emulator tests is the very text a deployment downloads.
///
/// The subset (what the generated programs use; anything else is refused
/// at parse time, naming the line):
///   #LABEL                 a label (up to 7 characters after '#')
///   NAME=expression        assignment (NAME: up to 8 characters, a letter first)
///   IF expression / ELSE / ENDIF   (nested)
///   JP #LABEL, JS #LABEL, EN       jump, call, return (EN at the top ends the program)
///   WT expression          wait, ms
///   OF e,e,...             output offsets of axes A, B, ... (an empty field keeps its axis)
///   MO [axes]              motors off (every axis when none is named)
///   REM ...                a remark: not downloaded, costs nothing
/// Expressions: numbers, variables, TIME, _TM, _TPA, _MOA and the other
/// operands of GalilControllerModel::Operand(), ( ), @SIN[ ], @COS[ ]
/// (degrees), @ABS[ ], @SQR[ ], and + - * / & | = < > <= >= <>, evaluated
/// strictly left to right (Galil has no operator precedence: DMC-40x0
/// command reference, "( )"). Every result is a Galil number, 32 bits of
/// integer and 16 of fraction (rounded to 1/65536); a result outside
/// +-2147483647.9999, a division by zero or an undefined variable stops
/// the program with an error, as it stops the controller's thread.
///
/// Time: every downloaded line takes `line_us` of controller time (the
/// assumption of GalilControllerModelOptions::program_loop_ms, about 40 us
/// a line), WT n takes n ms more. A line reads the controller as it is
/// when the line runs, and what it writes (OF, MO) acts from the next
/// servo update on. Program lines are at most 80 characters (the
/// DMC-40x0's line).

#include <string>
#include <string_view>
#include <vector>

namespace armguard::drivers {

/// What a running program reads and commands.
class DmcMachine {
 public:
  virtual ~DmcMachine() = default;
  /// The value of an operand (a variable, TIME, _TM, _TPA, ...); false when
  /// it has none (an undefined variable, an axis the controller lacks).
  virtual bool Read(std::string_view operand, double* value) const = 0;
  /// NAME=value (a Galil number already); false when the variable space is full.
  virtual bool Assign(std::string_view name, double value) = 0;
  /// OF of axis `axis` (0 = A), volts; false for an axis the controller lacks.
  virtual bool SetOffset(int axis, double volts) = 0;
  /// MO of the axes named by `axes` ("" = all).
  virtual void MotorsOff(std::string_view axes) = 0;
};

/// A parsed program and where it runs.
class DmcProgram {
 public:
  /// Parses `text`. Throws std::invalid_argument naming the line (1-based,
  /// in `text`) and what is accepted, for anything outside the subset.
  explicit DmcProgram(std::string_view text, double line_us = 40.0);

  /// Starts (or restarts) at `label` (e.g. "#AUTO") at controller time
  /// `now_ms`. Throws std::invalid_argument for a label it lacks.
  void Start(std::string_view label, double now_ms);
  /// Runs every line due by controller time `now_ms`.
  void Advance(double now_ms, DmcMachine& machine);
  /// Stops it (AB).
  void Stop() { running_ = false; }

  /// Started and not ended (EN at the top, an error, Stop()).
  bool running() const { return running_; }
  /// The error that stopped it, with its line ("" when none).
  const std::string& error() const { return error_; }
  /// Downloaded lines (REM lines and blank lines are not).
  int lines() const { return static_cast<int>(lines_.size()); }
  /// Distinct variables the program assigns.
  int variables() const { return variables_; }
  /// Lines executed since Start().
  long lines_executed() const { return executed_; }

 private:
  struct Expression {
    enum class Kind { kNumber, kOperand, kBinary, kFunction };
    Kind kind = Kind::kNumber;
    double number = 0.0;
    std::string operand;
    char op = 0;  // binary: + - * / & | = < > l (<=) g (>=) n (<>); function: S C A Q
    int lhs = -1, rhs = -1;
  };
  struct Line {
    enum class Kind {
      kLabel,
      kAssign,
      kIf,
      kElse,
      kEndIf,
      kJump,
      kCall,
      kEnd,
      kWait,
      kOffset,
      kMotorsOff
    };
    Kind kind = Kind::kLabel;
    std::string name;         // label, assigned variable, MO's axes
    int expression = -1;      // assignment, IF, WT
    std::vector<int> fields;  // OF, -1 for an empty field
    int target = -1;          // IF: where a false condition goes; ELSE, JP, JS: where it goes
    int source_line = 0;      // 1-based, in the text
    std::string text;         // as written, for errors
  };
  class Parser;

  double Evaluate(int expression, const DmcMachine& machine) const;
  void Execute(const Line& line, DmcMachine& machine);

  std::vector<Expression> expressions_;
  std::vector<Line> lines_;
  double line_ms_;
  bool running_ = false;
  std::string error_;
  int next_ = 0;
  double next_ms_ = 0.0;
  long executed_ = 0;
  std::vector<int> calls_;
  int variables_ = 0;
};

}  // namespace armguard::drivers
