#include "armguard/drivers/galil/dmc_program.h"

#include <cmath>
#include <set>
#include <stdexcept>

#include "armguard/drivers/galil/galil_language.h"

namespace armguard::drivers {
namespace {

// What stops a running program (caught in Advance()).
struct RunError {
  std::string message;
};

constexpr double kLargestNumber = 2147483647.9999;
constexpr std::size_t kLongestLine = 80;
constexpr double kRadiansPerDegree = 3.14159265358979323846 / 180.0;

// A result as the controller stores it: 1/65536, or an error beyond range.
double GalilNumber(double value) {
  if (!std::isfinite(value) || std::abs(value) > kLargestNumber) {
    throw RunError{"number out of range"};
  }
  return RoundToGalilFraction(value);
}

std::string_view Trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r')) {
    text.remove_suffix(1);
  }
  return text;
}

bool IsNameCharacter(char c) { return IsGalilUpper(c) || IsGalilDigit(c) || c == '_'; }

bool StartsWith(std::string_view text, std::string_view prefix) {
  return text.substr(0, prefix.size()) == prefix;
}

}  // namespace

// Parses one program into expressions_ and lines_.
class DmcProgram::Parser {
 public:
  explicit Parser(DmcProgram* program) : program_(*program) {}

  void ParseText(std::string_view text) {
    int number = 0;
    std::vector<int> open_ifs;  // IF lines whose ELSE / ENDIF is still to come
    while (!text.empty()) {
      const std::size_t end = text.find('\n');
      const std::string_view raw = text.substr(0, end);
      text = end == std::string_view::npos ? std::string_view{} : text.substr(end + 1);
      ++number;
      const std::string_view line = Trim(raw);
      if (line.empty() || StartsWith(line, "REM")) continue;
      source_ = number;
      written_ = std::string(line);
      if (line.size() > kLongestLine) Fail("longer than 80 characters");
      ParseLine(line, &open_ifs);
    }
    if (!open_ifs.empty()) {
      source_ = program_.lines_[open_ifs.back()].source_line;
      written_ = program_.lines_[open_ifs.back()].text;
      Fail("IF without ENDIF");
    }
    std::set<std::string> assigned;
    for (const Line& line : program_.lines_) {
      if (line.kind == Line::Kind::kAssign) assigned.insert(line.name);
    }
    program_.variables_ = static_cast<int>(assigned.size());
    for (Line& line : program_.lines_) {
      if (line.kind != Line::Kind::kJump && line.kind != Line::Kind::kCall) continue;
      line.target = Label(line.name, line);
    }
  }

