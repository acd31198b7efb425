#include "armguard/systems/safety/velocity_search.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "armguard/systems/safety/stop_check.h"

namespace armguard::safety {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

Vec2<double> Clamp(const Vec2<double>& v, const VelocityBox& box) {
  return {std::clamp(v[0], box.lower[0], box.upper[0]),
          std::clamp(v[1], box.lower[1], box.upper[1])};
}

double Distance(const Vec2<double>& a, const Vec2<double>& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1]);
}

// The heap is a min-heap on Node::priority.
template <typename Node>
bool HeapBefore(const Node& a, const Node& b) {
  return a.priority > b.priority;
}

}  // namespace

VelocitySearch::VelocitySearch(const GuardModel& model) : model_(model) {
  // Each evaluation adds at most two nodes and removes one.
  heap_.resize(2 * static_cast<std::size_t>(model.settings.max_boxes) + 8);
}

double Objective53(const GuardModel& model, const Vec2<double>& q1, const Vec2<double>& v1,
                   const Vec2<double>& v0, const Vec2<double>& target) {
  const double lambda = model.settings.lambda;
  const double scale = 2.0 / model.settings.period;
  double objective = 0.0;
  for (int i = 0; i < 2; ++i) {
    const double dq = scale * (q1[i] - target[i]);
    const double dv = v1[i] - v0[i];
    objective += (1.0 - lambda) * dq * dq + lambda * dv * dv;
  }
  return objective;
}

void VelocitySearch::Optimum(const GuardModel& model, const TransitionStart& start,
                             const Vec2<double>& target_position, Vec2<double>* optimum,
                             double* constant) {
  const double lambda = model.settings.lambda;
  *constant = 0.0;
  for (int i = 0; i < 2; ++i) {
    // The velocity that lands exactly on qd(t+T).
    const double landing = 2.0 * (target_position[i] - start.q[i]) / start.period - start.v[i];
    (*optimum)[i] = (1.0 - lambda) * landing + lambda * start.v[i];
    *constant += lambda * (1.0 - lambda) * (landing - start.v[i]) * (landing - start.v[i]);
  }
}

double VelocitySearch::Objective(const Vec2<double>& v) const {
  const double d0 = v[0] - optimum_[0], d1 = v[1] - optimum_[1];
  return d0 * d0 + d1 * d1 + constant_;
}

double VelocitySearch::LowerBound(const VelocityBox& box) const {
  double sum = constant_;
  for (int i = 0; i < 2; ++i) {
    const double d = std::max({0.0, box.lower[i] - optimum_[i], optimum_[i] - box.upper[i]});
    sum += d * d;
  }
  return sum;
}

bool VelocitySearch::TryPoint(const Vec2<double>& v, int stop_pieces) {
  if (evaluations_ >= model_.settings.max_boxes || counters_->Spent()) {
    cut_ = true;
    return false;
  }
  ++evaluations_;
  const Verdict verdict = CheckVelocityPoint(model_, *start_, v, stop_pieces, counters_);
  if (verdict == Verdict::kUndecided) ++undecided_;
  if (verdict != Verdict::kValid) return false;
  const double objective = Objective(v);
  if (!has_point_verified_ || objective < point_verified_objective_) {
    has_point_verified_ = true;
    point_verified_ = v;
    point_verified_objective_ = objective;
  }
  if (!has_incumbent_ || objective < incumbent_objective_) SetIncumbent(v, objective, true);
  return true;
}

void VelocitySearch::SetIncumbent(const Vec2<double>& v, double objective, bool point_verified) {
  if (!has_incumbent_) {
    // The first verified candidate: the search's own bound replaces the
    // bound on the work before one (GuardSettings::first_candidate_enclosures),
    // and the open boxes are taken by lower bound from now on.
    counters_->enclosure_limit = search_enclosure_limit_;
    has_incumbent_ = true;
    KeyByLowerBound();
  }
  incumbent_point_verified_ = point_verified;
  incumbent_ = v;
  incumbent_objective_ = objective;
}

