#pragma once
/// @file
/// DmcTrace: turns a computation written once on a template scalar (the
/// recursive Newton-Euler algorithm of multibody/chain_dynamics.h) into
/// lines of a DMC program (dmc_program.h), by running it once on
/// DmcTraceValue, a scalar that records every operation instead of doing
/// it. So the brake program of a chain (chain_brake_program.h) computes
/// its torque with the same algorithm, operation for operation, as the
/// host's dynamics, and nothing is written twice.
///
/// On the way it folds what the program need not compute: products by 0
/// and by +-1, sums with 0, products and sums of constants, and signs
/// (a negation is carried to the next sum, which becomes a difference: the
/// program needs no unary minus). Constants are folded as the program will
/// read them (a literal of 4 decimals, stored as a Galil number of 1/65536),
/// so that folding never changes what the program computes.

#include <span>
#include <string>
#include <vector>

namespace armguard::drivers {

class DmcTrace;

/// A scalar of a traced computation: a constant, or a node of its trace
/// (possibly negated).
class DmcTraceValue {
 public:
  /// The constant 0 (what the dynamics' value-initialised arrays hold).
  DmcTraceValue() = default;
  /// A constant (implicit: the dynamics mix doubles into their sums and products).
  DmcTraceValue(double constant);  // NOLINT(google-explicit-constructor)

  /// True for a constant (after folding).
  bool constant() const { return node_ < 0; }
  /// Its value when constant().
  double constant_value() const { return negated_ ? -constant_ : constant_; }

  friend DmcTraceValue operator+(const DmcTraceValue& a, const DmcTraceValue& b);
  friend DmcTraceValue operator-(const DmcTraceValue& a, const DmcTraceValue& b);
  friend DmcTraceValue operator*(const DmcTraceValue& a, const DmcTraceValue& b);
  friend DmcTraceValue operator-(const DmcTraceValue& a);
  /// cos and sin of an angle in radians (the program's @COS, @SIN take degrees).
  friend DmcTraceValue cos(const DmcTraceValue& x);
  friend DmcTraceValue sin(const DmcTraceValue& x);

 private:
  friend class DmcTrace;
  DmcTraceValue(DmcTrace* trace, int node, bool negated)
      : trace_(trace), node_(node), negated_(negated) {}
  DmcTrace* trace_ = nullptr;
  int node_ = -1;
  double constant_ = 0.0;  // as the program reads the literal
  bool negated_ = false;
};

/// The record of one traced computation.
class DmcTrace {
 public:
  /// A program variable the computation reads (e.g. "QP1").
  DmcTraceValue Input(const std::string& variable);

  /// The assignments that compute `outputs` into the variables `names`
  /// (one each), in order, one per line of at most 80 characters, through
  /// temporaries named `temporary_prefix` and a number (reused once their
  /// last reader has run). *temporaries (if given) gets how many it used.
  /// Throws std::invalid_argument if the sizes differ.
  std::vector<std::string> Emit(std::span<const DmcTraceValue> outputs,
                                std::span<const std::string> names,
                                const std::string& temporary_prefix,
                                int* temporaries = nullptr) const;

  /// The number a literal of `value` stands for in the program: 4 decimals,
  /// then 1/65536.
  static double Literal(double value);

 private:
  friend DmcTraceValue operator+(const DmcTraceValue& a, const DmcTraceValue& b);
  friend DmcTraceValue operator*(const DmcTraceValue& a, const DmcTraceValue& b);
  friend DmcTraceValue cos(const DmcTraceValue& x);
  friend DmcTraceValue sin(const DmcTraceValue& x);

  struct Node {
    char kind = 'i';  // i input, k literal (>= 0), + - *, c cos, s sin
    int a = -1, b = -1;
    double literal = 0.0;
    std::string variable;
  };
  int Add(Node node);
  /// A constant as a literal node (its magnitude) and its sign.
  int LiteralNode(double magnitude);

  std::vector<Node> nodes_;
};

}  // namespace armguard::drivers
