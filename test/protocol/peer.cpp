#include "test/protocol/peer.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "common/clock.hpp"
#include "protocol/control_authority.hpp"
#include "protocol/dds.hpp"

namespace tether::test {
namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) {
  g_stop.store(true);
}

struct Options {
  std::string mode;
  int domain = -1;
  std::string robot = "sim";
  double rate_hz = 1000.0;
  double seconds = 1.0;
  double pause_s = 0.0;
  std::string exit = "clean";
  std::string reception = "waitset";
  std::string pki;          // with --pki: secure, identity --participant from this PKI folder
  std::string participant;  // operator_station, robot_server, sim_robot, ...
  double discovery_timeout_s = 20.0;
  std::string acquire;  // with --acquire ID: hold control authority before sending
  int writers = 1;      // targets go to this many writers in turn
  double marker = 0.0;  // with --marker Z: x_d[2] of every target (else senderTarget's)
  bool has_marker = false;
  std::string impersonate;  // with --impersonate ID: ask for control under ID with every target
};

/// Exit status of a sender whose target writer the local permissions refuse.
constexpr int kExitNotAllowed = 3;

Participant makeParticipant(const Options& o) {
  if (o.pki.empty()) return Participant(o.domain);
  return Participant(o.domain, SecurityOptions::fromPkiDir(o.pki, o.participant));
}

bool parse(int argc, char** argv, Options& o) {
  if (argc < 2) return false;
  o.mode = argv[1];
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    const char* value = argv[i + 1];
    if (key == "--domain")
      o.domain = std::atoi(value);
    else if (key == "--robot")
      o.robot = value;
    else if (key == "--rate")
      o.rate_hz = std::atof(value);
    else if (key == "--seconds")
      o.seconds = std::atof(value);
    else if (key == "--pause")
      o.pause_s = std::atof(value);
    else if (key == "--exit")
      o.exit = value;
    else if (key == "--reception")
      o.reception = value;
    else if (key == "--pki")
      o.pki = value;
    else if (key == "--participant")
      o.participant = value;
    else if (key == "--acquire")
      o.acquire = value;
    else if (key == "--writers")
      o.writers = std::stoi(value);
    else if (key == "--marker") {
      o.marker = std::stod(value);
      o.has_marker = true;
    } else if (key == "--impersonate")
      o.impersonate = value;
    else if (key == "--discovery-timeout")
      o.discovery_timeout_s = std::atof(value);
    else {
      std::fprintf(stderr, "peer: unknown option %s\n", key.c_str());
      return false;
    }
  }
  return o.domain >= 0 && (o.mode == "echo" || o.mode == "send") &&
         (o.exit == "clean" || o.exit == "crash") &&
         (o.reception == "waitset" || o.reception == "listener") &&
         (o.pki.empty() || !o.participant.empty());
}

int runEcho(const Options& o) {
  SteadyClock clock;
  Participant participant = makeParticipant(o);
  Topic<tether_TeleopTarget> target_topic(participant, o.robot);
  Topic<tether_WrenchFeedback> wrench_topic(participant, o.robot);
  Writer<tether_WrenchFeedback> wrenches(participant, wrench_topic);
  tether_WrenchFeedback fb{};
  // The reader comes after everything its handler uses, so it is deleted (and its listener with
  // it) before they are.
  auto echo = [&](const tether_TeleopTarget& t, const dds_sample_info_t&) {
    const TimeNs received = clock.now();
    fb.seq += 1;
    echoWrench(t, fb);
    fb.applied_target_seq = t.seq;
    fb.applied_target_stamp_ns = t.stamp_ns;
    fb.applied_target_received_ns = received;
    fb.stamp_ns = clock.now();
    wrenches.write(fb);
  };
  Reader<tether_TeleopTarget> targets(participant, target_topic);
  ReceiveThread receive(participant);
  if (o.reception == "waitset") {
    receive.add(targets, echo);
    receive.start();
  } else {
    targets.onData(echo);
  }
  const TimeNs end = clock.now() + secondsToNs(o.seconds);
  while (!g_stop.load() && clock.now() < end) clock.sleepUntil(clock.now() + 10'000'000);
  receive.stop();
  return 0;
}