void VelocitySearch::Bisect(const Vec2<double>& from, const Vec2<double>& to) {
  // `from` is verified, `to` is not: keep a verified end, halve the rest
  // until it is narrower than epsilon. The first point tried is epsilon
  // from `from`: in most calls `from` is already within epsilon of the
  // boundary (the warm start sits where the previous sample's search ended;
  // each axis search starts where the search along the diagonal stopped),
  // and halving the whole of [from, to] spent log2(|to - from| / epsilon)
  // point checks, 8 to 12 on the benchmark sets, to learn that
  // (docs/method.md section 4, "Bisection (armguard)"). Not with a
  // controller-brake condition: the search's answer must keep it too,
  // checked afterwards, and on the hard hardware scenario the probe's
  // answers failed it so much more often that BRAKE samples went from 74
  // to 134; there the first point is the middle, as it always was.
  const double length = Distance(from, to);
  const double epsilon = model_.settings.epsilon;
  if (!(length > epsilon)) return;
  double valid = 0.0, invalid = 1.0;
  const bool probe = model_.settings.bisection_probe && !model_.controller_brake;
  double next = probe ? epsilon / length : 0.5;
  while ((invalid - valid) * length > epsilon) {
    if (evaluations_ >= model_.settings.max_boxes || counters_->Spent()) {
      cut_ = true;
      return;
    }
    const Vec2<double> v{from[0] + next * (to[0] - from[0]), from[1] + next * (to[1] - from[1])};
    // The bisection's points: their own stop budget (guard_settings.h).
    (TryPoint(v, model_.settings.bisection_stop_pieces) ? valid : invalid) = next;
    next = 0.5 * (valid + invalid);
  }
}

void VelocitySearch::GridSeeds() {
  // A coarse grid over the one-period box, best objective first, until one
  // point is verified: with long periods the valid set can be a slanted band
  // the other seeds miss, and a best-first search from nothing would spend
  // its budget near v*, outside it.
  constexpr int kSide = 5;
  constexpr int kPoints = kSide * kSide;
  std::array<Vec2<double>, kPoints> points;
  std::array<double, kPoints> objectives;
  std::array<int, kPoints> order;
  for (int a = 0; a < kSide; ++a) {
    for (int b = 0; b < kSide; ++b) {
      const int k = a * kSide + b;
      points[k] = {domain_.lower[0] + (domain_.upper[0] - domain_.lower[0]) * (a + 0.5) / kSide,
                   domain_.lower[1] + (domain_.upper[1] - domain_.lower[1]) * (b + 0.5) / kSide};
      objectives[k] = Objective(points[k]);
      order[k] = k;
    }
  }
  std::sort(order.begin(), order.end(),
            [&](int x, int y) { return objectives[x] < objectives[y]; });
  for (int k : order) {
    if (TryPoint(points[k], model_.settings.max_stop_pieces)) return;
  }
}

double VelocitySearch::Priority(const VelocityBox& box, double lower_bound) const {
  if (has_incumbent_) return lower_bound;
  // Nothing verified yet: the squared distance from the stop's velocity,
  // where the valid steps lie, and not from v*, which lies far outside
  // them when the reference runs beyond a limit (docs/method.md section 4,
  // "Nothing verified yet").
  double sum = 0.0;
  for (int i = 0; i < 2; ++i) {
    const double d =
        std::max({0.0, box.lower[i] - stop_velocity_[i], stop_velocity_[i] - box.upper[i]});
    sum += d * d;
  }
  return sum;
}

void VelocitySearch::KeyByLowerBound() {
  for (int k = 0; k < heap_size_; ++k) heap_[k].priority = heap_[k].lower_bound;
  std::make_heap(heap_.begin(), heap_.begin() + heap_size_, HeapBefore<Node>);
}

void VelocitySearch::Push(const VelocityBox& box, double lower_bound) {
  heap_[heap_size_++] = {box, lower_bound, Priority(box, lower_bound)};
  std::push_heap(heap_.begin(), heap_.begin() + heap_size_, HeapBefore<Node>);
}

VelocitySearch::Node VelocitySearch::Pop() {
  std::pop_heap(heap_.begin(), heap_.begin() + heap_size_, HeapBefore<Node>);
  return heap_[--heap_size_];
}

