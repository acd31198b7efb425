#pragma once
/// @file
/// The verified boxes the N-joint guard keeps ahead of its TRACK
/// candidates (docs/method.md section 8, "Verified boxes ahead"): a box of
/// start states whose stops are verified (chain_stop_box.h) and a box of
/// joint states whose torques are (chain_motion_box.h), each built to hold
/// the next candidates of a reference that goes on as it goes now. A
/// candidate inside both is verified without an enclosure; a box that no
/// longer holds the candidate is built again, further ahead when the last
/// one verified and nearer when it did not. Where the boxes answer, the
/// sample does what the point checks would (a box holds only valid
/// states); where they do not, the point checks run as before.

#include "armguard/systems/safety/chain_motion_box.h"
#include "armguard/systems/safety/chain_segment.h"
#include "armguard/systems/safety/chain_stop_box.h"

namespace armguard::safety {

/// Enclosures one box check may spend (a box of stops is bisected along
/// its path as a point's stop is; a box of joint states takes one).
inline constexpr int kMaxBoxPieces = 20;
/// The first and the longest reach of a box, in periods ahead.
inline constexpr int kFirstLookahead = 8;
inline constexpr int kLongestLookahead = 64;
/// Samples without a new try after a box failed at the shortest reach.
inline constexpr int kLookaheadRest = 4;

/// How far ahead the next box of one kind reaches.
struct ChainLookahead {
  int periods = kFirstLookahead;  ///< the reach of the next box, in periods
  int rest = 0;                   ///< samples to wait before the next try
};

/// The boxes and their reach, carried from sample to sample.
struct ChainBoxesAhead {
  ChainStopBox stop;
  ChainMotionBox motion;
  ChainLookahead stop_lookahead, motion_lookahead;
};

/// Which of the checks of the committed candidate the boxes answered.
struct ChainBoxAnswers {
  bool stop = false;  ///< its stop lay in the stop box
  bool step = false;  ///< its step lay in the motion box
};

/// After a TRACK sample committed `step`, whose end's stop of `horizon`
/// is verified: each box that did not answer for it is built again around
/// the motion ahead (`step`'s end state and its rates, extrapolated over
/// the box's reach) and verified, at most kMaxBoxPieces enclosures each
/// within what `counters` has left (counted there; a box check that runs
/// out is not a cut of the sample's search). A box that fails to verify
/// leaves the old one in place. No stop box for horizon +inf (the stop to
/// the margin-limits is not linear in the start state).
void RefreshChainBoxesAhead(const ChainGuardModel& model, const ChainSegment& step, double horizon,
                            ChainBoxAnswers answers, ChainBoxesAhead* boxes,
                            CheckCounters* counters);

}  // namespace armguard::safety
