#include "armguard/drivers/galil/dmc_trace.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <stdexcept>

#include "armguard/drivers/galil/galil_language.h"

namespace armguard::drivers {
namespace {

// A node whose text is longer than this gets a variable of its own, so that
// a line (a name of up to 4 characters, '=', two operands and an operator)
// stays within the controller's 80 characters.
constexpr std::size_t kLongestInlined = 35;

// Degrees per radian as the program's literal (@COS and @SIN take degrees).
constexpr const char* kDegreesPerRadian = "57.2958";

}  // namespace

double DmcTrace::Literal(double value) {
  return RoundToGalilFraction(std::round(value * 1e4) / 1e4);
}

DmcTraceValue::DmcTraceValue(double constant) : constant_(DmcTrace::Literal(constant)) {}

int DmcTrace::Add(Node node) {
  nodes_.push_back(std::move(node));
  return static_cast<int>(nodes_.size()) - 1;
}

int DmcTrace::LiteralNode(double magnitude) {
  Node node;
  node.kind = 'k';
  node.literal = magnitude;
  return Add(node);
}

DmcTraceValue DmcTrace::Input(const std::string& variable) {
  Node node;
  node.kind = 'i';
  node.variable = variable;
  return {this, Add(node), false};
}

DmcTraceValue operator-(const DmcTraceValue& a) {
  DmcTraceValue out = a;
  out.negated_ = !out.negated_;
  return out;
}

DmcTraceValue operator+(const DmcTraceValue& a, const DmcTraceValue& b) {
  if (a.constant() && b.constant()) return {a.constant_value() + b.constant_value()};
  if (a.constant() && a.constant_value() == 0.0) return b;
  if (b.constant() && b.constant_value() == 0.0) return a;
  DmcTrace* trace = a.constant() ? b.trace_ : a.trace_;
  // Each side as a node and a sign (a constant as the literal of its magnitude).
  auto signed_node = [trace](const DmcTraceValue& x, int* node) {
    if (!x.constant()) {
      *node = x.node_;
      return x.negated_;
    }
    *node = trace->LiteralNode(std::abs(x.constant_value()));
    return x.constant_value() < 0.0;
  };
  int na = -1, nb = -1;
  const bool minus_a = signed_node(a, &na);
  const bool minus_b = signed_node(b, &nb);
  DmcTrace::Node node;
  node.kind = minus_a == minus_b ? '+' : '-';
  node.a = minus_a && !minus_b ? nb : na;  // -a + b = b - a
  node.b = minus_a && !minus_b ? na : nb;
  return {trace, trace->Add(node), minus_a && minus_b};  // -a - b = -(a + b)
}

DmcTraceValue operator-(const DmcTraceValue& a, const DmcTraceValue& b) { return a + (-b); }

DmcTraceValue operator*(const DmcTraceValue& a, const DmcTraceValue& b) {
  if (a.constant() && b.constant()) {
    return {DmcTrace::Literal(a.constant_value() * b.constant_value())};
  }
  if (a.constant() || b.constant()) {
    const double c = a.constant() ? a.constant_value() : b.constant_value();
    const DmcTraceValue& x = a.constant() ? b : a;
    if (c == 0.0) return {0.0};
    const bool negated = x.negated_ != (c < 0.0);
    if (std::abs(c) == 1.0) return {x.trace_, x.node_, negated};
    DmcTrace::Node node;
    node.kind = '*';
    node.a = x.node_;
    node.b = x.trace_->LiteralNode(std::abs(c));
    return {x.trace_, x.trace_->Add(node), negated};
  }
  DmcTrace::Node node;
  node.kind = '*';
  node.a = a.node_;
  node.b = b.node_;
  return {a.trace_, a.trace_->Add(node), a.negated_ != b.negated_};
}

DmcTraceValue cos(const DmcTraceValue& x) {
  if (x.constant()) return {std::cos(x.constant_value())};
  if (x.negated_) return cos(-x);  // cos(-t) = cos(t)
  DmcTrace::Node node;
  node.kind = 'c';
  node.a = x.node_;
  return {x.trace_, x.trace_->Add(node), false};
}

DmcTraceValue sin(const DmcTraceValue& x) {
  if (x.constant()) return {std::sin(x.constant_value())};
  if (x.negated_) return -sin(-x);  // sin(-t) = -sin(t)
  DmcTrace::Node node;
  node.kind = 's';
  node.a = x.node_;
  return {x.trace_, x.trace_->Add(node), false};
}

std::vector<std::string> DmcTrace::Emit(std::span<const DmcTraceValue> outputs,
                                        std::span<const std::string> names,
                                        const std::string& temporary_prefix,
                                        int* temporaries) const {
  if (outputs.size() != names.size()) {
    throw std::invalid_argument("DmcTrace::Emit: one name per output");
  }
  const int n = static_cast<int>(nodes_.size());
  // What the outputs need, and how often each node is read.
  std::vector<int> uses(n, 0);
  std::vector<bool> needed(n, false);
  std::vector<int> output_of(n, -1);
  std::function<void(int)> need = [&](int i) {
    ++uses[i];
    if (needed[i]) return;
    needed[i] = true;
    const Node& node = nodes_[i];
    if (node.a >= 0) need(node.a);
    if (node.b >= 0) need(node.b);
  };
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    if (outputs[k].constant()) continue;
    need(outputs[k].node_);
    if (output_of[outputs[k].node_] < 0) output_of[outputs[k].node_] = static_cast<int>(k);
  }
  auto literal_text = [](double value) {
    char text[32];
    std::snprintf(text, sizeof(text), "%.4f", value);
    return std::string(text);
  };
  // Which nodes get a variable: read more than once, an output, a cosine
  // or sine, or too long to inline (lengths with 4-character names).
  std::vector<bool> own(n, false);
  std::vector<std::size_t> length(n, 0);
  for (int i = 0; i < n; ++i) {
    if (!needed[i]) continue;
    const Node& node = nodes_[i];
    switch (node.kind) {
      case 'i':
        length[i] = node.variable.size();
        continue;
      case 'k':
        length[i] = literal_text(node.literal).size();
        continue;
      case 'c':
      case 's':
        own[i] = true;
        length[i] = 4;
        continue;
      default:
        length[i] = length[node.a] + length[node.b] + 3;
        own[i] = uses[i] > 1 || output_of[i] >= 0 || length[i] > kLongestInlined;
        if (own[i]) length[i] = 4;
    }
  }
  // The line each node's value is written on (its own, or its reader's),
  // and the last line that reads each variable.
  std::vector<int> line_of(n, -1), reader(n, -1), last_read(n, -1);
  std::vector<int> order;  // the nodes with a variable, in line order
  for (int i = 0; i < n; ++i) {
    if (!needed[i]) continue;
    const Node& node = nodes_[i];
    if (node.a >= 0) reader[node.a] = i;
    if (node.b >= 0) reader[node.b] = i;
    if (own[i]) {
      line_of[i] = static_cast<int>(order.size());
      order.push_back(i);
    }
  }
  for (int i = n - 1; i >= 0; --i) {
    if (needed[i] && !own[i]) line_of[i] = reader[i] >= 0 ? line_of[reader[i]] : -1;
  }
  for (int i = 0; i < n; ++i) {
    if (!needed[i]) continue;
    for (const int operand : {nodes_[i].a, nodes_[i].b}) {
      if (operand >= 0 && own[operand])
        last_read[operand] = std::max(last_read[operand], line_of[i]);
    }
  }
  // Names: outputs keep theirs; temporaries are reused from the line that
  // last reads them on (the line reads before it assigns).
  std::vector<std::string> name(n);
  std::vector<int> free_temporaries;
  int used = 0;
  std::vector<std::vector<int>> released(order.size());
  for (int i = 0; i < n; ++i) {
    if (own[i] && output_of[i] < 0 && last_read[i] >= 0) released[last_read[i]].push_back(i);
  }
  std::vector<int> temporary_of(n, -1);
  std::function<std::string(int)> text = [&](int i) -> std::string {
    const Node& node = nodes_[i];
    if (node.kind == 'i') return node.variable;
    if (node.kind == 'k') return literal_text(node.literal);
    if (!name[i].empty()) return name[i];
    return "(" + text(node.a) + std::string(1, node.kind) + text(node.b) + ")";
  };
  std::vector<std::string> lines;
  for (std::size_t line = 0; line < order.size(); ++line) {
    const int i = order[line];
    const Node& node = nodes_[i];
    std::string value;
    if (node.kind == 'c' || node.kind == 's') {
      value = std::string(node.kind == 'c' ? "@COS[" : "@SIN[") + text(node.a) + "*" +
              kDegreesPerRadian + "]";
    } else {
      value = text(node.a) + std::string(1, node.kind) + text(node.b);
    }
    for (const int done : released[line]) free_temporaries.push_back(temporary_of[done]);
    std::sort(free_temporaries.begin(), free_temporaries.end(), std::greater<>());
    if (output_of[i] >= 0) {
      name[i] = names[output_of[i]];
    } else {
      int t = used;
      if (!free_temporaries.empty()) {
        t = free_temporaries.back();
        free_temporaries.pop_back();
      } else {
        ++used;
      }
      temporary_of[i] = t;
      name[i] = temporary_prefix + std::to_string(t + 1);
    }
    lines.push_back(name[i] + "=" + value);
  }
  // Constants, copies of a value another output already holds, and signs.
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    const DmcTraceValue& out = outputs[k];
    if (out.constant()) {
      lines.push_back(names[k] + "=" + literal_text(out.constant_value()));
      continue;
    }
    const std::string held = text(out.node_);
    if (held != names[k]) lines.push_back(names[k] + "=" + held);
  }
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    if (!outputs[k].constant() && outputs[k].negated_) {
      lines.push_back(names[k] + "=0-" + names[k]);
    }
  }
  if (temporaries != nullptr) *temporaries = used;
  return lines;
}

}  // namespace armguard::drivers