void VelocitySearch::BranchAndBound(int budget) {
  const double tolerance = model_.search_tolerance;
  const double epsilon = model_.settings.epsilon;
  const int cap = model_.settings.max_boxes;
  int used = 0;
  const auto promising = [&](double lower_bound) {
    return !has_incumbent_ || lower_bound < incumbent_objective_ - tolerance;
  };
  while (heap_size_ > 0 && used < budget) {
    if (evaluations_ >= cap || counters_->Spent()) {
      cut_ = true;
      break;
    }
    const Node node = Pop();
    if (!promising(node.lower_bound)) {
      Push(node.box, node.lower_bound);  // stays open: part of the lower bound
      break;
    }
    ++evaluations_;
    ++used;
    const Verdict verdict = CheckVelocityBox(model_, *start_, node.box.ToIntervals(),
                                             model_.settings.max_pieces_box, counters_);
    if (verdict == Verdict::kInvalid) continue;
    const Vec2<double> clamped = Clamp(optimum_, node.box);
    if (verdict == Verdict::kValid) {
      // Every point of the box is valid: its minimiser is the clamped
      // optimum, whose objective is the box's lower bound.
      if (!has_incumbent_ || node.lower_bound < incumbent_objective_) {
        SetIncumbent(clamped, node.lower_bound, false);
      }
      continue;
    }
    ++undecided_;
    const double width0 = node.box.upper[0] - node.box.lower[0];
    const double width1 = node.box.upper[1] - node.box.lower[1];
    if (width0 < epsilon && width1 < epsilon) {
      neglected_lower_bound_ = std::min(neglected_lower_bound_, node.lower_bound);
      continue;
    }
    if (promising(Objective(clamped)) && used < budget) {
      ++used;
      TryPoint(clamped, model_.settings.max_stop_pieces);
    }
    if (!has_incumbent_ && used < budget) {
      // Nothing verified yet: the centre of a box on the boundary of the
      // valid set is often inside it.
      ++used;
      TryPoint({0.5 * (node.box.lower[0] + node.box.upper[0]),
                0.5 * (node.box.lower[1] + node.box.upper[1])},
               model_.settings.max_stop_pieces);
    }
    VelocityBox first = node.box, second = node.box;
    int axis = width0 >= width1 ? 0 : 1;
    double middle = 0.5 * (node.box.lower[axis] + node.box.upper[axis]);
    // A box whose velocities straddle 0 is split there first: the stop
    // check splits it there anyway, and a joint resting on its margin-limit
    // has the valid side [.., 0] with its optimum exactly at 0.
    for (int i = 0; i < 2; ++i) {
      if (node.box.lower[i] < 0.0 && node.box.upper[i] > 0.0 &&
          node.box.upper[i] - node.box.lower[i] >= epsilon) {
        axis = i;
        middle = 0.0;
        break;
      }
    }
    first.upper[axis] = middle;
    second.lower[axis] = middle;
    for (const VelocityBox& child : {first, second}) {
      const double lower_bound = LowerBound(child);
      if (promising(lower_bound)) Push(child, lower_bound);
    }
  }
}

