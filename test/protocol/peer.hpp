#pragma once
// The other end of the two-process tests and of bench_link: a robot-side echo (TeleopTarget in,
// WrenchFeedback out right away, echoing the target) or an operator-side target sender.
//   echo --domain D [--robot sim] [--seconds max_lifetime] [--reception waitset|listener]
//   send --domain D [--robot sim] [--rate 1000] [--seconds 1] [--pause 2] [--exit clean|crash]
//        [--discovery-timeout 20] [--acquire OPERATOR_ID] (acquires control authority first)
//        [--writers N] (the targets go to N writers in turn) [--marker Z] (x_d[2] = Z)
//        [--impersonate OPERATOR_ID] (asks for control under that name with every target)
//        exit 1: no reader matched; 3: writer refused by the permissions; 4: control not granted
// Both: [--pki DIR --participant NAME] runs it secure with that identity of a make-pki.sh folder.

#include "protocol/idl/tether.h"

namespace tether::test {

/// The wrench the echo peer answers a target with, so the other side can check every number.
inline void echoWrench(const tether_TeleopTarget& target, tether_WrenchFeedback& fb) {
  for (int i = 0; i < 3; ++i) {
    fb.force_world[i] = -100.0 * target.x_d[i];
    fb.torque_world[i] = 0.5 * target.v_d[i];
  }
}

/// The target the sender sends as number seq (its stamp aside).
inline void senderTarget(unsigned long long seq, tether_TeleopTarget& t) {
  t = tether_TeleopTarget{};
  t.seq = seq;
  t.frame = tether_FRAME_WORLD;
  t.clutch_engaged = true;
  const double s = static_cast<double>(seq % 1000) * 1e-3;
  t.x_d[0] = 0.5 + 0.1 * s;
  t.x_d[1] = -0.2 * s;
  t.x_d[2] = 0.8;
  t.v_d[0] = 0.1;
  t.v_d[1] = -0.2;
  t.v_d[2] = 0.0;
}

/// Runs the peer with the command line after the mode word; returns the exit status.
int runPeer(int argc, char** argv);

}  // namespace tether::test