  int Label(std::string_view name, const Line& from) {
    for (std::size_t i = 0; i < program_.lines_.size(); ++i) {
      const Line& line = program_.lines_[i];
      if (line.kind == Line::Kind::kLabel && line.name == name) return static_cast<int>(i);
    }
    source_ = from.source_line;
    written_ = from.text;
    Fail("no label " + std::string(name));
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const {
    throw std::invalid_argument("DMC program line " + std::to_string(source_) + " '" + written_ +
                                "': " + what);
  }

  void ParseLine(std::string_view line, std::vector<int>* open_ifs) {
    Line out;
    out.source_line = source_;
    out.text = written_;
    const int index = static_cast<int>(program_.lines_.size());
    if (line[0] == '#') {
      out.kind = Line::Kind::kLabel;
      out.name = std::string(line);
      if (line.size() < 2 || line.size() > 8) Fail("a label is '#' and 1 to 7 characters");
    } else if (line == "ELSE") {
      if (open_ifs->empty() || program_.lines_[open_ifs->back()].kind != Line::Kind::kIf) {
        Fail("ELSE without IF");
      }
      out.kind = Line::Kind::kElse;
      program_.lines_[open_ifs->back()].target = index + 1;
      open_ifs->back() = index;
    } else if (line == "ENDIF") {
      if (open_ifs->empty()) Fail("ENDIF without IF");
      out.kind = Line::Kind::kEndIf;
      program_.lines_[open_ifs->back()].target = index;
      open_ifs->pop_back();
    } else if (line == "EN") {
      out.kind = Line::Kind::kEnd;
    } else if (StartsWith(line, "IF ") || StartsWith(line, "IF(")) {
      out.kind = Line::Kind::kIf;
      out.expression = WholeExpression(line.substr(2));
      open_ifs->push_back(index);
    } else if (StartsWith(line, "JP ") || StartsWith(line, "JS ")) {
      out.kind = line[1] == 'P' ? Line::Kind::kJump : Line::Kind::kCall;
      out.name = std::string(Trim(line.substr(3)));
      if (out.name.empty() || out.name[0] != '#') Fail("JP and JS take a #label");
    } else if (StartsWith(line, "WT ")) {
      out.kind = Line::Kind::kWait;
      out.expression = WholeExpression(line.substr(3));
    } else if (StartsWith(line, "OF ")) {
      out.kind = Line::Kind::kOffset;
      std::string_view fields = line.substr(3);
      while (true) {
        const std::size_t comma = fields.find(',');
        const std::string_view field = Trim(fields.substr(0, comma));
        out.fields.push_back(field.empty() ? -1 : WholeExpression(field));
        if (comma == std::string_view::npos) break;
        fields = fields.substr(comma + 1);
      }
      if (out.fields.size() > 8) Fail("OF takes at most 8 fields (axes A to H)");
    } else if (line == "MO" || StartsWith(line, "MO ")) {
      out.kind = Line::Kind::kMotorsOff;
      out.name = std::string(Trim(line.substr(2)));
      for (const char axis : out.name) {
        if (axis < 'A' || axis > 'H') Fail("MO takes axis letters A to H");
      }
    } else if (const std::size_t equals = line.find('='); equals != std::string_view::npos) {
      out.kind = Line::Kind::kAssign;
      out.name = std::string(Trim(line.substr(0, equals)));
      if (!IsGalilVariableName(out.name)) {
        Fail("a variable name is 1 to 8 upper-case letters or digits, a letter first");
      }
      out.expression = WholeExpression(line.substr(equals + 1));
    } else {
      Fail(
          "not in the subset armguard runs (labels, NAME=expression, IF/ELSE/ENDIF, JP, JS, "
          "EN, WT, OF, MO, REM)");
    }
    program_.lines_.push_back(std::move(out));
  }

  int WholeExpression(std::string_view text) {
    text_ = Trim(text);
    at_ = 0;
    const int expression = ParseExpression();
    if (at_ != text_.size()) Fail("unexpected '" + std::string(text_.substr(at_)) + "'");
    return expression;
  }

  int Add(Expression expression) {
    program_.expressions_.push_back(std::move(expression));
    return static_cast<int>(program_.expressions_.size()) - 1;
  }

  char Peek() const { return at_ < text_.size() ? text_[at_] : '\0'; }

  // Left to right: term (operator term)*.
  int ParseExpression() {
    int lhs = ParseTerm();
    while (true) {
      char op = Peek();
      if (op == '<' && at_ + 1 < text_.size() && text_[at_ + 1] == '>') {
        op = 'n';
        ++at_;
      } else if ((op == '<' || op == '>') && at_ + 1 < text_.size() && text_[at_ + 1] == '=') {
        op = op == '<' ? 'l' : 'g';
        ++at_;
      } else if (std::string_view("+-*/&|=<>").find(op) == std::string_view::npos || op == '\0') {
        return lhs;
      }
      ++at_;
      Expression binary;
      binary.kind = Expression::Kind::kBinary;
      binary.op = op;
      binary.lhs = lhs;
      binary.rhs = ParseTerm();
      lhs = Add(std::move(binary));
    }
  }

  int ParseTerm() {
    const char c = Peek();
    if (c == '(') {
      ++at_;
      const int inner = ParseExpression();
      if (Peek() != ')') Fail("missing ')'");
      ++at_;
      return inner;
    }
    if (c == '@') {
      const std::size_t open = text_.find('[', at_);
      if (open == std::string_view::npos) Fail("@function without '['");
      const std::string_view name = text_.substr(at_ + 1, open - at_ - 1);
      Expression function;
      function.kind = Expression::Kind::kFunction;
      if (name == "SIN") {
        function.op = 'S';
      } else if (name == "COS") {
        function.op = 'C';
      } else if (name == "ABS") {
        function.op = 'A';
      } else if (name == "SQR") {
        function.op = 'Q';
      } else {
        Fail("@" + std::string(name) + " is not one of @SIN, @COS, @ABS, @SQR");
      }
      at_ = open + 1;
      function.lhs = ParseExpression();
      if (Peek() != ']') Fail("missing ']'");
      ++at_;
      return Add(std::move(function));
    }
    if (c == '-' || c == '.' || IsGalilDigit(c)) {
      const std::size_t start = at_;
      ++at_;
      while (IsGalilDigit(Peek()) || Peek() == '.') ++at_;
      Expression number;
      try {
        number.number = std::stod(std::string(text_.substr(start, at_ - start)));
      } catch (const std::exception&) {
        Fail("bad number '" + std::string(text_.substr(start, at_ - start)) + "'");
      }
      number.number = RoundToGalilFraction(number.number);
      return Add(std::move(number));
    }
    if (IsGalilUpper(c) || c == '_') {
      const std::size_t start = at_;
      while (IsNameCharacter(Peek())) ++at_;
      Expression operand;
      operand.kind = Expression::Kind::kOperand;
      operand.operand = std::string(text_.substr(start, at_ - start));
      if (operand.operand[0] != '_' && !IsGalilVariableName(operand.operand)) {
        Fail("'" + operand.operand + "' is not a variable name (1 to 8 characters)");
      }
      return Add(std::move(operand));
    }
    Fail("expected a number, a variable, an operand, '(' or '@'");
  }

  DmcProgram& program_;
  int source_ = 0;
  std::string written_;
  std::string_view text_;
  std::size_t at_ = 0;
};

DmcProgram::DmcProgram(std::string_view text, double line_us) : line_ms_(line_us * 1e-3) {
  if (!(line_us > 0.0 && line_us < 1e4)) {
    throw std::invalid_argument("DmcProgram: line_us must be in (0, 10000) us");
  }
  Parser(this).ParseText(text);
}

void DmcProgram::Start(std::string_view label, double now_ms) {
  Line from;
  from.text = "XQ " + std::string(label);
  next_ = Parser(this).Label(label, from);
  next_ms_ = now_ms;
  running_ = true;
  error_.clear();
  executed_ = 0;
  calls_.clear();
}

double DmcProgram::Evaluate(int index, const DmcMachine& machine) const {
  const Expression& e = expressions_[index];
  switch (e.kind) {
    case Expression::Kind::kNumber:
      return e.number;
    case Expression::Kind::kOperand: {
      double value = 0.0;
      if (!machine.Read(e.operand, &value)) throw RunError{"undefined operand " + e.operand};
      return value;
    }
    case Expression::Kind::kFunction: {
      const double x = Evaluate(e.lhs, machine);
      switch (e.op) {
        case 'S':
          return GalilNumber(std::sin(x * kRadiansPerDegree));
        case 'C':
          return GalilNumber(std::cos(x * kRadiansPerDegree));
        case 'A':
          return std::abs(x);
        default:
          if (x < 0.0) throw RunError{"@SQR of a negative number"};
          return GalilNumber(std::sqrt(x));
      }
    }
    case Expression::Kind::kBinary:
      break;
  }
  const double a = Evaluate(e.lhs, machine);
  const double b = Evaluate(e.rhs, machine);
  switch (e.op) {
    case '+':
      return GalilNumber(a + b);
    case '-':
      return GalilNumber(a - b);
    case '*':
      return GalilNumber(a * b);
    case '/':
      if (b == 0.0) throw RunError{"division by zero"};
      return GalilNumber(a / b);
    case '&':
      return (a != 0.0 && b != 0.0) ? 1.0 : 0.0;
    case '|':
      return (a != 0.0 || b != 0.0) ? 1.0 : 0.0;
    case '=':
      return a == b ? 1.0 : 0.0;
    case '<':
      return a < b ? 1.0 : 0.0;
    case '>':
      return a > b ? 1.0 : 0.0;
    case 'l':
      return a <= b ? 1.0 : 0.0;
    case 'g':
      return a >= b ? 1.0 : 0.0;
    default:  // 'n'
      return a != b ? 1.0 : 0.0;
  }
}

void DmcProgram::Execute(const Line& line, DmcMachine& machine) {
  switch (line.kind) {
    case Line::Kind::kLabel:
    case Line::Kind::kEndIf:
      ++next_;
      return;
    case Line::Kind::kAssign:
      if (!machine.Assign(line.name, Evaluate(line.expression, machine))) {
        throw RunError{"variable space full"};
      }
      ++next_;
      return;
    case Line::Kind::kIf:
      next_ = Evaluate(line.expression, machine) != 0.0 ? next_ + 1 : line.target;
      return;
    case Line::Kind::kElse:  // to its ENDIF
    case Line::Kind::kJump:
      next_ = line.target;
      return;
    case Line::Kind::kCall:
      if (calls_.size() >= 16) throw RunError{"subroutines nested deeper than 16"};
      calls_.push_back(next_ + 1);
      next_ = line.target;
      return;
    case Line::Kind::kEnd:
      if (calls_.empty()) {
        running_ = false;
        return;
      }
      next_ = calls_.back();
      calls_.pop_back();
      return;
    case Line::Kind::kWait: {
      const double ms = Evaluate(line.expression, machine);
      if (ms < 0.0) throw RunError{"WT of a negative time"};
      next_ms_ += ms;
      ++next_;
      return;
    }
    case Line::Kind::kOffset:
      for (std::size_t axis = 0; axis < line.fields.size(); ++axis) {
        if (line.fields[axis] < 0) continue;
        const double volts = Evaluate(line.fields[axis], machine);
        if (std::abs(volts) > GalilNumber(9.998)) throw RunError{"OF beyond 9.998 V"};
        if (!machine.SetOffset(static_cast<int>(axis), volts)) {
          throw RunError{"OF of an axis the controller lacks"};
        }
      }
      ++next_;
      return;
    case Line::Kind::kMotorsOff:
      machine.MotorsOff(line.name);
      ++next_;
      return;
  }
}

void DmcProgram::Advance(double now_ms, DmcMachine& machine) {
  while (running_ && next_ms_ <= now_ms) {
    if (next_ >= static_cast<int>(lines_.size())) {
      running_ = false;  // ran off the end
      return;
    }
    const Line& line = lines_[next_];
    next_ms_ += line_ms_;
    ++executed_;
    try {
      Execute(line, machine);
    } catch (const RunError& e) {
      running_ = false;
      error_ = "line " + std::to_string(line.source_line) + " '" + line.text + "': " + e.message;
    }
  }
}

}  // namespace armguard::drivers