SearchResult VelocitySearch::Run(const SearchProblem& problem, CheckCounters* counters) {
  start_ = problem.start;
  counters_ = counters;
  evaluations_ = 0;
  undecided_ = 0;
  cut_ = false;
  has_incumbent_ = false;
  incumbent_point_verified_ = false;
  has_point_verified_ = false;
  neglected_lower_bound_ = kInfinity;
  heap_size_ = 0;
  const TransitionStart& start = *problem.start;
  Optimum(model_, start, problem.target_position, &optimum_, &constant_);

  SearchResult result;
  // Keep back what the final point check below may need.
  const long limit = counters->enclosure_limit;
  const long reserve = 1L + model_.settings.max_stop_pieces + model_.settings.max_step_pieces;
  search_enclosure_limit_ = limit - reserve > counters->torque_enclosures ? limit - reserve : limit;
  // Until a candidate is verified, the search has first_candidate_enclosures
  // at most (SetIncumbent() lifts it).
  counters->enclosure_limit = std::min(
      search_enclosure_limit_,
      counters->torque_enclosures + static_cast<long>(model_.settings.first_candidate_enclosures));
  domain_ = OnePeriodVelocityBox(model_, start);
  bool optimal = false;
  if (!domain_.IsEmpty()) {
    // The BRAKE stop from the committed state: its velocity one period
    // ahead, and its initial deceleration kept for the period.
    const StopPlan plan = MakeStopPlan(model_, start.q, start.v);
    Vec2<double> q_b, v_b, a_b, q_0, v_0, a_0;
    EvaluateStop(plan, start.period, &q_b, &v_b, &a_b);
    EvaluateStop(plan, 0.0, &q_0, &v_0, &a_0);
    stop_velocity_ = Clamp(v_b, domain_);
    // The open boxes: at first the whole domain (the global lower bound is
    // the least lower bound of the open and neglected boxes).
    Push(domain_, LowerBound(domain_));
    const Vec2<double> target = Clamp(optimum_, domain_);
    if (TryPoint(target, model_.settings.max_stop_pieces)) {
      optimal = true;  // the minimiser over a box containing the valid set
    } else {
      // Seeds, each clamped to the one-period box.
      if (problem.has_previous_acceleration) {
        TryPoint(Clamp({start.v[0] + problem.previous_acceleration[0] * start.period,
                        start.v[1] + problem.previous_acceleration[1] * start.period},
                       domain_),
                 model_.settings.max_stop_pieces);
      }
      // The stop's two seeds (above).
      TryPoint(stop_velocity_, model_.settings.max_stop_pieces);
      TryPoint(
          Clamp({start.v[0] + a_0[0] * start.period, start.v[1] + a_0[1] * start.period}, domain_),
          model_.settings.max_stop_pieces);
      if (!has_incumbent_) TryPoint(Clamp(start.v, domain_), model_.settings.max_stop_pieces);
      if (!has_incumbent_) {
        TryPoint(Clamp(Vec2<double>{0.0, 0.0}, domain_), model_.settings.max_stop_pieces);
      }
      if (!has_incumbent_) GridSeeds();
      if (has_incumbent_) {
        Bisect(Vec2<double>(incumbent_), target);
        // Then along each coordinate: the objective is separable, and the
        // binding constraint is often one joint's, so the other joint can
        // usually still move towards its optimum.
        for (int axis = 0; axis < 2; ++axis) {
          const Vec2<double> from = incumbent_;
          Vec2<double> to = from;
          to[axis] = target[axis];
          if (std::fabs(to[axis] - from[axis]) <= model_.settings.epsilon) continue;
          if (!TryPoint(to, model_.settings.max_stop_pieces)) Bisect(from, to);
        }
        BranchAndBound(model_.settings.refinement_boxes);
      } else {
        BranchAndBound(model_.settings.max_boxes);
      }
    }
  }
  counters->enclosure_limit = limit;
  if (has_incumbent_ && !incumbent_point_verified_) {
    // A box-verified optimum: verify the exact committed form of it once.
    ++evaluations_;
    if (CheckVelocityPoint(model_, start, incumbent_, model_.settings.max_stop_pieces, counters_) ==
        Verdict::kValid) {
      incumbent_point_verified_ = true;
    } else if (has_point_verified_) {
      incumbent_ = point_verified_;
      incumbent_objective_ = point_verified_objective_;
      incumbent_point_verified_ = true;
    } else {
      has_incumbent_ = false;
    }
  }
  result.boxes_evaluated = evaluations_;
  result.undecided_boxes = undecided_;
  result.cut = cut_;
  if (!has_incumbent_) return result;
  result.found = true;
  result.velocity = incumbent_;
  result.position = EndPosition(start, incumbent_);
  result.objective = incumbent_objective_;
  double lower_bound = std::min(incumbent_objective_, neglected_lower_bound_);
  if (optimal) {
    lower_bound = incumbent_objective_;
  } else if (heap_size_ > 0) {
    lower_bound = std::min(lower_bound, heap_[0].lower_bound);
  }
  if (heap_size_ == 0 && neglected_lower_bound_ == kInfinity) {
    optimal = true;  // every box decided or pruned by the stopping rule
  }
  result.lower_bound = lower_bound;
  result.gap = std::max(0.0, incumbent_objective_ - lower_bound);
  result.optimal = optimal || result.gap <= model_.search_tolerance;
  return result;
}

}  // namespace armguard::safety