int runSend(const Options& o) {
  SteadyClock clock;
  Participant participant = makeParticipant(o);
  // Cyclone refuses the topic already when the permissions allow nothing on it.
  std::unique_ptr<Topic<tether_TeleopTarget>> topic;
  std::vector<std::unique_ptr<Writer<tether_TeleopTarget>>> writers;
  try {
    topic = std::make_unique<Topic<tether_TeleopTarget>>(participant, o.robot);
    for (int i = 0; i < std::max(o.writers, 1); ++i) {
      writers.push_back(std::make_unique<Writer<tether_TeleopTarget>>(participant, *topic));
    }
  } catch (const DdsError& e) {
    std::fprintf(stderr, "peer send: %s\n", e.what());
    return e.code() == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY ? kExitNotAllowed : 1;
  }
  Writer<tether_TeleopTarget>& targets = *writers.front();
  const TimeNs discovery_end = clock.now() + secondsToNs(o.discovery_timeout_s);
  while (targets.matchedReaders() == 0 && clock.now() < discovery_end && !g_stop.load()) {
    clock.sleepUntil(clock.now() + 10'000'000);
  }
  if (targets.matchedReaders() == 0) {
    std::fprintf(stderr, "peer send: no reader matched within %.0f s\n", o.discovery_timeout_s);
    return 1;
  }
  std::unique_ptr<ControlClient> control;
  if (!o.acquire.empty()) {
    control = std::make_unique<ControlClient>(participant, o.robot, o.acquire, clock);
    while (control->matchedServers() == 0 && clock.now() < discovery_end && !g_stop.load()) {
      clock.sleepUntil(clock.now() + 10'000'000);
    }
    control->acquire();
    while (!control->holding() && clock.now() < discovery_end && !g_stop.load()) {
      clock.sleepUntil(clock.now() + 10'000'000);
    }
    if (!control->holding()) {
      std::fprintf(stderr, "peer send: control not granted to %s\n", o.acquire.c_str());
      return 4;
    }
  }
  std::unique_ptr<ControlClient> impostor;
  if (!o.impersonate.empty()) {
    impostor = std::make_unique<ControlClient>(participant, o.robot, o.impersonate, clock);
  }
  const TimeNs period = secondsToNs(1.0 / o.rate_hz);
  const TimeNs start = clock.now();
  const auto count = static_cast<unsigned long long>(o.seconds * o.rate_hz);
  tether_TeleopTarget t{};
  for (unsigned long long k = 0; k < count && !g_stop.load(); ++k) {
    clock.sleepUntil(start + static_cast<TimeNs>(k) * period);
    senderTarget(k + 1, t);
    if (o.has_marker) t.x_d[2] = o.marker;
    t.stamp_ns = clock.now();
    writers[k % writers.size()]->write(t);
    if (impostor) impostor->acquire();
  }
  const TimeNs pause_end = clock.now() + secondsToNs(o.pause_s);
  while (!g_stop.load() && clock.now() < pause_end) clock.sleepUntil(clock.now() + 10'000'000);
  if (o.exit == "crash") {
    std::fflush(stderr);
    _exit(0);  // no DDS clean-up: the readers must notice by the liveliness lease
  }
  return 0;
}

}  // namespace

int runPeer(int argc, char** argv) {
  Options o;
  if (!parse(argc, argv, o)) {
    std::fprintf(stderr,
                 "usage: echo|send --domain D [--robot R] [--rate HZ] [--seconds S] [--pause S] "
                 "[--exit clean|crash] [--reception waitset|listener] [--pki DIR --participant "
                 "NAME] [--discovery-timeout S] [--acquire OPERATOR_ID] [--writers N] [--marker Z] "
                 "[--impersonate OPERATOR_ID]\n");
    return 2;
  }
  std::signal(SIGTERM, onSignal);
  std::signal(SIGINT, onSignal);
  try {
    return o.mode == "echo" ? runEcho(o) : runSend(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "peer: %s\n", e.what());
    return 1;
  }
}

}  // namespace tether::test
